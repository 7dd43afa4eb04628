"""A run started from a prepared packing is the same run as one that prepares its own."""

from __future__ import annotations

import numpy as np
import pytest

from jamflow.io.runfile import open_run
from jamflow.simulate import prepare_packing, run_simulation


@pytest.mark.slow
@pytest.mark.parametrize("protocol,kw", [
    ("finite_rate", dict(rate=5e-3, strain_max=0.03, frame_interval=0.01)),
    ("quasistatic", dict(strain_max=0.02, frame_interval=0.01)),
])
def test_packing_start_reproduces_a_fresh_run(tmp_path, protocol, kw):
    set_name = "I" if protocol == "finite_rate" else "II"
    over = {"N": 32, "qs_tol": 1e-7, "qs_max_steps": 200000}
    pack = prepare_packing(set_name, 4, tmp_path / "pack.h5", overrides=over, progress=False)
    with open_run(pack) as p:
        assert len(p) == 1 and p.frame(0).strain == 0.0
    a = run_simulation(set_name, seed=4, protocol=protocol, out=tmp_path / "a.h5",
                       overrides=over, packing=pack, progress=False, **kw)
    b = run_simulation(set_name, seed=4, protocol=protocol, out=tmp_path / "b.h5",
                       overrides=over, progress=False, **kw)
    with open_run(a) as ra, open_run(b) as rb:
        assert len(ra) == len(rb) == round(kw["strain_max"] / kw["frame_interval"]) + 1
        assert ra.attrs["packing"] == str(pack)
        # frame 0 too: LAMMPS writes it from the packing with this run's model and rate
        for k in range(len(ra)):
            fa, fb = ra.frame(k), rb.frame(k)
            assert fa.strain == pytest.approx(fb.strain)
            np.testing.assert_allclose(fa["pos"], fb["pos"], atol=1e-9)
            np.testing.assert_allclose(fa["vel"], fb["vel"], atol=1e-9)
            np.testing.assert_allclose(fa.meta["pxy"], fb.meta["pxy"], rtol=1e-6, atol=1e-12)


@pytest.mark.slow
def test_packing_serves_other_rates_and_time_steps(tmp_path):
    # the preparation has its own time step: a packing prepared with Table I's dt is sheared
    # at dt = 0.01, and frame 0 carries the run's own streaming profile gdot (y - ylo), not
    # that of the preparation's frame 0
    over = {"N": 32, "prep_anneal_steps": 200}
    pack = prepare_packing("I", 2, tmp_path / "pack.h5", overrides=over, progress=False)
    rate = 3e-3
    out = run_simulation("I", seed=2, protocol="finite_rate", rate=rate, strain_max=0.01,
                         frame_interval=0.01, out=tmp_path / "a.h5",
                         overrides={**over, "dt": 0.01}, packing=pack, progress=False)
    with open_run(pack) as p, open_run(out) as r:
        f0, p0 = r.frame(0), p.frame(0)
        np.testing.assert_array_equal(f0["pos"], p0["pos"])
        stream = rate * (f0["pos"][:, 1] - f0.origin[1])
        np.testing.assert_allclose(f0["vel"][:, 0], stream, rtol=0, atol=1e-15)
        assert np.all(f0["vel"][:, 1] == 0)
        assert r.attrs["params"]["dt"] == 0.01 and len(r) == 2


def test_packing_with_other_parameters_is_refused(tmp_path):
    pack = prepare_packing("I", 1, tmp_path / "pack.h5", overrides={"N": 16}, progress=False)
    with pytest.raises(ValueError, match="other parameters"):
        run_simulation("I", seed=1, protocol="finite_rate", rate=5e-3, strain_max=0.01,
                       frame_interval=0.01, out=tmp_path / "x.h5",
                       overrides={"N": 16, "phi": 0.8}, packing=pack, progress=False)
    with pytest.raises(ValueError, match="seed"):
        run_simulation("I", seed=2, protocol="finite_rate", rate=5e-3, strain_max=0.01,
                       frame_interval=0.01, out=tmp_path / "y.h5", overrides={"N": 16},
                       packing=pack, progress=False)
