"""The compiled fix damp/affine against the variable-based damping it replaces.

Both render SI eqs. (7)-(8) relative to the affine flow; the plugin must give the same forces
and spins to round-off (it repeats the same arithmetic), for every combination of affine and
absolute translation and spin. The spin of disks without contacts is also checked against its
hand-derived relaxation, -gdot/2 (1 - exp(-t g/I)), which a spin damping that read a stale
omega would miss. Without a compiler the variable-based damping is chosen.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from jamflow.io.runfile import open_run
from jamflow.simulate import plugin as plugin_mod
from jamflow.simulate import prepare_packing, run_simulation
from jamflow.simulate.inputs import damping_blocks, fresh_input
from jamflow.simulate.plan import make_plan
from lammps_helpers import params

pytestmark = pytest.mark.slow

DENSE = dict(N=64, phi=0.84, prep_max_iter=3000, prep_anneal_steps=200)


@pytest.fixture(scope="module")
def plugin_path():
    status = plugin_mod.build()
    if status.path is None and plugin_mod.find_compiler() is None:
        pytest.skip(f"no plugin: {status.reason}")
    assert status.path is not None, status.reason  # a compiler that cannot build it is a bug
    return status.path


def _use_plugin(monkeypatch, on: bool) -> None:
    plugin_mod.damping_plugin.cache_clear()
    monkeypatch.setenv("JAMFLOW_DAMPING_PLUGIN", "1" if on else "0")


@pytest.fixture(scope="module")
def packing(tmp_path_factory):
    path = tmp_path_factory.mktemp("pack") / "pack.h5"
    return prepare_packing("I", 3, path, overrides=DENSE, progress=False)


@pytest.mark.parametrize("mode", [
    dict(damping="affine", rot_damping="affine"),
    dict(damping="absolute", rot_damping="affine"),
    dict(damping="affine", rot_damping="absolute"),
    dict(damping="affine", rot_damping="affine", eta_mass_scaled=True),
])
def test_plugin_gives_the_variable_damping_forces_and_spins(tmp_path, monkeypatch, plugin_path,
                                                            packing, mode):
    runs = {}
    for on in (True, False):
        _use_plugin(monkeypatch, on)
        out = tmp_path / f"{'plugin' if on else 'vars'}.h5"
        # 300 steps of a jammed packing sheared fast: contacts slide, spins are driven
        run_simulation("I", seed=3, protocol="finite_rate", rate=2e-2, strain_max=0.012,
                       frame_interval=0.004, out=out, overrides={**DENSE, **mode},
                       packing=packing, store_forces=True, progress=False)
        with open_run(out) as run:
            text = run.attrs["lammps_resume_inputs"][-1]
            assert ("fix             visc all damp/affine" in text) == on
            runs[on] = [{k: fr[k].copy() for k in ("pos", "vel", "omega", "force", "torque",
                                                    "ft")} for fr in run]
    _use_plugin(monkeypatch, True)
    assert len(runs[True]) == len(runs[False]) == 4
    for a, b in zip(runs[True], runs[False], strict=True):
        assert a["ft"].shape == b["ft"].shape and a["ft"].size > 0
        for key in a:
            scale = max(np.abs(b[key]).max(), 1e-300)
            np.testing.assert_allclose(a[key], b[key], rtol=0, atol=1e-12 * scale,
                                       err_msg=key)
    # the contacts drive the spins away from the vorticity -gdot/2
    assert np.abs(runs[True][-1]["omega"] + 0.5 * 2e-2).max() > 0.2 * 0.5 * 2e-2


@pytest.mark.parametrize("plugin_on", [True, False])
@pytest.mark.parametrize("damping", ["affine", "absolute"])
def test_free_spins_relax_to_the_vorticity(tmp_path, monkeypatch, plugin_path, plugin_on,
                                           damping):
    # a dilute packing: most disks never touch, so each spin relaxes from 0 towards -gdot/2 at
    # its rate g/I: omega(t) = -gdot/2 (1 - exp(-t g/I)), t = strain / gdot
    _use_plugin(monkeypatch, plugin_on)
    rate = 0.01
    over = dict(N=32, phi=0.2, prep_anneal_steps=0, damping=damping, rot_damping="affine",
                eta=0.05)
    out = tmp_path / "dilute.h5"
    run_simulation("I", seed=1, protocol="finite_rate", rate=rate, strain_max=0.004,
                   frame_interval=0.001, out=out, overrides=over, progress=False)
    _use_plugin(monkeypatch, True)
    with open_run(out) as run:
        ps = run.attrs["params"]
        m = [math.pi * ps["rho"] * (d / 2) ** 2 for d in (1.0, ps["diameter_ratio"])]
        for fr in list(run)[1:]:
            t = fr.strain / rate
            free = np.ones(len(fr["omega"]), bool)
            free[fr["ci"]] = free[fr["cj"]] = False
            assert free.sum() > 20
            kind = fr["type"] - 1
            r = fr["radius"]
            k = ps["eta"] / (0.5 * np.array(m)[kind] * r * r)
            want = -0.5 * rate * (1 - np.exp(-k * t))
            # frames hold the half-step spin of the force evaluation, ~dt/2 behind
            np.testing.assert_allclose(fr["omega"][free], want[free], rtol=2e-2)


def test_fallback_without_a_compiler(monkeypatch, tmp_path):
    monkeypatch.setenv("CXX", str(tmp_path / "no-such-compiler"))
    monkeypatch.delenv("JAMFLOW_DAMPING_PLUGIN", raising=False)
    plugin_mod.damping_plugin.cache_clear()
    try:
        status = plugin_mod.damping_plugin()
        assert status.path is None and "no C++ compiler" in status.reason
        ps = params(N=64)
        text = fresh_input(ps, 1, make_plan(ps, "finite_rate", 0.01, 1e-3, 0.005))
        assert "plugin" not in text and "fix             viscaff all addforce v_dampx" in text
        assert "fix             visrot all set 1 0 group all omega 0.0 0.0 v_wdamp" in text
        assert "no C++ compiler" in text  # the run file's input says why
    finally:
        plugin_mod.damping_plugin.cache_clear()


def test_plugin_cache_is_keyed_by_version_source_and_compiler(monkeypatch, tmp_path):
    monkeypatch.setenv("JAMFLOW_PLUGIN_DIR", str(tmp_path))
    a = plugin_mod.plugin_file("2025.7.22", "/usr/bin/c++")
    assert a.parent == tmp_path
    assert a != plugin_mod.plugin_file("2025.7.23", "/usr/bin/c++")
    assert a != plugin_mod.plugin_file("2025.7.22", "/usr/bin/clang++")


def test_plugin_block_arguments():
    ps = params(eta=2.0, eta_mass_scaled=True)
    trans, rot = damping_blocks(ps, affine=True, rate=1e-3, plugin=plugin_mod.Path("/x.so"))
    d1, d2 = (math.exp(-ps.dt * k) for k in ps.rotational_damping_rates())
    g1, g2 = ps.damping_coefficients()
    assert "plugin          load /x.so" in trans
    assert (f"fix             visc all damp/affine 0.001 {g1!r} scale 2 {g2 / g1!r} "
            f"stream 2.0 mass spin {d1!r} {d2!r}") in trans
    assert rot.startswith("# rotational damping") and "unfix           visrot" in rot
