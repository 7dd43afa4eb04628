"""Lean frames and thinning with real LAMMPS runs: stored LAMMPS forces against the contact
sums recomputed on load, and a thinned run's analysis against the unthinned run's."""

import numpy as np
import pandas as pd
import pytest

from jamflow.analysis.run import analyze_run
from jamflow.campaign.config import Campaign
from jamflow.io.runfile import contact_sums, open_run
from jamflow.simulate import run_simulation
from jamflow.simulate.plan import parse_row_analysis

pytestmark = pytest.mark.slow

SMALL = dict(N=32, phi=0.85, prep_max_iter=3000, prep_anneal_steps=200)
KW = dict(seed=5, protocol="finite_rate", rate=1e-2, strain_max=0.06, frame_interval=0.01,
          progress=False)


def test_recomputed_forces_match_lammps_without_damping(tmp_path):
    # with every damping off LAMMPS's per-atom force and torque are contact sums only
    out = tmp_path / "undamped.h5"
    run_simulation("II", out=out, overrides=dict(SMALL, eta=0.0, eta_n=0.0, eta_t=0.0),
                   store_forces=True, **KW)
    with open_run(out) as run:
        assert run.attrs["store_forces"] is True
        loaded = 0
        for fr in run:
            assert fr.forces_stored
            force, torque = contact_sums(fr.arrays)
            scale = max(1e-300, float(np.abs(fr["force"]).max()))
            np.testing.assert_allclose(force, fr["force"], rtol=0, atol=1e-12 * scale + 1e-15)
            np.testing.assert_allclose(torque, fr["torque"], rtol=0,
                                       atol=1e-12 * scale + 1e-15)
            loaded += fr.index > 0 and np.abs(fr["torque"]).max() > 1e-6
        assert loaded >= 3  # sheared frames with real torques were compared


def test_thinned_run_analysis_equals_full_run(tmp_path):
    entry = Campaign.from_config({"campaign": {"I": {"protocol": "finite_rate",
                                                     "rates": [1e-2], "seeds": [5]}}})
    options = [a.cli_args() for a in entry.entry("I").analyses]
    full, thin = tmp_path / "full.h5", tmp_path / "thin.h5"
    run_simulation("I", out=full, overrides=SMALL, **KW)
    run_simulation("I", out=thin, overrides=SMALL, store_every=4, row_analyses=options, **KW)
    with open_run(thin) as run:
        assert np.flatnonzero(run.kept).tolist() == [0, 4, 6] and run.complete
        assert not run.frame(0).forces_stored
    for o in options:
        kw = parse_row_analysis(o)
        want, got = analyze_run(full, **kw), analyze_run(thin, **kw)
        assert len(got) == 7
        pd.testing.assert_frame_equal(got, want, check_exact=False, rtol=1e-12, atol=1e-15)


def test_resumed_thinned_run(tmp_path):
    # stop at strain 0.03 (frame 3 is then the last, so kept), resume to 0.06; the reference
    # is split at the same frame (a restart continues to round-off, not bit for bit)
    options = ["--epsilon 1e-12 --contacts geometric --k 3 --l 2"]
    full, split = tmp_path / "full.h5", tmp_path / "split.h5"
    for out, thin in ((full, {}), (split, dict(store_every=4, row_analyses=options))):
        run_simulation("I", out=out, overrides=SMALL, **thin, **dict(KW, strain_max=0.03))
        run_simulation("I", out=out, overrides=SMALL, resume=True, **thin, **KW)
    with open_run(split) as run:
        assert len(run) == 7 and run.complete
        assert np.flatnonzero(run.kept).tolist() == [0, 3, 4, 6]
    kw = parse_row_analysis(options[0])
    pd.testing.assert_frame_equal(analyze_run(split, **kw), analyze_run(full, **kw),
                                  check_exact=False, rtol=1e-12, atol=1e-15)


def test_ingest_store_forces(tmp_path):
    from jamflow.io.dumps import read_dump
    from jamflow.io.ingest import ingest

    out = tmp_path / "kept.h5"
    run_simulation("I", out=out, overrides=SMALL, keep_files=True, **dict(KW, strain_max=0.02))
    frames = tmp_path / "kept.lammps" / "frames"
    lean, forces = tmp_path / "lean.h5", tmp_path / "forces.h5"
    for path, store in ((lean, False), (forces, True)):
        ingest([str(frames / "atoms.*.dump")], [str(frames / "contacts.*.dump")], path,
               progress=False, store_forces=store)
    last = max(frames.glob("atoms.*.dump"), key=lambda p: int(p.name.split(".")[1]))
    block = next(read_dump(last))
    order = np.argsort(block.column("id"))
    dumped = np.stack([block.column("fx"), block.column("fy")], axis=1)[order]
    with open_run(lean) as a, open_run(forces) as b:
        fa, fb = a.frame(-1), b.frame(-1)
        assert fb.forces_stored and not fa.forces_stored
        np.testing.assert_array_equal(fb["force"], dumped)
        np.testing.assert_array_equal(fb["torque"], block.column("tqz")[order])
        # damped shear: LAMMPS's totals hold -eta m v besides the contact sums
        np.testing.assert_array_equal(fa["force"], contact_sums(fb.arrays)[0])
        assert np.abs(fa["force"] - fb["force"]).max() > 1e-6
