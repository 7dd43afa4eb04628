"""fix damp/affine against the variable-based damping: the largest difference in every frame.

One jammed packing (set I, phi = 0.84) is sheared with each damping combination, once with the
compiled plugin and once with atom-style variables (JAMFLOW_DAMPING_PLUGIN=0), and the script
prints the largest absolute difference of positions, velocities, spins, forces and torques
over all frames. 0 means bitwise identical.

    python benchmarks/damping_equivalence.py              # N = 256, 5000 steps, ~1 minute
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

import numpy as np

from jamflow.io.runfile import open_run
from jamflow.simulate import plugin, prepare_packing, run_simulation

MODES = (
    {},
    {"damping": "absolute"},
    {"rot_damping": "absolute"},
    {"eta_mass_scaled": True},
)
KEYS = ("pos", "vel", "omega", "force", "torque")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--N", type=int, default=256)
    ap.add_argument("--rate", type=float, default=2e-3)
    ap.add_argument("--strain", type=float, default=0.02, help="0.02 at 2e-3: 5000 steps")
    args = ap.parse_args(argv)
    over = dict(N=args.N, phi=0.84, prep_max_iter=3000, prep_anneal_steps=200)
    print(f"fix damp/affine: {plugin.build().reason}")
    with tempfile.TemporaryDirectory(prefix="jamflow-eq-") as tmp:
        pack = prepare_packing("I", 3, Path(tmp) / "pack.h5", overrides=over, progress=False)
        for mode in MODES:
            frames = {}
            for on in ("1", "0"):
                os.environ["JAMFLOW_DAMPING_PLUGIN"] = on
                plugin.damping_plugin.cache_clear()
                out = Path(tmp) / f"run{on}.h5"
                run_simulation("I", seed=3, protocol="finite_rate", rate=args.rate,
                               strain_max=args.strain, frame_interval=args.strain / 2,
                               out=out, overrides={**over, **mode}, packing=pack,
                               store_forces=True, progress=False, overwrite=True)
                with open_run(out) as run:
                    frames[on] = [{k: fr[k].copy() for k in KEYS} for fr in run]
            diff = {k: max(float(np.abs(a[k] - b[k]).max())
                           for a, b in zip(frames["1"], frames["0"], strict=True))
                    for k in KEYS}
            print(f"{mode or 'default (affine translation and spin)'}: "
                  + ", ".join(f"{k} {v:.3g}" for k, v in diff.items()), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
