"""Lean frames: bit-exact round trips, narrow integer types, constants stored once, forces
recomputed from the contacts, thinned frames, and run files of the old layout."""

from pathlib import Path

import h5py
import numpy as np
import pytest

from jamflow.io.network import Box
from jamflow.io.runfile import (
    FrameData,
    RunWriter,
    contact_sums,
    index_dtype,
    load_frame,
    narrowest_int,
    open_run,
)

DATA = Path(__file__).parent / "data"
FIELDS = ("id", "type", "radius", "mass", "pos", "image", "vel", "omega", "ci", "cj", "fn",
          "ft", "branch", "shift")


def _random_frame(k, n=300, c=500, seed=0, image_range=3):
    rng = np.random.default_rng(seed + k)
    ci = rng.integers(0, n, c)
    cj = (ci + rng.integers(1, n, c)) % n
    arrays = {
        "id": np.arange(1, n + 1) * 7, "type": rng.integers(1, 3, n),
        "radius": rng.uniform(0.5, 0.7, n), "mass": rng.uniform(0.7, 1.6, n),
        "pos": rng.uniform(0, 20, (n, 2)), "image": rng.integers(-image_range, image_range + 1,
                                                               (n, 2)),
        "vel": rng.normal(size=(n, 2)) * 1e-3, "omega": rng.normal(size=n),
        "force": rng.normal(size=(n, 2)), "torque": rng.normal(size=n),
        "ci": ci, "cj": cj, "fn": rng.normal(size=c),  # signed: some attractive
        "ft": rng.normal(size=(c, 2)) * 1e-2, "branch": rng.normal(size=(c, 2)),
        "shift": rng.integers(-1, 2, (c, 2)),
    }
    # same constants in every frame, as in a LAMMPS run
    const = np.random.default_rng(seed)
    arrays["type"] = const.integers(1, 3, n)
    arrays["radius"] = const.uniform(0.5, 0.7, n)
    arrays["mass"] = const.uniform(0.7, 1.6, n)
    return FrameData(index=k, strain=1e-4 * k, step=50 * k, box=Box(20.0, 21.0, 0.3 * k),
                     arrays=arrays, meta={"pxy": float(rng.normal()), "n_contacts": c},
                     origin=(-0.5, 0.25))


def _bits(a):
    a = np.asarray(a)
    return a.view(np.uint64) if a.dtype == np.float64 else a


@pytest.mark.parametrize("store_forces", [False, True])
def test_lean_roundtrip_is_bit_exact(tmp_path, store_forces):
    path = tmp_path / "lean.h5"
    frames = [_random_frame(k) for k in range(3)]
    with RunWriter.create(path, {"params": {"mu": 1.0}}, store_forces=store_forces) as w:
        for fd in frames:
            w.append(fd)
    with open_run(path) as run:
        assert run.version == 2 and len(run) == 3
        for fd, fr in zip(frames, run, strict=True):
            assert (fr.index, fr.strain, fr.step, fr.box, fr.origin) == (
                fd.index, fd.strain, fd.step, fd.box, fd.origin)
            assert fr.meta == fd.meta
            for key in FIELDS + (("force", "torque") if store_forces else ()):
                got, want = fr[key], np.asarray(fd.arrays[key])
                assert got.shape == want.shape and got.dtype.kind == want.dtype.kind, key
                np.testing.assert_array_equal(_bits(got), _bits(want), err_msg=key)
            assert fr.forces_stored == store_forces


def test_narrow_types_and_constants_once(tmp_path):
    path = tmp_path / "lean.h5"
    with RunWriter.create(path, {}) as w:
        w.append(_random_frame(0, n=300))
        w.append(_random_frame(1, n=300, image_range=200))  # image flags beyond int8
    with h5py.File(path) as h5:
        const = h5["particles"]
        assert const.shape == (300,)
        assert const.dtype["id"] == np.int16 and const.dtype["type"] == np.int8
        assert const.dtype["radius"] == np.float64
        g0, g1 = h5["frames/000000"], h5["frames/000001"]
        assert "constants" not in g0 and "constants" not in g1 and "forces" not in g0
        c = g0["contacts"].dtype
        assert c["ci"] == c["cj"] == np.uint16 and c["sx"] == np.int8 and c["fn"] == np.float64
        assert g0["particles"].dtype["ix"] == np.int8
        assert g1["particles"].dtype["ix"] == np.int16
        # bytes of a frame's arrays: 5 float64 + 2 int8 per particle, 2 uint16 + 2 int8 +
        # 5 float64 per contact
        assert g0["particles"].id.get_storage_size() == 300 * (5 * 8 + 2)
        assert g0["contacts"].id.get_storage_size() == 500 * (2 * 2 + 2 + 5 * 8)


