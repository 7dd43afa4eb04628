"""Is the dt bound the fastest mode of real packings? Linearized frames, and a measured blow-up.

    python benchmarks/dt_bound.py results/II/quasistatic/rate~0/seed~1/run.h5 \\
        results/IV/quasistatic/rate~0/seed~1/run.h5 [--every 10] [--blowup]

For every ``--every``-th frame of each run: the largest frequency omega_real of the contact
springs linearized around the frame (:mod:`jamflow.analysis.linear_modes`: normal springs and, with
friction, tangential ones with the spins), against the bound omega_bound of
:meth:`jamflow.params.ParameterSet.contact_mode_frequencies`, and dt * omega_real at the quench's
default relax dt (0.9 of its bound) and at the dt of the relaxer before issue 17 (0.06 for II and
F0, 0.177 for IV: 0.9 x 0.1 of the normal binary collision time, or of 0.2 / eta_n).

``--blowup`` checks the linearization by the dynamics themselves: the frame's disks (no
tangential history, which does not change the stiffness) are run with the undamped contact law
in LAMMPS with the Coulomb cap lifted (mu = 1e6: a capped spring cannot grow, so an unstable
tangential mode would chatter at the cap, sliding the contact, instead of blowing up), from
random velocities of 1e-8, at dt = x / omega_real, x = 1.8 ... 2.3, and the kinetic energy
after 400 steps is compared with that after 200. Velocity Verlet is unstable for
dt * omega > 2, so from the first x above the true 2 / omega_max the ratio is orders of
magnitude; below it the energy stays bounded (no damping: ratios of order one).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import tempfile
from pathlib import Path

import numpy as np

from jamflow.analysis.linear_modes import fastest_contact_mode
from jamflow.io.runfile import open_run
from jamflow.params import ParameterSet
from jamflow.simulate import SimulationError, model_block, run_lammps
from jamflow.simulate.inputs import contact_law

#: the quench's relax dt before issue 17, per set (0.9 x min(0.1 t_c, 0.2 / eta_n))
OLD_RELAX_DT = {"I": 0.06, "II": 0.06, "F0": 0.06, "III": 0.177, "IV": 0.177}
BLOWUP_FACTORS = (1.8, 1.9, 1.95, 2.0, 2.05, 2.1, 2.2, 2.3)


def frame_omega(frame, ps: ParameterSet) -> float:
    a = frame.arrays
    return fastest_contact_mode(np.asarray(a["radius"]), np.asarray(a["mass"]),
                                np.asarray(a["ci"]), np.asarray(a["cj"]),
                                np.asarray(a["branch"]).reshape(-1, 2), ps.k_n, ps.k_t,
                                tangential=ps.mu > 0)


def data_file(frame, ps: ParameterSet) -> str:
    """A LAMMPS data file of the frame's disks (ids, types, positions), box and tilt."""
    a = frame.arrays
    b = frame.box
    xlo, ylo = (float(v) for v in frame.origin)
    lines = ["# frame for dt_bound.py", "", f"{len(a['radius'])} atoms", "2 atom types", "",
             f"{xlo!r} {xlo + b.Lx!r} xlo xhi", f"{ylo!r} {ylo + b.Ly!r} ylo yhi",
             "-0.5 0.5 zlo zhi", f"{b.xy!r} 0.0 0.0 xy xz yz", "", "Atoms # sphere", ""]
    for k, (r, (x, y)) in enumerate(zip(a["radius"], a["pos"], strict=True), start=1):
        t = 1 if r < 0.5 * (ps.d_small + ps.d_large) / 2 else 2
        lines.append(f"{k} {t} {2 * float(r)!r} {ps.rho!r} {float(x)!r} {float(y)!r} 0.0")
    return "\n".join(lines) + "\n"


def blows_up(frame, ps: ParameterSet, dt: float, work: Path) -> float:
    """Kinetic energy after 400 steps at ``dt`` over that after 200 (inf: LAMMPS failed)."""
    work.mkdir(parents=True, exist_ok=True)
    (work / "frame.data").write_text(data_file(frame, ps))
    text = "\n".join([
        "units lj", "dimension 2", "atom_style sphere", "boundary p p p", "comm_modify vel yes",
        "read_data frame.data", f"set group all density/disc {ps.rho!r}",
        model_block(ps, thermo_every=10**9),
        contact_law(dataclasses.replace(ps, mu=1e6 if ps.mu > 0 else 0.0), damped=False),
        "unfix visrot" if ps.eta > 0 else "", f"timestep {dt!r}",
        "velocity all create 1.0 4928459 dist gaussian", "velocity all scale 1e-8",
        "run 200", "variable ke1 equal $(ke)", "run 200",
        'print "KE $(ke/v_ke1:%.6g)" file ke.txt',
    ]) + "\n"
    try:
        run_lammps(text, "blowup.in", work, label=f"blow-up dt {dt:.4g}")
    except SimulationError:  # atoms lost or non-finite energies: blown up
        return float("inf")
    return float((work / "ke.txt").read_text().split()[1])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", metavar="RUN_H5")
    ap.add_argument("--every", type=int, default=10, help="every k-th frame")
    ap.add_argument("--blowup", action="store_true", help="also run the blow-up scan")
    args = ap.parse_args(argv)
    print("| run | set | frames | omega_real (max) | omega_bound | real / bound | "
          "dt*omega_real at the default relax dt | at the old relax dt |")
    print("|---|---|---|---|---|---|---|---|")
    for path in args.runs:
        with open_run(path) as run:
            ps = ParameterSet.from_dict(run.attrs["params"])
            frames = list(run)[::args.every]
            omegas = [frame_omega(fr, ps) for fr in frames]
            k = int(np.argmax(omegas))
            w = omegas[k]
            bound = max(ps.contact_mode_frequencies().values())
            old = OLD_RELAX_DT.get(ps.name, float("nan"))
            print(f"| {path} | {ps.name} | {len(frames)} | {w:.3f} | {bound:.3f} | "
                  f"{w / bound:.3f} | {ps.relax_timestep * w:.3f} "
                  f"(dt {ps.relax_timestep:.4g}) | {old * w:.3f} (dt {old:g}) |", flush=True)
            print(f"  dt bounds of set {ps.name}: " + ", ".join(
                f"{k} {v:.3g}" for k, v in sorted(ps.dt_bounds().items(), key=lambda kv: kv[1]))
                + f"; dt_max {ps.dt_max:.3g}, quench relax dt max {ps.relax_dt_max:.3g}")
            if args.blowup:
                with tempfile.TemporaryDirectory(prefix="dt_bound_") as tmp:
                    growth = [(x, blows_up(frames[k], ps, x / w, Path(tmp) / f"x{x}"))
                              for x in BLOWUP_FACTORS]
                print(f"  blow-up scan of frame {frames[k].index} (KE after 400 steps / "
                      "after 200, at dt = x / omega_real): "
                      + ", ".join(f"x = {x:g}: {g:.3g}" for x, g in growth), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
