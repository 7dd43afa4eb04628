"""Is damped relaxation at its stability-bound dt the SI's damped dynamics at Table I's dt?

    python benchmarks/relax_dt_equivalence.py [--set IV] [--N 128] [--seeds 1,2]
        [--strain-max 0.02] [--dts 0,0.033,0.002] [--slow-every 2] [--slow-max-steps 2000000]

For each seed a run with the set's default relaxer (set IV: ``relax: damped`` at 0.9 of its
stability bound, dt 0.133) gives the states; every strain step k (frame k-1 plus the strain
step, the affine ramp of templates/qs_step.in) is then relaxed again by damped dynamics at each
dt of ``--dts`` (0: the default dt), from the same state, and the frame at rest analysed as the
campaign does (SI epsilon, set IV with weak contacts sliding, rattlers by the angle rule). The
last dt (Table I's 0.002 by default) costs ~66x the steps of the first, so it relaxes only
every ``--slow-every``-th jammed strain step (P >= 1e-7 at the first dt), with its own step
cap. Prints per strain step the
steps, P, n_m, Z_NR, Z_mu and P_inf at each dt, then the mean |difference| of each observable
from the last dt over the steps balanced at every dt.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
from bench_relax import run_and_read, step_and_relax_input

from jamflow.analysis import AnalysisParams, analyze_frame
from jamflow.analysis.rattlers import default_rattler_rule
from jamflow.io.forcebalance import frame_balance
from jamflow.io.runfile import open_run
from jamflow.params import get_parameter_set
from jamflow.simulate.run import run_simulation

STRAIN_STEP = {"IV": 0.0025, "II": 0.005, "F0": 0.005}
QUANTITIES = ("pressure", "n_m", "Z_NR", "Z_mu", "P_inf")


def relax_step(ps, restart: Path, k: int, step: float, work: Path) -> dict:
    """Frame k-1 + one strain step relaxed by ``ps``'s relaxer: steps (None if not balanced
    within the cap) and the analysed frame at rest."""
    text = step_and_relax_input(ps, restart, k, tols=(ps.qs_tol / 2,), step=step)
    stages, frame = run_and_read(text, work, ps)
    params = AnalysisParams(mu=ps.mu, weak_as_sliding=ps.name == "IV",
                            rattler_rule=default_rattler_rule("quasistatic"))
    row = analyze_frame(frame.network, params).row
    bal = frame_balance(frame.arrays).balanced(ps.qs_tol, ps.qs_tol_rel)
    steps = stages[0][1]
    return dict(steps=steps if steps is not None else -1, balanced=bal and steps is not None,
                **{q: row[q] for q in QUANTITIES})


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--set", default="IV")
    ap.add_argument("--N", type=int, default=128)
    ap.add_argument("--seeds", default="1,2")
    ap.add_argument("--strain-max", type=float, default=0.02)
    ap.add_argument("--dts", default="0,0.033,0.002")
    ap.add_argument("--slow-every", type=int, default=2)
    ap.add_argument("--max-steps", type=int, default=1_000_000)
    ap.add_argument("--slow-max-steps", type=int, default=3_000_000)
    args = ap.parse_args(argv)
    dts = [float(x) for x in args.dts.split(",")]
    step = STRAIN_STEP[args.set]
    rows = []
    with tempfile.TemporaryDirectory(prefix="relax_dt_") as tmp:
        tmp = Path(tmp)
        for seed in (int(s) for s in args.seeds.split(",")):
            out = tmp / f"{args.set}.{seed}.h5"
            run_simulation(args.set, seed=seed, protocol="quasistatic",
                           strain_max=args.strain_max, frame_interval=step, out=out,
                           overwrite=True, overrides=dict(N=args.N), keep_files=True,
                           progress=False)
            with open_run(out) as run:
                n = run.n_frames if hasattr(run, "n_frames") else len(list(run))
            wd = out.with_name(out.stem + ".lammps")
            jammed_seen = 0
            for k in range(1, n):
                for i, dt in enumerate(dts):
                    last = i == len(dts) - 1
                    if last:
                        # the slow dt relaxes every slow_every-th jammed step (P >= 1e-7 at
                        # the first dt): the unjammed ones creep for 10^6 steps and more there
                        first = [r for r in rows if r["seed"] == seed and r["k"] == k][0]
                        if first["pressure"] < 1e-7:
                            continue
                        jammed_seen += 1
                        if (jammed_seen - 1) % args.slow_every:
                            continue
                    ps = get_parameter_set(args.set, dict(
                        N=args.N, relax="damped", relax_dt=dt,
                        qs_max_steps=args.slow_max_steps if last else args.max_steps))
                    r = relax_step(ps, wd / "restarts" / f"frame.{k - 1}.restart", k, step,
                                   tmp / "relax")
                    rows.append(dict(seed=seed, k=k, dt=ps.relax_timestep, **r))
                    print(f"# seed {seed} step {k} dt {ps.relax_timestep:.4g}: {r}",
                          file=sys.stderr, flush=True)
    import pandas as pd
    t = pd.DataFrame(rows)
    dtv = sorted(t.dt.unique(), reverse=True)
    print(f"## set {args.set}, N = {args.N}, seeds {args.seeds}, strain steps of {step} to "
          f"{args.strain_max}; damped dynamics at dt {', '.join(f'{d:.4g}' for d in dtv)}\n")
    print("| seed | step | " + " | ".join(f"dt {d:.3g}: steps, P, n_m, Z_NR, Z_mu, P_inf"
                                         for d in dtv) + " |")
    print("|---|---|" + "---|" * len(dtv))
    for (seed, k), g in t.groupby(["seed", "k"]):
        cells = []
        for d in dtv:
            r = g[g.dt == d]
            if r.empty:
                cells.append("-")
                continue
            r = r.iloc[0]
            mark = "" if r.balanced else " (not balanced)"
            cells.append(f"{r.steps:,}{mark}, {r.pressure:.3g}, {r.n_m:.3f}, {r.Z_NR:.3f}, "
                         f"{r.Z_mu:.3f}, {r.P_inf:.3f}")
        print(f"| {seed} | {k} | " + " | ".join(cells) + " |")
    ref = dtv[-1]
    both = t.pivot_table(index=["seed", "k"], columns="dt", values=list(QUANTITIES)
                         + ["balanced", "steps"], aggfunc="first")
    print(f"\nmean |difference| from dt {ref:.3g} over the steps balanced at every dt "
          "(jammed: P >= 1e-7 at the reference):\n")
    print("| dt | steps | median steps | " + " | ".join(
        ["|dlog10 P| (jammed)", "|d n_m|", "|d Z_NR|", "|d Z_mu|", "|d P_inf|"]) + " |")
    print("|---|---|---|---|---|---|---|---|")
    ok = both["balanced"].fillna(False).astype(bool).all(axis=1)
    good = both[ok]
    for d in dtv:
        jam = good["pressure"][ref] >= 1e-7
        dlp = np.abs(np.log10(good["pressure"][d][jam] / good["pressure"][ref][jam])).mean()
        diffs = [np.abs(good[q][d] - good[q][ref]).mean() for q in ("n_m", "Z_NR", "Z_mu",
                                                                      "P_inf")]
        print(f"| {d:.4g} | {len(good)} | {good['steps'][d].median():,.0f} | {dlp:.3g} | "
              + " | ".join(f"{v:.3g}" for v in diffs) + " |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
