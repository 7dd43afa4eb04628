"""The shear protocols: affine loading in a quasi-static step, valid frames, damping modes."""

import math
from pathlib import Path

import numpy as np
import pytest

from jamflow import relaxers
from jamflow.io.runfile import open_run
from jamflow.simulate import qs_step_block, run_simulation
from lammps_helpers import dump_and_run, params, particles_input, run_and_load

pytestmark = pytest.mark.slow

SMALL = dict(N=32, prep_max_iter=3000, prep_anneal_steps=200)


def _vertical_pair(ps):
    # a small disk directly below a large one, overlap 0.01: the branch is along y, so simple
    # shear moves them apart tangentially by dgamma * d
    return [dict(type=1, x=5.0, y=4.0), dict(type=2, x=5.0, y=5.19)]


@pytest.mark.parametrize("ramp_steps", [10, 40])
def test_quasistatic_step_loads_tangential_spring_affinely(tmp_path, ramp_steps):
    ps = params(eta=0.0, qs_ramp_steps=ramp_steps)
    dgamma, d = 1e-3, 1.19
    text = (particles_input(ps, _vertical_pair(ps)) + "\n" + qs_step_block(ps, dgamma)
            + "\nfix integ2 all nve/noforce\nunfix integ\n" + dump_and_run(1))
    fr = run_and_load(tmp_path, text)
    a = fr.arrays
    assert a["ci"].size == 1
    # j (above) moved +x by dgamma*d relative to i; the spring on the lower disk pulls it +x
    lower = int(np.argmin(a["pos"][:, 1]))
    sign = 1.0 if a["ci"][0] == lower else -1.0
    ft = sign * a["ft"][0]
    expected = ps.k_t * dgamma * d
    # second-order corrections (the branch turns by dgamma) are ~1e-6 relative
    assert ft[0] == pytest.approx(expected, rel=1e-4)
    assert abs(ft[1]) < 2e-3 * expected
    # the box tilt grew by dgamma * Ly
    assert fr.box.xy == pytest.approx(dgamma * fr.box.Ly, rel=1e-9)


def test_change_box_would_not_load_the_spring(tmp_path):
    # the reason for the ramp: change_box remap moves atoms affinely with no tangential history
    ps = params(eta=0.0)
    text = (particles_input(ps, _vertical_pair(ps))
            + "\nchange_box all xy final $(1e-3*ly) remap units box\n"
            + "fix integ2 all nve/noforce\nunfix integ\n" + dump_and_run(1))
    fr = run_and_load(tmp_path, text)
    assert fr.arrays["ci"].size == 1
    assert np.abs(fr.arrays["ft"]).max() < 1e-12


def _check_frames(run, ps_dict, n_frames, interval):
    assert len(run) == n_frames and run.complete
    np.testing.assert_allclose(run.strains, interval * np.arange(n_frames), rtol=1e-12,
                               atol=1e-15)
    for fr in run:
        a = fr.arrays
        n = fr.n_particles
        assert n == ps_dict["N"]
        assert np.all(np.diff(a["id"]) > 0)
        # types, radii and masses agree with the parameter set
        r = np.where(a["type"] == 1, ps_dict["d_small"] / 2,
                     ps_dict["d_small"] * ps_dict["diameter_ratio"] / 2)
        np.testing.assert_allclose(a["radius"], r, rtol=1e-14)
        np.testing.assert_allclose(a["mass"], ps_dict["rho"] * math.pi * r**2, rtol=1e-14)
        assert np.count_nonzero(a["type"] == 1) == n // 2
        # the tilt is the strain times Ly, up to LAMMPS's flips by Lx
        tilt = fr.strain * fr.box.Ly
        flips = (tilt - fr.box.xy) / fr.box.Lx
        assert abs(flips - round(flips)) < 1e-9
        net = fr.network
        if net.n_contacts:
            assert np.all(net.overlap > 0)
            assert np.all(net.fn >= 0)
            assert np.all(net.ft_magnitude <= ps_dict["mu"] * np.abs(a["fn"]) * (1 + 1e-3) + 1e-15)
        for key in ("relax_steps", "converged", "pxx", "pyy", "pxy", "ke", "fmax", "tmax"):
            assert key in fr.meta


def test_short_finite_rate_run(tmp_path):
    out = tmp_path / "fr.h5"
    run_simulation("I", seed=5, protocol="finite_rate", rate=1e-2, strain_max=0.03,
                   frame_interval=0.01, out=out, overrides=SMALL, progress=False)
    with open_run(out) as run:
        ps = run.attrs["params"]
        _check_frames(run, ps, 4, 0.01)
        assert run.attrs["protocol"] == "finite_rate" and run.attrs["rate"] == 1e-2
        assert run.attrs["frame_steps"] == 500
        assert "fix             deform all deform 1 xy erate" in run.attrs["lammps_input"]
        assert run.attrs["lammps_version"].startswith("22 Jul 2025")
        assert run.attrs["preparation"]["anneal_steps"] == 200
        steps = [fr.step for fr in run]
        assert steps == [0, 500, 1000, 1500]
    # the work directory keeps the input for plain lmp, and only the newest restart file
    wd = tmp_path / "fr.lammps"
    assert (wd / "run.in").exists()
    assert [p.name for p in (wd / "restarts").iterdir()] == ["frame.1500.restart"]
    assert not list((wd / "frames").iterdir())


