"""The run file format without LAMMPS: hand-made frames written, counted and read back."""

import h5py
import numpy as np
import pytest

from jamflow.io.network import Box
from jamflow.io.runfile import FrameData, RunWriter, load_frame, open_run


def _frame(k, n=3):
    # three disks in a row along x, contacts 0-1 and 1-2 (the last one through the x image)
    pos = np.array([[1.0, 1.0], [1.9, 1.0], [2.8, 1.0]])
    box = Box(3.7, 5.0, 0.1 * k)
    arrays = {
        "id": np.arange(1, n + 1), "type": np.ones(n, int), "radius": np.full(n, 0.5),
        "mass": np.full(n, np.pi / 4), "pos": pos, "image": np.zeros((n, 2), int),
        "vel": np.zeros((n, 2)), "omega": np.zeros(n), "force": np.zeros((n, 2)),
        "torque": np.zeros(n),
        "ci": np.array([0, 2]), "cj": np.array([1, 0]), "fn": np.array([0.2, -0.01]),
        "ft": np.array([[0.0, 0.05], [0.0, 0.0]]),
        "branch": np.array([[0.9, 0.0], [0.9, 0.0]]), "shift": np.array([[0, 0], [1, 0]]),
    }
    return FrameData(index=k, strain=0.01 * k, step=100 * k, box=box, arrays=arrays,
                     meta={"relax_steps": 10 * k, "converged": True, "pxy": -0.5})


def test_roundtrip_and_network(tmp_path):
    path = tmp_path / "r.h5"
    with RunWriter.create(path, {"protocol": "quasistatic", "params": {"mu": 1.0}}) as w:
        for k in range(3):
            w.append(_frame(k))
        w.set_attrs(status="complete")
    with open_run(path) as run:
        assert len(run) == run.n_frames == 3 and run.complete
        assert run.attrs["params"] == {"mu": 1.0} and run.attrs["protocol"] == "quasistatic"
        np.testing.assert_allclose(run.strains, [0, 0.01, 0.02])
        frames = list(run)
        assert [f.index for f in frames] == [0, 1, 2]
        fr = run.frame(2)
        assert fr.box == Box(3.7, 5.0, 0.2) and fr.step == 200
        assert fr.meta == {"relax_steps": 20, "converged": True, "pxy": -0.5}
        net = fr.network
        # an attractive normal force (fast-separating damped contact) keeps its sign, counted
        assert net.fn[0] == 0.2 and net.fn[1] < 0 and net.meta["n_attractive"] == 1
        np.testing.assert_array_equal(net.fn, fr["fn"])
        np.testing.assert_allclose(net.branch, fr["branch"])
        assert net.masses is not None and net.velocities is not None
        with pytest.raises(IndexError, match="out of range"):
            run.frame(3)
    net = load_frame(path, -1)
    assert net.n_contacts == 2 and net.meta["strain"] == pytest.approx(0.02)


def test_only_counted_frames_are_visible(tmp_path):
    path = tmp_path / "r.h5"
    with RunWriter.create(path, {}) as w:
        w.append(_frame(0))
    # simulate an interrupted append: a group beyond n_frames, half written
    with h5py.File(path, "r+") as h5:
        g = h5["frames"].create_group("000001")
        g.create_dataset("pos", data=np.zeros((3, 2)))
    with open_run(path) as run:
        assert len(run) == 1 and not run.complete
        assert run.attrs["status"] == "running"
    with RunWriter.open_append(path) as w:
        with pytest.raises(ValueError, match="frame index 5"):
            w.append(_frame(5))
        w.append(_frame(1))  # replaces the debris
    with open_run(path) as run:
        assert len(run) == 2 and run.frame(1)["fn"].size == 2


def test_bad_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        open_run(tmp_path / "missing.h5")
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as h5:
        h5.attrs["x"] = 1
    with pytest.raises(ValueError, match="not a jamflow run file"):
        open_run(other)
    junk = tmp_path / "junk.h5"
    junk.write_text("not hdf5")
    with pytest.raises(ValueError, match="not a readable HDF5"):
        open_run(junk)
    with RunWriter.create(tmp_path / "m.h5", {}) as w:
        fd = _frame(0)
        del fd.arrays["ft"]
        with pytest.raises(ValueError, match="missing arrays ft"):
            w.append(fd)


def test_cli_registers_commands():
    from jamflow.cli import COMMANDS

    for name in ("simulate", "ingest"):
        module = __import__(COMMANDS[name][0], fromlist=["run"])
        assert callable(module.add_arguments) and callable(module.run)