def test_narrowest_int_boundaries():
    assert narrowest_int(-128, 127) == np.int8 and narrowest_int(-129, 0) == np.int16
    assert narrowest_int(0, 2**31) == np.int64
    assert index_dtype(256) == np.uint8 and index_dtype(257) == np.uint16
    assert index_dtype(65536) == np.uint16 and index_dtype(65537) == np.uint32


def test_changed_constants_are_stored_in_their_frame(tmp_path):
    path = tmp_path / "grow.h5"
    f0, f1 = _random_frame(0), _random_frame(1)
    f1.arrays["radius"] = f1.arrays["radius"] * 1.01  # e.g. ingested dumps of growing disks
    with RunWriter.create(path, {}) as w:
        w.append(f0)
        w.append(f1)
    with h5py.File(path) as h5:
        assert "constants" not in h5["frames/000000"] and "constants" in h5["frames/000001"]
    with open_run(path) as run:
        np.testing.assert_array_equal(run.frame(0)["radius"], f0.arrays["radius"])
        np.testing.assert_array_equal(run.frame(1)["radius"], f1.arrays["radius"])


def _three_disks():
    # disks 0-1 touch along x, 2-0 through the x image; radii 0.5, centre distance 0.9
    arrays = {
        "id": np.arange(1, 4), "type": np.ones(3, int), "radius": np.full(3, 0.5),
        "mass": np.full(3, np.pi / 4), "pos": np.array([[1.0, 1.0], [1.9, 1.0], [2.8, 1.0]]),
        "image": np.zeros((3, 2), int), "vel": np.zeros((3, 2)), "omega": np.zeros(3),
        "ci": np.array([0, 2]), "cj": np.array([1, 0]), "fn": np.array([0.2, -0.01]),
        "ft": np.array([[0.0, 0.05], [0.0, -1e-3]]),
        "branch": np.array([[0.9, 0.0], [0.9, 0.0]]), "shift": np.array([[0, 0], [1, 0]]),
    }
    return FrameData(0, 0.0, 0, Box(3.7, 5.0), arrays)


def test_recomputed_forces_by_hand(tmp_path):
    # contact 0-1: n = +x; force on 0 = -0.2 n + (0, 0.05); overlap 0.1 so arm 0.45 and
    # torque 0.45 * (n x ft) = 0.45 * 0.05 on both disks. Contact 2-0 (fn = -0.01, attractive,
    # kept signed): force on 2 = (+0.01, -1e-3), torques 0.45 * (-1e-3) on 2 and 0.
    want_f = np.array([[-0.21, 0.051], [0.2, -0.05], [0.01, -1e-3]])
    want_t = np.array([0.0225 - 0.00045, 0.0225, -0.00045])
    f, t = contact_sums(_three_disks().arrays)
    np.testing.assert_allclose(f, want_f, rtol=0, atol=1e-15)
    np.testing.assert_allclose(t, want_t, rtol=0, atol=1e-15)
    path = tmp_path / "three.h5"
    with RunWriter.create(path, {}) as w:  # no force/torque given: none needed, none stored
        w.append(_three_disks())
    with open_run(path) as run:
        fr = run.frame(0)
        assert not fr.forces_stored
        np.testing.assert_allclose(fr["force"], want_f, rtol=0, atol=1e-15)
        np.testing.assert_allclose(fr["torque"], want_t, rtol=0, atol=1e-15)
        assert fr["fn"].tolist() == [0.2, -0.01]  # signed, as LAMMPS gave it


def test_recomputed_forces_match_network_sums():
    # a second method: ContactNetwork's own per-particle sums (no attractive contact here)
    fd = _random_frame(0, n=64, c=120)
    fd.arrays["fn"] = np.abs(fd.arrays["fn"])
    b = fd.arrays["branch"]
    fd.arrays["branch"] = b / np.linalg.norm(b, axis=1)[:, None] * 1.0  # overlaps 0.0-0.4
    f, _ = contact_sums(fd.arrays)
    np.testing.assert_allclose(f, fd.as_frame().network.net_contact_force(), rtol=1e-13,
                               atol=1e-15)