@pytest.mark.parametrize("relax", ["quench", "damped"])
def test_short_quasistatic_run(tmp_path, relax):
    out = tmp_path / "qs.h5"
    run_simulation("II", seed=5, protocol="quasistatic", strain_max=0.003, out=out,
                   overrides=dict(SMALL, phi=0.7, qs_max_steps=20000, relax=relax),
                   progress=False)
    with open_run(out) as run:
        ps = run.attrs["params"]
        _check_frames(run, ps, 4, 1e-3)
        assert relaxers.get(relax).label in run.attrs["lammps_input"]
        for fr in run:
            m = fr.meta
            # at most qs_max_steps at relax_dt (plus the damped tail), and no retry
            assert 0 < m["relax_steps"] <= ps["qs_max_steps"] + 100
            # the frame is dumped at rest, one step after the relaxation stopped
            assert m["converged"] and m["force_balanced"]
            assert m["fmax"] < ps["qs_tol"] and m["fmax_contacts"] < ps["qs_tol"]
            assert np.abs(fr["vel"]).max() < 1e-9


@pytest.mark.parametrize("mode", ["affine", "absolute"])
def test_damping_relative_to_streaming_profile(tmp_path, mode):
    # a dilute packing (no contacts to speak of) sheared at a finite rate: with affine damping
    # the disks follow the streaming profile gdot*(y - ylo); with absolute damping they stay
    # near rest and only the box deforms
    out = tmp_path / f"{mode}.h5"
    rate = 0.01
    run_simulation("I", seed=1, protocol="finite_rate", rate=rate, strain_max=0.04,
                   frame_interval=0.02, out=out,
                   overrides=dict(N=32, phi=0.2, damping=mode, prep_anneal_steps=0),
                   progress=False)
    with open_run(out) as run:
        fr = run.frame(-1)
        y = fr["pos"][:, 1]
        ylo = fr.origin[1]
        stream = rate * (y - ylo)
        vx = fr["vel"][:, 0]
        scale = rate * fr.box.Ly
        slope = np.polyfit(y, vx, 1)[0]
        if mode == "affine":
            # disks in a collision deviate a little; the others follow the profile exactly
            assert np.median(np.abs(vx - stream)) < 1e-3 * scale
            assert np.abs(vx - stream).max() < 0.1 * scale
            assert slope == pytest.approx(rate, rel=0.02)
        else:
            # a disk that just crossed y = ylo/yhi had its vx shifted by gdot*Ly (remap v) and
            # is still being damped back to rest, so judge the bulk by the median
            assert np.median(np.abs(vx)) < 0.02 * scale
            assert abs(slope) < 0.2 * rate


def test_two_mpi_ranks_through_the_launcher(tmp_path):
    # the workflow passes --ranks/--mpi-launcher; the pip mpich's mpirun sits in the venv
    out = tmp_path / "mpi.h5"
    run_simulation("I", seed=5, protocol="finite_rate", rate=1e-2, strain_max=0.02,
                   frame_interval=0.01, out=out, overrides=SMALL, ranks=2,
                   mpi_launcher="mpirun", progress=False)
    log = (tmp_path / "mpi.lammps" / "lammps.out").read_text()
    assert "2 by 1 by 1 MPI processor grid" in log
    with open_run(out) as run:
        _check_frames(run, run.attrs["params"], 3, 0.01)
        # contacts split over two ranks are each listed once
        for fr in run:
            pairs = set(zip(fr["ci"].tolist(), fr["cj"].tolist(), strict=True))
            assert len(pairs) == fr["ci"].size
            assert not pairs & {(j, i) for i, j in pairs}


def test_launcher_command_forms():
    from jamflow.simulate import lammps_command

    assert lammps_command("run.in", 1, lmp="lmp")[:3] == ["lmp", "-in", "run.in"]
    cmd = lammps_command("run.in", 4, "mpirun --bind-to none", lmp="lmp")
    assert cmd[1:5] == ["--bind-to", "none", "-np", "4"] and cmd[5] == "lmp"
    cmd = lammps_command("run.in", 3, "mpirun -n {ranks} --verbose", lmp="lmp")
    assert cmd[1:5] == ["-n", "3", "--verbose", "lmp"]
    # the workflow's default launcher resource is "": several ranks then mean mpirun
    cmd = lammps_command("run.in", 2, "", lmp="lmp")
    assert Path(cmd[0]).name == "mpirun" and cmd[1:4] == ["-np", "2", "lmp"]
    with pytest.raises(ValueError, match="ranks"):
        lammps_command("run.in", 0, lmp="lmp")
    with pytest.raises(FileNotFoundError, match="no-such-launcher"):
        lammps_command("run.in", 2, "no-such-launcher", lmp="lmp")
