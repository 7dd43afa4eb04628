"""Relaxers of a quasi-static strain step: steps and seconds to max|F|, max|T| < 1e-7, 1e-8, 1e-9.

    python benchmarks/bench_relax.py            # sets II, IV, F0 at N = 256 (about 15 min)
    python benchmarks/bench_relax.py --quick    # N = 64, short caps (about a minute)

For each set (II: mu = 1, IV: mu = 0.1, F0: mu = 0) a quasi-static run with the default quench
(strain step 0.01) locates gamma_c, the first frame with P > 1e-7. The saved states are the
relaxed frames before a strain step into gamma_c - 0.01 (below), gamma_c (near) and a strain
well above; each relaxer starts from the same restart file, applies the same strain step (the
affine ramp of templates/qs_step.in at the model's dt) and relaxes. LAMMPS prints the step and
the wall clock (``shell date``) when max|F| and max|T| of the contact forces first drop below each
tolerance, so one relaxation gives all three. The relaxed frame is then analysed (Z, Z_mu, P,
P_inf), to compare what the relaxers converge to. Prints one table; nothing is stored.
"""

from __future__ import annotations

import argparse
import dataclasses
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from jamflow.analysis import AnalysisParams, analyze_frame
from jamflow.io.dumps import build_frame, read_dump
from jamflow.io.forcebalance import frame_balance
from jamflow.io.runfile import Frame, open_run
from jamflow.params import get_parameter_set
from jamflow.simulate import model_block, qs_step_block, render, run_lammps
from jamflow.simulate.inputs import (
    LAMMPS_TOL_FRACTION,
    at_rest_frame,
    balanced,
    relax_run,
    relax_setup,
)
from jamflow.simulate.prepare import prepare_packing
from jamflow.simulate.run import run_simulation

TOLS = (1e-7, 1e-8, 1e-9)
STEP = 0.01


def relaxers(set_name: str, quick: bool) -> list[tuple[str, dict]]:
    """(label, parameter overrides) of every relaxer compared for a set."""
    damped_cap = 20_000 if quick else 1_000_000
    cap = 20_000 if quick else 200_000
    return [
        ("damped dt 0.002 (SI)", dict(relax="damped", relax_dt=0.002, qs_max_steps=damped_cap)),
        # damped dynamics at 0.9 of their own stability bound (0.0126 for II, set by the
        # tangential contact damping; 0.0155 for F0, by the small disks' spin damping)
        ("damped default dt", dict(relax="damped", qs_max_steps=cap)),
        ("quench dt 0.02", dict(relax="quench", relax_dt=0.02, qs_max_steps=cap)),
        ("quench dt 0.05", dict(relax="quench", relax_dt=0.05, qs_max_steps=cap)),
        # 0.9 x the stability bound of the fastest contact mode (0.094 for II, 0.133 for IV,
        # 0.163 for F0): the default of II and F0
        ("quench default dt", dict(relax="quench", qs_max_steps=cap)),
        # the quench to 0.1 P, then damped dynamics at their bound (at most relax_damped_steps,
        # then the quench finishes): the default campaign's IV
        ("quench_damped default", dict(relax="quench_damped", qs_max_steps=cap)),
    ]


def locate_states(set_name: str, N: int, strain_max: float, work: Path) -> tuple[Path, list]:
    """Run the default quench to ``strain_max``; return its work dir and the chosen frames
    (label, k) with k the frame the strain step leads *into* (the state relaxed is frame k-1
    plus one step)."""
    over = dict(N=N)
    pack = work / f"{set_name}.pack.h5"
    prepare_packing(set_name, 1, pack, overrides=over, overwrite=True, progress=False)
    out = work / f"{set_name}.h5"
    run_simulation(set_name, seed=1, protocol="quasistatic", strain_max=strain_max,
                   frame_interval=STEP, out=out, overwrite=True, packing=pack,
                   overrides=over, keep_files=True, progress=False)
    with open_run(out) as run:
        press = np.array([fr.meta["press"] for fr in run])
    n = len(press)
    jammed = np.flatnonzero(press > 1e-7)
    kc = int(jammed[0]) if jammed.size else n // 2
    picks = [("below", max(kc - 1, 1)), ("near", max(kc, 1)), ("above", min(kc + 10, n - 1))]
    # a set that is jammed from frame 0 (kc = 0) has no state below: do not relax one twice
    unique = [p for q, p in enumerate(picks) if p[1] not in [r[1] for r in picks[:q]]]
    return out.with_name(out.stem + ".lammps"), unique