def test_thinned_frame(tmp_path):
    path = tmp_path / "thin.h5"
    rows = {"mu~1_eps~1e-12": {"Z": 3.25, "P_inf": float("nan"), "percolating": False}}
    with RunWriter.create(path, {}) as w:
        w.append(_random_frame(0))
        w.append(_random_frame(1), keep_arrays=False, rows=rows)
    with h5py.File(path) as h5:
        assert len(h5["frames/000001"]) == 0  # no dataset at all
    with open_run(path) as run:
        assert run.kept.tolist() == [True, False]
        np.testing.assert_allclose(run.strains, [0.0, 1e-4])
        fr = run.frame(1)
        assert not fr.kept and fr.meta["n_contacts"] == 500 and fr.n_particles == 300
        assert fr.rows["mu~1_eps~1e-12"]["Z"] == 3.25
        assert np.isnan(fr.rows["mu~1_eps~1e-12"]["P_inf"])
        np.testing.assert_array_equal(fr["radius"], _random_frame(1).arrays["radius"])
        with pytest.raises(KeyError, match="thinned"):
            fr["pos"]
        with pytest.raises(ValueError, match="thinned by store_every"):
            _ = fr.network


def test_old_layout_file_loads(tmp_path):
    # tests/data/run_v1.h5 was written by runfile.py of commit 232d057 (format_version 1)
    old = DATA / "run_v1.h5"
    with h5py.File(old) as h5:
        assert h5.attrs["format_version"] == 1
        raw = {name: h5[f"frames/000001/{name}"][()] for name in
               ("particles_f", "particles_i", "contacts_f", "contacts_i")}
    with open_run(old) as run:
        assert run.version == 1 and len(run) == 2 and run.complete
        assert run.attrs["params"] == {"mu": 1.0} and run.attrs["seed"] == 3
        fr = run.frame(1)
        assert fr.kept and fr.forces_stored
        assert fr.meta == {"relax_steps": 10, "converged": True, "pxy": -0.5}
        assert fr.box == Box(3.7, 5.0, 0.1) and fr.origin == (0.0, -0.5) and fr.step == 100
        pf, pi, cf, c_i = (raw[k] for k in ("particles_f", "particles_i", "contacts_f",
                                             "contacts_i"))
        np.testing.assert_array_equal(fr["id"], [4, 7, 9])
        np.testing.assert_array_equal(fr["image"], [[0, 0], [-1, 0], [2, -1]])
        np.testing.assert_array_equal(fr["pos"], pf[:, 2:4])
        np.testing.assert_array_equal(fr["vel"], pf[:, 4:6])
        # LAMMPS's stored totals, not the contact sums
        np.testing.assert_array_equal(fr["force"], [[1.5, -2.5], [0.25, 0.0], [-1.75, 2.5]])
        np.testing.assert_array_equal(fr["torque"], pf[:, 9])
        np.testing.assert_array_equal(fr["shift"], c_i[:, 2:4])
        np.testing.assert_array_equal(fr["ft"], cf[:, 1:3])
        np.testing.assert_array_equal(fr["ci"], c_i[:, 0])
        np.testing.assert_array_equal(fr["type"], pi[:, 1])
        assert fr["fn"].tolist() == [0.2, -0.01]
    net = load_frame(old, 0)
    assert net.n_contacts == 2 and net.meta["n_attractive"] == 1


def test_resuming_an_old_file_appends_old_frames(tmp_path):
    path = tmp_path / "v1.h5"
    path.write_bytes((DATA / "run_v1.h5").read_bytes())
    with open_run(path) as run:
        fd = run.frame(1)
    frame = FrameData(2, 0.02, 200, fd.box, dict(fd.arrays), dict(fd.meta), fd.origin)
    with RunWriter.open_append(path) as w:
        with pytest.raises(ValueError, match="format_version >= 2"):
            w.append(frame, keep_arrays=False)
        w.append(frame)
    with h5py.File(path) as h5:
        assert h5.attrs["format_version"] == 1 and "particles_f" in h5["frames/000002"]
    with open_run(path) as run:
        assert len(run) == 3
        np.testing.assert_array_equal(run.frame(2)["force"], fd["force"])


def test_frame_without_contacts_and_bad_rows(tmp_path):
    fd = _random_frame(0, n=10, c=0)
    with RunWriter.create(tmp_path / "empty.h5", {}) as w:
        w.append(fd)
        bad = _random_frame(1, n=10, c=3)
        bad.arrays["cj"] = np.array([1, 2, 10])
        with pytest.raises(ValueError, match="particle rows must be in 0..9"):
            w.append(bad)
    with open_run(tmp_path / "empty.h5") as run:
        assert len(run) == 1  # the refused frame was never counted
        fr = run.frame(0)
        assert fr["ci"].shape == (0,) and fr["ft"].shape == (0, 2)
        np.testing.assert_array_equal(fr["force"], np.zeros((10, 2)))
        assert fr.network.n_contacts == 0
