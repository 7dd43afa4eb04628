"""The self-healing plugin cache (issue 26, case 4): an entry is trusted only with the checksum
that a probed build wrote; a damaged one is rebuilt, and a fallback to the variable-based
damping says so on stderr and in the run file.

Every test here builds into its own ``JAMFLOW_PLUGIN_DIR`` (the shared cache of running
simulations is never touched).
"""

from __future__ import annotations

import shutil

import pytest

from jamflow.io.runfile import open_run
from jamflow.simulate import SimulationError, run_simulation
from jamflow.simulate import plugin as plugin_mod
from jamflow.simulate.process import _signal_text
from jamflow.simulate.start import damping_attrs

pytestmark = pytest.mark.slow
KW = dict(protocol="finite_rate", rate=1e-2, strain_max=0.01, frame_interval=0.01, N=32,
          overrides={"prep_anneal_steps": 100}, progress=False)


@pytest.fixture(scope="module")
def built_once(tmp_path_factory):
    """One probed build (its .so and checksum), copied into each test's cache."""
    d = tmp_path_factory.mktemp("plugins")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("JAMFLOW_PLUGIN_DIR", str(d))
        mp.delenv("JAMFLOW_DAMPING_PLUGIN", raising=False)
        mp.delenv("CXX", raising=False)
        if plugin_mod.find_compiler() is None:
            pytest.skip("no C++ compiler")
        status = plugin_mod.build()
    assert status.path is not None, status.reason
    return status.path


@pytest.fixture
def cache(tmp_path, monkeypatch, built_once):
    d = tmp_path / "plugins"
    d.mkdir()
    for f in (built_once, plugin_mod.checksum_file(built_once)):
        shutil.copy2(f, d / f.name)
    monkeypatch.setenv("JAMFLOW_PLUGIN_DIR", str(d))
    monkeypatch.delenv("JAMFLOW_DAMPING_PLUGIN", raising=False)
    monkeypatch.delenv("CXX", raising=False)
    plugin_mod.damping_plugin.cache_clear()
    yield d
    plugin_mod.damping_plugin.cache_clear()


def _built(cache_dir):
    status = plugin_mod.build()
    assert status.path is not None and status.path.parent == cache_dir, status.reason
    return status.path


def test_build_writes_a_checksum_after_the_probe_and_is_then_cached(cache, capsys):
    so = _built(cache)
    assert plugin_mod.checksum_file(so).exists() and plugin_mod.verify(so) is None
    assert plugin_mod.probe(so) is None
    assert plugin_mod.build().reason == f"cached {so}"
    plugin_mod.main()  # what `make setup` prints
    assert capsys.readouterr().out.strip() == f"jamflow fix damp/affine: cached {so}"


@pytest.mark.parametrize("damage", ["garbage", "truncated", "no checksum"])
def test_a_damaged_entry_is_rebuilt_with_one_line_saying_why(cache, capsys, damage):
    so = _built(cache)
    good = so.read_bytes()
    if damage == "garbage":
        so.write_bytes(b"\x7fELF not really" * 100)
    elif damage == "truncated":
        so.write_bytes(good[: len(good) // 2])
    else:
        plugin_mod.checksum_file(so).unlink()
    # the probe sees what a run would (the truncated file kills LAMMPS with SIGBUS)
    if damage != "no checksum":
        assert plugin_mod.probe(so) is not None
    plugin_mod.main()  # `make setup` no longer says "cached" for a damaged file
    out = capsys.readouterr().out
    assert out.startswith(f"jamflow fix damp/affine: rebuilt {so} (")
    assert ("does not match its checksum" in out) != (damage == "no checksum")
    assert plugin_mod.verify(so) is None and plugin_mod.probe(so) is None
    if damage != "garbage":
        return
    # a run's process says it once, on stderr
    so.write_bytes(b"junk")
    status = plugin_mod.damping_plugin()
    err = capsys.readouterr().err.strip().splitlines()
    assert status.path == so and len(err) == 1
    assert err[0].startswith(f"jamflow: damping plugin rebuilt {so} (")


def test_a_damaged_entry_that_cannot_be_rebuilt_falls_back_saying_so(cache, capsys, monkeypatch,
                                                                    tmp_path):
    so = _built(cache)
    so.write_bytes(b"junk")
    plugin_mod.damping_plugin.cache_clear()
    monkeypatch.setattr(plugin_mod, "find_compiler", lambda: "/bin/false")
    monkeypatch.setattr(plugin_mod, "plugin_file", lambda version, compiler: so)
    status = plugin_mod.damping_plugin()
    assert status.path is None
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "falls back to atom-style variables" in err[0]
    assert "the cached entry is damaged" in err[0] and "does not match its checksum" in err[0]
    out = tmp_path / "run.h5"
    run_simulation("I", seed=1, out=out, **KW)
    with open_run(out) as run:
        assert run.attrs["damping_implementation"] == "variables"
        assert "does not match its checksum" in run.attrs["damping_fallback"]


def test_the_fallback_without_a_compiler_says_so_on_stderr_and_in_the_run_file(
        cache, capsys, monkeypatch, tmp_path):
    monkeypatch.setenv("CXX", str(tmp_path / "no-such-compiler"))
    out = tmp_path / "run.h5"
    run_simulation("I", seed=1, out=out, **KW)
    err = capsys.readouterr().err
    assert err.count("falls back to atom-style variables") == 1 and "no C++ compiler" in err
    with open_run(out) as run:
        assert run.attrs["damping_implementation"] == "variables"
        assert "no C++ compiler" in run.attrs["damping_fallback"]
    # with the plugin, the run file says that too
    monkeypatch.delenv("CXX")
    plugin_mod.damping_plugin.cache_clear()
    out2 = tmp_path / "run2.h5"
    run_simulation("I", seed=1, out=out2, **KW)
    with open_run(out2) as run:
        assert run.attrs["damping_implementation"] == "plugin"
        assert run.attrs["damping_fallback"] == ""


def test_a_plugin_that_fails_to_load_is_named_in_the_run_error(cache, monkeypatch, tmp_path):
    bad = tmp_path / "bad.so"
    bad.write_bytes(b"garbage")
    import jamflow.simulate.inputs as inputs

    monkeypatch.setattr(inputs, "damping_plugin", lambda: plugin_mod.PluginStatus(bad, "test"))
    with pytest.raises(SimulationError, match=rf"Open of file {bad} failed.*; then ERROR: "
                       r"Unrecognized fix style 'damp/affine'"):
        run_simulation("I", seed=1, out=tmp_path / "run.h5", **KW)


def test_crash_signals_are_explained():
    assert "SIGBUS" in _signal_text(7) and "damaged shared library" in _signal_text(7)
    assert "SIGKILL" in _signal_text(9)
    assert damping_attrs("fix             visc all damp/affine 0.001 1.0") == {
        "damping_implementation": "plugin", "damping_fallback": ""}
    assert damping_attrs("# atom-style variables: fix damp/affine is not available (why)\n"
                         "variable        dampx atom 1.0*v_gdot*(y-ylo)\n"
                         "fix             viscaff all addforce v_dampx 0.0 0.0\n") == {
        "damping_implementation": "variables", "damping_fallback": "why"}