def step_and_relax_input(ps, restart: Path, k: int, tols=TOLS, step: float = STEP) -> str:
    """LAMMPS input: frame k-1's restart file, one strain step ``step`` (the affine ramp of
    templates/qs_step.in), the relaxer of ``ps`` to each tolerance of ``tols`` in turn (printing
    the step and the wall clock of each into stages.txt; each tolerance with the balance
    test's relative part and force-free floor, :func:`jamflow.simulate.inputs.balanced`),
    then the frame at rest (dumped without a step, as templates/quasistatic.in does). With
    ``relax: quench_damped`` the quench runs to ``relax_handoff`` in the first stage; later
    stages find it there and go on with damped dynamics."""
    lines = [render("resume", resume_frame=k - 1, resume_step=0, restart_file=str(restart)),
             model_block(ps, thermo_every=10**9), "variable gdot equal 0.0",
             relax_setup(ps), "unfix e2d", "fix e2d all enforce2d",
             qs_step_block(ps, step), "variable rstart equal $(step)",
             f"timestep {ps.relax_timestep!r}", "shell date +%s.%N > t0.txt"]
    for n, tol in enumerate(tols):
        stage = f"s{n}"
        staged = dataclasses.replace(ps, qs_tol=tol / LAMMPS_TOL_FRACTION)
        lines += [f"variable conv equal {balanced(staged)}",
                  f"variable rstart{stage} equal ${{rstart}}", relax_run(ps, stage),
                  f'print "STAGE {tol!r} $(step-v_rstart) $(v_conv)" append stages.txt',
                  "shell date +%s.%N >> stages.txt"]
    lines.append(at_rest_frame("*"))
    return "\n".join(lines) + "\n"


def run_and_read(text: str, work: Path, ps) -> tuple[list, Frame]:
    """Run ``text`` in ``work``; return the stage records [(tol, steps or None, seconds)] and
    the frame at rest."""
    if work.exists():
        shutil.rmtree(work)
    (work / "frames").mkdir(parents=True)
    run_lammps(text, "bench.in", work, label=f"bench {work.name}")
    t0 = float((work / "t0.txt").read_text())
    words = (work / "stages.txt").read_text().split("\n")
    stages = []
    for n in range(len(words) // 2):
        _, tol, steps, conv = words[2 * n].split()
        stages.append((float(tol), int(float(steps)) if float(conv) > 0.5 else None,
                       float(words[2 * n + 1]) - t0))
    last = next((work / "frames").glob("atoms.*.dump"))  # one frame, named by its step
    atoms = next(read_dump(last))
    contacts = next(read_dump(last.with_name(last.name.replace("atoms", "contacts"))))
    data = build_frame(atoms, contacts, 0, 0.0, rho=ps.rho)
    return stages, Frame(data.index, data.strain, data.step, data.box, data.arrays, {},
                         data.origin)


def relax_state(set_name: str, N: int, over: dict, restart: Path, k: int, work: Path):
    """Relax frame k-1 + one strain step with the relaxer ``over``; return the stage records
    [(tol, steps or None, seconds)] and the relaxed frame's analysis row."""
    ps = get_parameter_set(set_name, dict(N=N, **over))
    stages, frame = run_and_read(step_and_relax_input(ps, restart, k), work, ps)
    row = analyze_frame(frame.network, AnalysisParams(mu=ps.mu)).row
    bal = frame_balance(frame.arrays)
    return stages, dict(Z=row["Z"], Z_mu=row["Z_mu"], P=row["pressure"], P_inf=row["P_inf"],
                        n_m=row["n_m"], fmax=bal.fmax, tmax=bal.tmax)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 64 and short caps")
    ap.add_argument("--sets", default="II,IV,F0")
    args = ap.parse_args(argv)
    N = 64 if args.quick else 256
    strain_max = 0.12 if args.quick else 0.3
    print(f"# relaxers at N = {N}, strain step {STEP}, seed 1; steps (seconds) to max|F|, "
          f"max|T| < {', '.join(map(str, TOLS))}; '-' = not reached within the cap")
    print("| set | state | relaxer | " + " | ".join(f"to {t:g}" for t in TOLS)
          + " | Z | Z_mu | P | P_inf | n_m |")
    print("|" + "---|" * (8 + len(TOLS)))
    with tempfile.TemporaryDirectory(prefix="bench_relax_") as tmp:
        tmp = Path(tmp)
        for set_name in args.sets.split(","):
            t = time.monotonic()
            wd, picks = locate_states(set_name, N, strain_max, tmp)
            print(f"# {set_name}: states located in {time.monotonic() - t:.0f} s: "
                  + ", ".join(f"{lab} gamma = {k * STEP:.2f}" for lab, k in picks),
                  file=sys.stderr, flush=True)
            for label, k in picks:
                restart = wd / "restarts" / f"frame.{k - 1}.restart"
                for name, over in relaxers(set_name, args.quick):
                    if name.endswith("default dt"):
                        dt = get_parameter_set(set_name, dict(N=N, **over)).relax_timestep
                        name = f"{over['relax']} dt {dt:.3g} (default)"
                    elif over["relax"] == "quench_damped":
                        ps = get_parameter_set(set_name, dict(N=N, **over))
                        name = (f"quench_damped {ps.relax_handoff:g} P (dt {ps.quench_timestep:.3g}"
                                f", {ps.damped_timestep:.3g})")
                    stages, row = relax_state(set_name, N, over, restart, k, tmp / "relax")
                    cells = [f"{s:,} ({sec:.1f} s)" if s is not None else "-"
                             for _, s, sec in stages]
                    print(f"| {set_name} | {label} γ={k * STEP:.2f} | {name} | "
                          + " | ".join(cells)
                          + f" | {row['Z']:.3f} | {row['Z_mu']:.3f} | {row['P']:.3g} | "
                          f"{row['P_inf']:.3f} | {row['n_m']:.3f} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

