"""Failures come out clearly: LAMMPS's ERROR line with the run's name; bad sets never start."""

import pytest

import jamflow.simulate.inputs as sim_inputs
import jamflow.simulate.run as sim_run
from jamflow.io.runfile import open_run
from jamflow.simulate import SimulationError, run_lammps, run_simulation

pytestmark = pytest.mark.slow


def test_lammps_error_names_run_and_quotes_error_line(tmp_path):
    # atoms flying out of a non-periodic box: LAMMPS stops with "Lost atoms"
    text = "\n".join([
        "units lj", "dimension 2", "atom_style sphere", "boundary f f p",
        "region box block 0 5 0 5 -0.5 0.5", "create_box 1 box",
        "create_atoms 1 single 2.5 2.5 0.0", "velocity all set 100.0 0.0 0.0",
        "fix 1 all nve/sphere", "fix 2 all enforce2d", "thermo 1", "run 100",
    ])
    with pytest.raises(SimulationError) as info:
        run_lammps(text, "lost.in", tmp_path, label="my-lost-run")
    msg = str(info.value)
    assert "run my-lost-run" in msg
    assert "ERROR: Lost atoms" in msg


def test_failed_run_is_marked_failed_and_not_complete(tmp_path, monkeypatch):
    # break the model block the way a bad LAMMPS parameter would
    real = sim_inputs.model_block
    monkeypatch.setattr(sim_inputs, "model_block",
                        lambda ps, **kw: real(ps, **kw) + "\nfix bad all no_such_style\n")
    out = tmp_path / "bad.h5"
    with pytest.raises(SimulationError, match=r"bad\.h5.*ERROR: Unrecognized fix style"):
        run_simulation("II", seed=1, protocol="quasistatic", strain_max=0.001, out=out,
                       N=16, overrides={"phi": 0.5, "prep_anneal_steps": 0}, progress=False)
    with open_run(out) as run:
        assert len(run) == 0
        assert not run.complete and run.attrs["status"] == "failed"
        assert "no_such_style" in run.attrs["error"]


@pytest.mark.parametrize("field,value", [("phi", 1.5), ("k_n", -1.0), ("N", 31), ("dt", 1.0)])
def test_invalid_set_refused_before_lammps(tmp_path, field, value, monkeypatch):
    def no_lammps(*a, **k):
        raise AssertionError("LAMMPS must not start")

    monkeypatch.setattr(sim_run, "run_lammps", no_lammps)
    out = tmp_path / "x.h5"
    with pytest.raises(ValueError, match=f"'{field}'"):
        run_simulation("II", seed=1, protocol="quasistatic", strain_max=0.01, out=out,
                       overrides={field: value}, progress=False)
    assert not out.exists() and not (tmp_path / "x.lammps").exists()


def test_bad_protocol_arguments(tmp_path):
    with pytest.raises(ValueError, match="protocol"):
        run_simulation("II", seed=1, protocol="sideways", out=tmp_path / "a.h5")
    with pytest.raises(ValueError, match="frame_interval.*below one MD step"):
        run_simulation("I", seed=1, protocol="finite_rate", rate=1e-3, frame_interval=0.4e-6,
                       out=tmp_path / "a.h5")
    with pytest.raises(ValueError, match="rate applies"):
        run_simulation("II", seed=1, protocol="quasistatic", rate=1e-3, out=tmp_path / "a.h5")
    with pytest.raises(ValueError, match="seed"):
        run_simulation("II", seed=-1, protocol="quasistatic", out=tmp_path / "a.h5")
