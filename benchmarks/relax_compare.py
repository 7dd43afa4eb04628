"""Do the quasi-static relaxers reach the same states as the SI's damped dynamics? (issue 17)

    python benchmarks/relax_compare.py [--sets IV,II,F0] [--seeds 1,2,3] [--N 128]
        [--relaxers default,quench,damped:0.033] [--damped-steps 100000] [--no-steps]
        [--strain-max 0.04] [--ref-qs-tol 1e-9] [--frames] [--keep DIR]

Relaxers (``--relaxers``): ``default`` (the set's own relaxer: damped dynamics for IV, the
quench for II and F0), ``quench``, a number x for ``relax: quench_damped`` with
``relax_handoff = x`` (the quench to max|F|, max|T| < x P, P the pressure before the
relaxation, then damped dynamics and their tail, at most ``--damped-steps`` of them, else the
quench finishes), ``damped`` (eqs. 7-8 at 0.9 of their own stability bound, then the tail
without contact damping) and ``damped:DT`` (the same at ``relax_dt = DT``; ``damped:0.002`` is
the SI's own protocol), ``tol:X`` (the default at ``qs_tol = X``: with ``--relaxers
default,tol:1e-10`` the table shows whether tightening qs_tol tenfold changes which frames are
balanced, jammed or rigid). The last one listed is the reference the others are compared with
(with ``qs_tol = --ref-qs-tol``: set II's damped dynamics reach 1e-7 at best); the "steps"
start from the states of the first one.

For each set and seed one prepared packing is sheared quasi-statically (set IV in steps of
0.0025, II and F0 of 0.005, to ``--strain-max``) once with every relaxer: whole runs ("runs":
the paths part at frame 0 and the differences accumulate, as in a campaign). Then, unless
``--no-steps``, every strain step of the quench run is relaxed once more by every other relaxer
from the quench's own frame k-1 plus the same strain step ("steps": one relaxation apart, the
same state before it). Each frame is analysed as the campaign does (SI epsilon; set IV with weak
contacts sliding; rattlers by the angle rule).

Printed per set:

* the jammed windows (frames with P >= 1e-7) of every run;
* "runs": per relaxer, over its jammed and balanced strained frames, the mean n_m, Z_mu, Z_NR
  and P_inf, the mean log10 P; the strained frames not balanced, finished by the quench (a
  quench_damped whose damped dynamics did not converge) and unjammed, and the unjammed ones with
  non-rattlers and their mean Z_NR; the median and total relaxation steps of a strained frame;
  then against the reference run, over frames balanced under both, how many are jammed
  differently, and over frames jammed in both the mean difference (relaxer - reference) of n_m
  and Z_mu and the mean |difference| of log10 P, Z_NR, n_m, Z_mu, P_inf; beside them the
  sample-to-sample scatter: the standard deviation over seeds of the reference runs and of the
  quench runs at the same strain, averaged over strains (jammed frames);
* "steps": the same over the strain steps jammed and balanced under every relaxer, and the
  differences to the reference from the same state.

``--frames`` also prints every frame. Damped dynamics may not converge within their cap
(``DAMPED_CAP`` steps, then as many again at the model's dt in a run; in "steps" the cap alone):
such frames are counted as not balanced and left out of the means.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd
from bench_relax import run_and_read, step_and_relax_input

from jamflow.analysis import AnalysisParams, FrameAnalysis
from jamflow.analysis.rattlers import default_rattler_rule
from jamflow.analysis.run import analyze_run
from jamflow.io.forcebalance import frame_balance
from jamflow.io.runfile import open_run
from jamflow.params import get_parameter_set
from jamflow.simulate.prepare import prepare_packing
from jamflow.simulate.run import run_simulation

P_FINITE = 1e-7
QUANTITIES = ("Z", "Z_NR", "n_m", "Z_mu", "P_inf")
#: strain step per set
STRAIN_STEP = {"IV": 0.0025, "II": 0.005, "F0": 0.005}
#: step cap of a relaxation (qs_max_steps; there is no retry)
DAMPED_CAP = 1_000_000


def relaxers(spec: str, damped_steps: int, ref_tol: float | None = None) -> dict[str, dict]:
    """Label -> parameter overrides of every relaxer of ``spec`` (see the module docstring)."""
    out = {}
    for word in spec.split(","):
        if word == "default":
            out[word] = dict(qs_max_steps=DAMPED_CAP)
        elif word == "quench":
            out[word] = dict(relax="quench", qs_max_steps=DAMPED_CAP)
        elif word == "damped":
            out[word] = dict(relax="damped", qs_max_steps=DAMPED_CAP)
        elif word.startswith("tol:"):
            out[f"default qs_tol {float(word[4:]):g}"] = dict(qs_max_steps=DAMPED_CAP,
                                                            qs_tol=float(word[4:]))
        elif word.startswith("damped:"):
            out[f"damped dt {float(word[7:]):g}"] = dict(
                relax="damped", relax_dt=float(word[7:]), qs_max_steps=DAMPED_CAP)
        else:
            out[f"quench_damped {float(word):g}"] = dict(
                relax="quench_damped", relax_handoff=float(word), qs_max_steps=DAMPED_CAP,
                relax_damped_steps=damped_steps)
    if len(out) < 2:
        raise SystemExit("--relaxers: list at least two relaxers")
    if ref_tol is not None:
        out[list(out)[-1]]["qs_tol"] = ref_tol
    return out


def finished_by_quench(workdir: Path) -> int:
    """Relaxations of a quench_damped run whose quench finished (FINISH in handoffs.txt)."""
    path = workdir / "handoffs.txt"
    return path.read_text().count("FINISH") if path.exists() else 0


def _finished_frames(handoffs: Path, run_file: Path) -> list[int]:
    """Frames of a run whose relaxation has a FINISH line: its step lies after the previous
    frame's step and at or before the frame's."""
    steps = [int(line.split()[1]) for line in handoffs.read_text().splitlines()
             if line.startswith("FINISH")]
    with open_run(run_file) as run:
        ends = [(fr.index, fr.step) for fr in run]
    out, prev = [], -1
    for index, end in ends:
        if any(prev < s <= end for s in steps):
            out.append(index)
        prev = end
    return out


def analysis_params(ps) -> AnalysisParams:
    return AnalysisParams(mu=ps.mu, weak_as_sliding=ps.name == "IV",
                          rattler_rule=default_rattler_rule("quasistatic"))


def table(path: Path, ps) -> pd.DataFrame:
    t = analyze_run(path, weak_as_sliding=ps.name == "IV")
    return t[["frame", "strain", "relax_steps", "force_balanced", "pressure", *QUANTITIES]]


def per_step(ps, quench_dir: Path, quench: pd.DataFrame, step: float,
             work: Path) -> pd.DataFrame:
    """The relaxer of ``ps`` from each quench frame k-1 plus one strain step."""
    rows = []
    for k in quench.frame[quench.frame > 0]:
        restart = quench_dir / "restarts" / f"frame.{k - 1}.restart"
        text = step_and_relax_input(ps, restart, int(k), tols=(ps.qs_tol / 2,), step=step)
        stages, frame = run_and_read(text, work, ps)
        # the campaign's own per-frame row (FrameAnalysis), so that a step's row follows the
        # same rules as the whole runs' (analyze_run): no rigidity without finite forces
        row = FrameAnalysis(analysis_params(ps)).single_frame(
            {"protocol": "quasistatic"}, frame.network)
        rows.append(dict(finished=finished_by_quench(work),
            frame=k, strain=float(quench.strain[quench.frame == k].iloc[0]),
            relax_steps=stages[0][1] if stages[0][1] is not None else -1,
            force_balanced=frame_balance(frame.arrays).balanced(ps.qs_tol, ps.qs_tol_rel)
            and stages[0][1] is not None,
            pressure=row["pressure"], **{q: row[q] for q in QUANTITIES}))
    return pd.DataFrame(rows)


def window(t: pd.DataFrame) -> str:
    jammed = t.strain[t.pressure >= P_FINITE]
    if jammed.empty:
        return "never jammed"
    return f"{jammed.min():.4g}-{jammed.max():.4g} ({len(jammed)} of {len(t)})"


def jammed_balanced(t: pd.DataFrame) -> pd.DataFrame:
    return t[(t.pressure >= P_FINITE) & t.force_balanced.astype(bool) & (t.frame > 0)]


def first_jammed(t: pd.DataFrame) -> str:
    """Per seed, the strain and Z_mu of the first jammed, balanced strained frame."""
    out = []
    for seed, g in t.groupby("seed"):
        j = jammed_balanced(g)
        out.append(f"{seed}: -" if j.empty else
                   f"{seed}: {j.strain.iloc[0]:.4g}, {j.Z_mu.iloc[0]:.3f}")
    return "; ".join(out)


def summary(t: pd.DataFrame) -> dict:
    """Means over the jammed, balanced strained frames of ``t`` (all seeds), counts and steps."""
    j = jammed_balanced(t)
    strained = t[t.frame > 0]
    unjammed = strained[strained.force_balanced.astype(bool) & (strained.pressure < P_FINITE)]
    held = unjammed[unjammed.Z_NR.notna()]
    steps = strained.relax_steps[strained.relax_steps >= 0]
    return {"jammed": len(j), "unbalanced": int((~strained.force_balanced.astype(bool)).sum()),
            "finished": int(strained.finished.sum()),
            "n_m": j.n_m.mean(), "Z_mu": j.Z_mu.mean(), "Z_NR": j.Z_NR.mean(),
            "P_inf": j.P_inf.mean(), "log10 P": np.log10(j.pressure).mean(),
            "unjammed": len(unjammed), "with NR": len(held), "Z_NR unjammed": held.Z_NR.mean(),
            "median steps": steps.median(), "total steps": steps.sum()}


def differences(a: pd.DataFrame, b: pd.DataFrame) -> dict:
    """``a`` against ``b`` (both with a seed column), frame by frame."""
    m = a.merge(b, on=["seed", "frame"], suffixes=("_a", "_b"))
    m = m[m.frame > 0]
    balanced_differently = int((m.force_balanced_a.astype(bool)
                                != m.force_balanced_b.astype(bool)).sum())
    m = m[m.force_balanced_a.astype(bool) & m.force_balanced_b.astype(bool)]
    ja, jb = m.pressure_a >= P_FINITE, m.pressure_b >= P_FINITE
    both = m[ja & jb]
    ra, rb = m.P_inf_a > 0, m.P_inf_b > 0
    out = {"balanced in both": len(m), "jammed differently": int((ja != jb).sum()),
           "rigid differently": int((ra != rb).sum()), "jammed in both": len(both),
           "balanced differently": balanced_differently}
    for q in ("n_m", "Z_mu"):
        out[f"d {q}"] = float((both[f"{q}_a"] - both[f"{q}_b"]).mean())
    out["|dlog10 P|"] = float(np.abs(np.log10(both.pressure_a / both.pressure_b)).mean())
    for q in ("Z_NR", "n_m", "Z_mu", "P_inf"):
        out[f"|d {q}|"] = float(np.abs(both[f"{q}_a"] - both[f"{q}_b"]).mean())
    return out


def scatter(t: pd.DataFrame) -> dict:
    """Seed-to-seed standard deviation at fixed strain over the jammed, balanced frames of
    ``t``, averaged over the strains with at least two seeds."""
    j = jammed_balanced(t).copy()
    j["logP"] = np.log10(j.pressure)
    by = j.groupby(j.strain.round(6))
    out = {"|dlog10 P|": by.logP.std().mean()}
    for q in ("Z_NR", "n_m", "Z_mu", "P_inf"):
        out[f"|d {q}|"] = out[f"d {q}"] = by[q].std().mean()
    return out


def fmt(v) -> str:
    if isinstance(v, int | np.integer):
        return f"{v:,}"
    return "-" if not np.isfinite(v) else f"{v:.3g}"


def print_table(title: str, rows: dict[str, dict], cols: list[str]) -> None:
    print(f"\n{title}\n")
    print("| relaxer | " + " | ".join(cols) + " |")
    print("|---|" + "---|" * len(cols))
    for name, r in rows.items():
        print(f"| {name} | " + " | ".join(fmt(r[c]) if c in r else "-" for c in cols) + " |")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sets", default="IV")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--N", type=int, default=128)
    ap.add_argument("--relaxers", default="default,quench,damped:0.033",
                    help="default, quench, damped, damped:DT, or a relax_handoff value of "
                         "quench_damped; the first gives the states of 'steps', the last is "
                         "the reference")
    ap.add_argument("--damped-steps", type=int, default=100_000,
                    help="relax_damped_steps of quench_damped (its default)")
    ap.add_argument("--ref-qs-tol", type=float, default=None,
                    help="qs_tol of the reference (default: the set's, 1e-9)")
    ap.add_argument("--strain-max", type=float, default=0.04)
    ap.add_argument("--no-steps", action="store_true", help="whole runs only")
    ap.add_argument("--frames", action="store_true", help="print every frame")
    ap.add_argument("--keep", metavar="DIR", help="keep the run files in DIR (e.g. for "
                    "mobilized_at_cap.py --runs DIR/IV.*.h5)")
    args = ap.parse_args(argv)
    seeds = [int(s) for s in args.seeds.split(",")]
    compared = relaxers(args.relaxers, args.damped_steps, args.ref_qs_tol)
    first = list(compared)[0]
    reference = list(compared)[-1]
    with tempfile.TemporaryDirectory(prefix="relax_compare_") as scratch:
        tmp = Path(args.keep or scratch)
        tmp.mkdir(parents=True, exist_ok=True)
        for set_name in args.sets.split(","):
            step = STRAIN_STEP[set_name]
            params = {name: get_parameter_set(set_name, dict(o, N=args.N))
                      for name, o in compared.items()}
            runs = {name: [] for name in compared}
            steps = {name: [] for name in compared if name != first}
            windows = []
            for seed in seeds:
                packed, row = [], [f"| {seed} |"]
                for name, over in compared.items():
                    o = dict(over, N=args.N)
                    tag = f"{set_name}.{seed}.{name.replace(' ', '_')}"
                    # a packing names every parameter, the relaxer's too: one per relaxer, the
                    # same state (the preparation does not use them; checked)
                    pack = tmp / f"{tag}.pack.h5"
                    prepare_packing(set_name, seed, pack, overrides=o, overwrite=True,
                                    progress=False)
                    with open_run(pack) as p:
                        packed.append(np.asarray(p.frame(0)["pos"]))
                    out = tmp / f"{tag}.h5"
                    run_simulation(set_name, seed=seed, protocol="quasistatic",
                                   strain_max=args.strain_max, frame_interval=step, out=out,
                                   overwrite=True, packing=pack, overrides=o,
                                   keep_files=True, progress=False)
                    t = table(out, params[name]).assign(seed=seed)
                    finished = tmp / f"{tag}.lammps" / "handoffs.txt"
                    t["finished"] = 0
                    if finished.exists():  # the frames whose FINISH line lies in them
                        t.loc[t.frame.isin(_finished_frames(finished, out)), "finished"] = 1
                    runs[name].append(t)
                    row.append(f" {window(t)} |")
                    print(f"# {set_name} seed {seed} {name}: run done", file=sys.stderr,
                          flush=True)
                assert all(np.array_equal(packed[0], p) for p in packed[1:])
                windows.append("".join(row))
                quench = runs[first][-1]
                quench_dir = tmp / f"{set_name}.{seed}.{first.replace(' ', '_')}.lammps"
                for name in ([] if args.no_steps else steps):
                    s = per_step(params[name], quench_dir, quench, step, tmp / "step")
                    steps[name].append(s.assign(seed=seed))
                    print(f"# {set_name} seed {seed} {name}: steps done", file=sys.stderr,
                          flush=True)
                if args.frames:
                    for name, ts in runs.items():
                        print(f"\n{set_name} seed {seed} run, {name}:\n"
                              + ts[-1].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
            dts = ", ".join(f"{n} {p.relax} at {p.relax_timestep:.3g}"
                            for n, p in params.items())
            print(f"\n## set {set_name}, N = {args.N}, seeds {args.seeds}, strain step {step} "
                  f"to {args.strain_max}; relaxers: {dts}; reference: {reference} (qs_tol "
                  f"{params[reference].qs_tol:g})\n")
            print("| seed | " + " | ".join(f"jammed: {n}" for n in compared) + " |")
            print("|---|" + "---|" * len(compared))
            print("\n".join(windows))
            all_runs = {name: pd.concat(ts) for name, ts in runs.items()}
            cols = ["jammed", "unbalanced", "finished", "n_m", "Z_mu", "Z_NR", "P_inf",
                    "log10 P", "unjammed", "with NR", "Z_NR unjammed", "median steps",
                    "total steps"]
            print_table("runs, over each relaxer's jammed and balanced strained frames:",
                        {n: summary(t) for n, t in all_runs.items()}, cols)
            print("\nfirst jammed (P >= 1e-7) and balanced strained frame per seed "
                  "(seed: strain, Z_mu):\n")
            for n, t in all_runs.items():
                print(f"- {n}: {first_jammed(t)}")
            dcols = ["balanced in both", "balanced differently", "jammed differently",
                     "rigid differently", "jammed in both", "d n_m",
                     "d Z_mu", "|dlog10 P|", "|d Z_NR|", "|d n_m|", "|d Z_mu|", "|d P_inf|"]
            rows = {n: differences(t, all_runs[reference])
                    for n, t in all_runs.items() if n != reference}
            rows[f"seed-to-seed std ({reference} runs)"] = scatter(all_runs[reference])
            rows[f"seed-to-seed std ({first} runs)"] = scatter(all_runs[first])
            print_table(f"runs against the {reference} run, frame by frame (d = relaxer - "
                        "reference):", rows, dcols)
            if not args.no_steps:
                every = {first: all_runs[first][all_runs[first].frame > 0],
                         **{n: pd.concat(s) for n, s in steps.items()}}
                key = {n: t.seed.astype(str) + ":" + t.frame.astype(str)
                       for n, t in every.items()}
                good = set.intersection(*(set(key[n][
                    (t.pressure >= P_FINITE) & t.force_balanced.astype(bool)])
                    for n, t in every.items()))
                common = {n: t[key[n].isin(good)] for n, t in every.items()}
                print_table(f"steps, from the same quench state, over the {len(good)} strain "
                            "steps jammed and balanced under every relaxer:",
                            {n: summary(t) for n, t in common.items()}, cols)
                print_table(f"steps against {reference} from the same state:",
                            {n: differences(t, common[reference])
                             for n, t in common.items() if n != reference}, dcols)
                print("\nstrain steps not balanced within the cap, and finished by the quench: "
                      + ", ".join(f"{n} {summary(t)['unbalanced']}, {summary(t)['finished']}"
                                  for n, t in every.items()), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
