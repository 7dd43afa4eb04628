"""How the global damping convention changes a finite-rate run (issue 10, item 6).

SI eqs. (7)-(8) write -eta v_i and -eta Omega_i with one eta for every particle (Table I gives
eta in units of the mass unit m). jamflow has three switches (jamflow.params): the coefficient
(eta_mass_scaled: -eta m_i v or one -eta v for all), translation relative to the affine flow
(damping: affine; absolute damping holds the bulk back under Lees-Edwards and is not studied),
and rotation against zero or against the affine vorticity -gdot/2 (rot_damping). For each
convention this runs sets I (mu = 1, eta = 1/0.35) and III (mu = 0.1, eta = 10) at N = 256,
one rate, and prints the means over frames with strain >= 0.1 of n_m, Z_mu, the shear stress
-sigma_xy, the fraction of non-rattler-free frames, and the mean spin over the affine -gdot/2.

    python benchmarks/damping_conventions.py            # 2 sets x 4 conventions x 2 seeds
    python benchmarks/damping_conventions.py --quick    # N = 128, strain 0.12, one seed
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

from jamflow.analysis.run import analyze_run
from jamflow.io.runfile import open_run
from jamflow.simulate import run_simulation

CONVENTIONS = {
    # name: (eta_mass_scaled, rot_damping)
    "m_i, spin vs 0": (True, "absolute"),
    "m_i, spin vs -gdot/2": (True, "affine"),
    "SI: one eta, spin vs 0": (False, "absolute"),
    "one eta, spin vs -gdot/2": (False, "affine"),
}


def one(set_name, conv, seed, n, rate, strain, root: Path) -> dict:
    mass_scaled, rot = CONVENTIONS[conv]
    out = root / f"{set_name}_{mass_scaled}_{rot}_{seed}.h5"
    run_simulation(set_name, seed=seed, protocol="finite_rate", rate=rate, strain_max=strain,
                   frame_interval=0.01, out=out, progress=False,
                   overrides={"N": n, "eta_mass_scaled": mass_scaled, "rot_damping": rot,
                              "damping": "affine"})
    table = analyze_run(out)
    late = table[table["strain"] >= 0.1 - 1e-9]
    with open_run(out) as run:
        spins = [float(np.mean(run.frame(k)["omega"])) for k in range(len(run))
                 if run.frame(k).strain >= 0.1 - 1e-9]
    return dict(n_m=late["n_m"].mean(), Z_mu=late["Z_mu"].mean(),
                shear=late["shear_stress"].mean(), empty=late["Z_mu"].isna().mean(),
                spin=float(np.mean(spins)) / (-0.5 * rate))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="N = 128, strain 0.12, one seed")
    ap.add_argument("--rate", type=float, default=2e-3)
    args = ap.parse_args(argv)
    n, strain, seeds = (128, 0.12, [1]) if args.quick else (256, 0.3, [1, 2])
    print(f"finite rate {args.rate:g}, N = {n}, strain 0..{strain}, seeds {seeds}; means over "
          "frames with strain >= 0.1 (and over seeds)")
    print(f"{'set':>4} {'convention':<26} {'n_m':>7} {'Z_mu':>7} {'-sxy':>10} {'empty':>6} "
          f"{'<w>/(-gdot/2)':>14}")
    with tempfile.TemporaryDirectory(prefix="jamflow-damping-") as tmp:
        for set_name in ("I", "III"):
            for conv in CONVENTIONS:
                rows = [one(set_name, conv, s, n, args.rate, strain, Path(tmp)) for s in seeds]
                m = {k: float(np.nanmean([r[k] for r in rows])) for k in rows[0]}
                print(f"{set_name:>4} {conv:<26} {m['n_m']:>7.3f} {m['Z_mu']:>7.3f} "
                      f"{m['shear']:>10.3e} {m['empty']:>6.2f} {m['spin']:>14.3f}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
