"""``jamflow simulate`` on the command line: arguments, progress on stderr, clear errors."""

import json

import pytest

from jamflow.commands.simulate import main
from jamflow.io.runfile import open_run


@pytest.mark.slow
def test_simulate_command_with_sets_file(tmp_path, capsys):
    sets = tmp_path / "sets.json"
    sets.write_text(json.dumps({"tiny": {"base": "I", "N": 32, "prep_anneal_steps": 100}}))
    out = tmp_path / "run.h5"
    rc = main(["--set", "tiny", "--sets-file", str(sets), "--seed", "2", "--protocol",
               "finite_rate", "--rate", "1e-2", "--strain-max", "0.02", "--frame-interval",
               "0.01", "--set-override", "mu=0.5", "--out", str(out)])
    assert rc == 0
    err = capsys.readouterr().err
    assert "frame 3/3 strain 0.02" in err
    with open_run(out) as run:
        assert len(run) == 3
        assert run.attrs["params"]["mu"] == 0.5 and run.attrs["params"]["N"] == 32
        assert run.attrs["set_name"] == "tiny"
    # the saved input reruns with plain lmp in the work directory
    assert "pair_style      granular" in (tmp_path / "run.lammps" / "run.in").read_text()
    # a second run onto the same file needs --resume or --overwrite
    rc = main(["--set", "tiny", "--sets-file", str(sets), "--seed", "2", "--protocol",
               "finite_rate", "--rate", "1e-2", "--strain-max", "0.02", "--frame-interval",
               "0.01", "--set-override", "mu=0.5", "--out", str(out)])
    assert rc == 1 and "--resume" in capsys.readouterr().err


def test_simulate_command_rejects_bad_input(tmp_path, capsys):
    rc = main(["--seed", "1", "--protocol", "quasistatic", "--set-override", "N=33",
               "--out", str(tmp_path / "x.h5")])
    assert rc == 1
    assert "'N'" in capsys.readouterr().err
    rc = main(["--seed", "1", "--protocol", "quasistatic", "--set-override", "nonsense",
               "--out", str(tmp_path / "x.h5")])
    assert rc == 1 and "key=value" in capsys.readouterr().err
    rc = main(["--seed", "1", "--protocol", "quasistatic", "--sets-file",
               str(tmp_path / "none.yaml"), "--out", str(tmp_path / "x.h5")])
    assert rc == 1 and "none.yaml" in capsys.readouterr().err
    assert not (tmp_path / "x.h5").exists()


def test_print_input(capsys):
    assert main(["--set", "IV", "--seed", "1", "--protocol", "quasistatic", "--N", "64",
                 "--out", "unused.h5", "--print-input"]) == 0
    text = capsys.readouterr().out
    assert "hooke 1.0 0.1 tangential linear_history 1.0 0.5 0.1 damping mass_velocity" in text
    # set IV's default relaxer: damped dynamics, checked every 10 steps on the balance test
    # relative to the force scale, then the tail without contact damping (no quench, no retry)
    assert "fix             halt all halt 10 v_conv > 0.5" in text
    assert "hooke 1.0 0.0 tangential linear_history 1.0 0.0 0.1" in text
    assert "*c_cfa" in text and "qhalt" not in text and "relax_again" not in text
