"""Force balance of quasi-static frames, checked from the stored contacts (not LAMMPS's counters).

- the contact sums of :mod:`jamflow.io.forcebalance` on hand-derived pairs;
- the same sums against LAMMPS's own per-atom force and torque on unbalanced frames (quench:
  no global damping, so LAMMPS's totals are the contact sums);
- a hand-made unjammed state relaxes to P < 1e-7; a jammed packing keeps finite forces that
  balance; frame 0 of a run from a packing is relaxed and checked;
- a run killed during a relaxation resumes to the same frames.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from jamflow.io.forcebalance import balance_meta, contact_sums, frame_balance
from jamflow.io.runfile import open_run
from jamflow.params import ParameterSet, get_parameter_set
from jamflow.simulate import prepare_packing, run_simulation
from jamflow.simulate.inputs import at_rest_frame, relax_run, relax_setup

SRC = str(Path(__file__).resolve().parents[1] / "src")


# ---------------------------------------------------------------- hand-derived contact sums
def test_normal_force_pair_is_equal_and_opposite_with_no_torque():
    radius = np.array([0.5, 0.7])
    # j sits at +x of i; repulsion fn = 0.3 pushes i to -x and j to +x
    force, torque = contact_sums(radius, np.array([0]), np.array([1]), np.array([0.3]),
                                 np.zeros((1, 2)), np.array([[1.1, 0.0]]))
    np.testing.assert_allclose(force, [[-0.3, 0.0], [0.3, 0.0]], atol=1e-15)
    np.testing.assert_allclose(torque, [0.0, 0.0], atol=1e-15)


def test_tangential_force_torque_arm_is_radius_minus_half_overlap():
    radius = np.array([0.5, 0.7])
    d = 1.1  # overlap 0.1: the contact point is 0.45 from i and 0.65 from j
    ft = np.array([[0.0, 0.2]])  # on i, along +y; on j along -y
    force, torque = contact_sums(radius, np.array([0]), np.array([1]), np.array([0.0]), ft,
                                 np.array([[d, 0.0]]))
    np.testing.assert_allclose(force, [[0.0, 0.2], [0.0, -0.2]], atol=1e-15)
    # torque = arm x force: i: (+0.45, 0) x (0, +0.2) = +0.09; j: (-0.65, 0) x (0, -0.2) = +0.13
    np.testing.assert_allclose(torque, [0.45 * 0.2, 0.65 * 0.2], rtol=1e-14)


def test_three_disk_chain_in_balance_and_not():
    # i - j - k along x with equal repulsions: the middle disk is balanced, the ends are not
    radius = np.full(3, 0.5)
    ci, cj = np.array([0, 1]), np.array([1, 2])
    branch = np.array([[0.9, 0.0], [0.9, 0.0]])
    fn = np.array([0.1, 0.1])
    force, torque = contact_sums(radius, ci, cj, fn, np.zeros((2, 2)), branch)
    np.testing.assert_allclose(force[1], [0.0, 0.0], atol=1e-16)
    b = frame_balance(dict(radius=radius, ci=ci, cj=cj, fn=fn, ft=np.zeros((2, 2)),
                           branch=branch))
    assert b.fmax == pytest.approx(0.1) and b.tmax == 0.0
    assert not b.balanced(1e-9)
    meta = balance_meta(dict(radius=radius, ci=ci[:0], cj=cj[:0], fn=fn[:0],
                             ft=np.zeros((0, 2)), branch=branch[:0]), 1e-9)
    assert meta == {"fmax_contacts": 0.0, "tmax_contacts": 0.0, "fscale_contacts": 0.0,
                    "force_balanced": True}


# ---------------------------------------------------------------- parameters
def test_relax_parameters_are_validated_by_name():
    with pytest.raises(ValueError, match="'relax'"):
        get_parameter_set("II", {"relax": "fire"})
    # the quench's bound is its fastest contact mode, the tangential one of the small disks:
    # dt * sqrt(2 * 3 k_t * 6 / m_small) <= 1 (see test_params)
    with pytest.raises(ValueError, match="'relax_dt'.*stability bound 0.1044 of relax = "
                       "'quench' .smallest of: tangential contact mode 0.1044"):
        get_parameter_set("II", {"relax_dt": 0.11})
    # a quench has neither global nor contact damping, so set III's strong eta = 10 does not
    # bound it ...
    assert get_parameter_set("III", {"relax": "quench", "relax_dt": 0.1}).relax_timestep == 0.1
    with pytest.raises(ValueError, match="'relax_dt'.*non-negative"):
        get_parameter_set("II", {"relax_dt": -0.01})
    # ... but damped dynamics at the same dt would be unstable, alone or after a quench
    for relax in ("damped", "quench_damped"):
        with pytest.raises(ValueError, match=f"'relax_dt'.*relax = '{relax}'.*global rotational"):
            get_parameter_set("III", {"relax": relax, "relax_dt": 0.1})
    # the hybrid hands over at a positive fraction of the pressure
    for bad in (0.0, -0.1):
        with pytest.raises(ValueError, match="'relax_handoff'.*must be positive"):
            get_parameter_set("IV", {"relax": "quench_damped", "relax_handoff": bad})
    with pytest.raises(ValueError, match="'relax_handoff'"):
        get_parameter_set("IV", {"relax_handoff": "often"})
    with pytest.raises(ValueError, match="'relax_damped_steps'.*positive integer"):
        get_parameter_set("IV", {"relax": "quench_damped", "relax_damped_steps": 0})
    # relax_dt = 0: each phase at 0.9 of its own bound (set II: the quench at its contact
    # modes, damped dynamics at the tangential contact damping); a given relax_dt is used by
    # both, so it is bounded by damped dynamics
    hybrid = get_parameter_set("II", {"relax": "quench_damped"})
    assert hybrid.quench_timestep == get_parameter_set("II").relax_timestep
    assert hybrid.damped_timestep == get_parameter_set("II", {"relax": "damped"}).relax_timestep
    assert hybrid.damped_timestep < hybrid.quench_timestep == hybrid.relax_timestep
    assert hybrid.relax_dt_max == get_parameter_set("II").dt_max


# ---------------------------------------------------------------- against LAMMPS
SMALL = dict(N=64, prep_max_iter=3000, prep_anneal_steps=200)


@pytest.mark.slow
def test_contact_sums_equal_lammps_forces_on_unbalanced_frames(tmp_path):
    # a jammed packing stopped after 20 quench steps: finite residuals, and with no global
    # damping LAMMPS's fx, fy, tqz are exactly the contact sums rebuilt from the stored contacts.
    # Contact damping off: LAMMPS's forces use the half-step velocities of velocity Verlet and
    # the dumped contacts (compute pair/local) the full-step ones, which would differ by ~1e-5
    # while the disks still move
    out = tmp_path / "jam.h5"
    run_simulation("II", seed=2, protocol="quasistatic", strain_max=0.02, frame_interval=0.01,
                   out=out, overrides=dict(SMALL, phi=0.86, qs_max_steps=20, eta_n=0.0,
                                           eta_t=0.0), progress=False,
                   store_forces=True)  # LAMMPS's own totals (else recomputed from contacts)
    with open_run(out) as run:
        for fr in list(run)[1:]:  # frame 0, FIRE's frictionless minimum, is balanced already
            assert fr.forces_stored
            a = fr.arrays
            force, torque = contact_sums(a["radius"], a["ci"], a["cj"], a["fn"], a["ft"],
                                         a["branch"])
            scale = np.abs(a["force"]).max()
            assert scale > 1e-6  # not balanced: a real comparison
            np.testing.assert_allclose(force, a["force"], rtol=0, atol=1e-6 * scale)
            np.testing.assert_allclose(torque, a["torque"], rtol=0,
                                       atol=1e-6 * np.abs(a["torque"]).max())
            assert fr.meta["force_balanced"] is False
            assert fr.meta["fmax_contacts"] == pytest.approx(
                np.linalg.norm(a["force"], axis=1).max(), rel=1e-5)


def _hand_made_input(ps, atoms, L=8.0) -> str:
    from lammps_helpers import particles_input

    return "\n".join([
        particles_input(ps, atoms, L=L), relax_setup(ps), "variable rstart equal $(step)",
        f"timestep {ps.relax_timestep!r}", relax_run(ps, ""),
        # as templates/quasistatic.in: the frame is dumped at rest, without a step
        at_rest_frame("*"),
    ]) + "\n"


@pytest.mark.slow
@pytest.mark.parametrize("relax", ["quench", "damped"])
def test_hand_made_unjammed_state_relaxes_to_zero_pressure(tmp_path, relax):
    from lammps_helpers import params, run_and_load

    # a cluster of four overlapping disks (overlaps 0.1-0.2) in a dilute box: it must fly
    # apart into a force-free state, so P < 1e-7 and every disk balanced
    # the quench has no global damping and takes a large relax_dt; damped dynamics with one
    # eta for every disk (the SI's eqs. 7-8) are bounded by the small disks' spin-damping
    # rate, so they relax at the default, 0.9 of their own bound
    # (eta = 0 for the quench: the protocol gives it no global damping, particles_input would)
    ps = params(relax=relax, relax_dt=0.05 if relax == "quench" else 0.0, qs_max_steps=200000,
                **({"eta": 0.0} if relax == "quench" else {}))
    atoms = [dict(type=1, x=4.0, y=4.0), dict(type=2, x=4.9, y=4.1),
             dict(type=1, x=4.3, y=4.8), dict(type=2, x=3.5, y=4.7)]
    fr = run_and_load(tmp_path, _hand_made_input(ps, atoms))
    b = frame_balance(fr.arrays)
    assert b.balanced(ps.qs_tol)
    from jamflow.analysis import AnalysisParams, analyze_frame
    from jamflow.io.runfile import Frame

    net = Frame(0, 0.0, 0, fr.box, fr.arrays, {}, fr.origin).network
    row = analyze_frame(net, AnalysisParams(mu=ps.mu)).row
    assert abs(row["pressure"]) < 1e-7 and row["P_inf"] == 0


@pytest.mark.slow
def test_jammed_packing_keeps_finite_balanced_forces(tmp_path):
    out = tmp_path / "jam.h5"
    run_simulation("II", seed=2, protocol="quasistatic", strain_max=0.02, frame_interval=0.01,
                   out=out, overrides=dict(SMALL, phi=0.86, qs_max_steps=100000),
                   progress=False)
    with open_run(out) as run:
        ps = run.attrs["params"]
        for fr in run:
            m = fr.meta
            assert m["force_balanced"] is True and m["converged"]
            assert m["fmax_contacts"] < ps["qs_tol"] and m["tmax_contacts"] < ps["qs_tol"]
            assert m["press"] > 1e-4  # jammed: forces 10^5 times the residual
            assert np.median(np.abs(fr["fn"])) > 1e4 * ps["qs_tol"]
            dt = ParameterSet.from_dict(ps).relax_timestep
            # 0.9 x the bound of the tangential mode, 1 / sqrt(2 * 3 k_t * 6 / m_small)
            assert dt == pytest.approx(0.9 / math.sqrt(2 * 3 * 2.0 * 6 / (math.pi / 4)))
            assert m["relax_time"] == pytest.approx(m["relax_steps"] * dt)


@pytest.mark.slow
def test_frame_zero_from_a_packing_is_relaxed_and_checked(tmp_path):
    over = dict(SMALL, phi=0.86, qs_max_steps=100000)
    pack = prepare_packing("II", 3, tmp_path / "pack.h5", overrides=over, progress=False)
    out = run_simulation("II", seed=3, protocol="quasistatic", strain_max=0.01,
                         frame_interval=0.01, out=tmp_path / "qs.h5", overrides=over,
                         packing=pack, progress=False)
    with open_run(pack) as p, open_run(out) as run:
        f0 = run.frame(0)
        assert f0.meta["relax_steps"] > 1  # a relaxation ran, not a copy of the packing
        assert f0.meta["force_balanced"] is True
        assert f0.meta["fmax_contacts"] < 1e-9 and f0.meta["tmax_contacts"] < 1e-9
        # the packing (frictionless FIRE) is not a balanced state of the contact model
        assert frame_balance(p.frame(0).arrays).fmax > f0.meta["fmax_contacts"]
        ke = 0.5 * np.sum(f0["mass"] * np.sum(f0["vel"] ** 2, axis=1))
        assert ke < 1e-12


@pytest.mark.slow
def test_kill_during_a_relaxation_resumes_to_the_same_frames(tmp_path):
    args = ["--set", "II", "--seed", "4", "--protocol", "quasistatic", "--strain-max", "0.05",
            "--frame-interval", "0.01", "--N", "64", "--set-override", "phi=0.86",
            "--set-override", "prep_anneal_steps=200", "--set-override", "relax_dt=0.01",
            "--quiet"]
    whole, killed = tmp_path / "whole.h5", tmp_path / "killed.h5"
    env = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))
    cmd = [sys.executable, "-m", "jamflow.commands.simulate", *args]
    subprocess.run(cmd + ["--out", str(whole)], env=env, check=True)
    proc = subprocess.Popen(cmd + ["--out", str(killed)], env=env, start_new_session=True)
    markers = killed.with_name("killed.lammps") / "frames.txt"
    deadline = time.monotonic() + 120
    try:
        # kill after frame 2: LAMMPS spends > 95 % of a frame relaxing (the ramp is 10 steps)
        while time.monotonic() < deadline:
            if markers.exists() and markers.read_text().count("FRAME") >= 3:
                break
            assert proc.poll() is None, "the run finished before it could be killed"
            time.sleep(0.005)
        time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    with open_run(killed) as run:
        assert 1 <= len(run) < 6
    subprocess.run(cmd + ["--out", str(killed), "--resume"], env=env, check=True)
    # the restart re-bins the atoms, so sums run in another order: round-off (1e-15) can move
    # a halt that sits at the tolerance by a step or two, and the frames agree to round-off
    with open_run(whole) as a, open_run(killed) as b:
        assert len(a) == len(b) == 6
        for fa, fb in zip(a, b, strict=True):
            assert abs(fa.meta["relax_steps"] - fb.meta["relax_steps"]) <= 10
            assert fb.meta["force_balanced"]
            for key in ("pos", "omega", "fn", "ft"):
                np.testing.assert_allclose(fa[key], fb[key], rtol=0, atol=1e-10)
    assert math.isfinite(fb.meta["relax_time"])


def _phase_changes(workdir: Path) -> list[tuple]:
    """handoffs.txt of a quench_damped run: (HANDOFF or FINISH, steps of the phase before it,
    max|F|, max|T|[, the handoff force]) per phase change."""
    rows = [line.split() for line in (workdir / "handoffs.txt").read_text().splitlines()]
    return [(r[0], int(r[2]), *map(float, r[3:])) for r in rows]


@pytest.mark.slow
@pytest.mark.parametrize("damped_steps", [100000, 1000])
def test_quench_damped_hands_over_at_the_handoff(tmp_path, damped_steps):
    # set II, where the phases run at different dt (quench 0.094: contact modes; damped
    # dynamics 0.0126: tangential contact damping). Each relaxation logs its phase changes; the
    # quench must stop below the handoff force, 1e-3 of the pressure, and damped dynamics
    # finish (damped_steps = 1e5) or, cut at 1000 steps, leave it to the quench (FINISH).
    # relax_time is then exactly each phase's steps times its dt (LAMMPS's elapsed time, an
    # independent count)
    over = dict(SMALL, phi=0.86, qs_max_steps=100000, relax="quench_damped",
                relax_handoff=1e-3, relax_damped_steps=damped_steps)
    out = run_simulation("II", seed=2, protocol="quasistatic", strain_max=0.01,
                         frame_interval=0.01, out=tmp_path / "qd.h5", overrides=over,
                         keep_files=True, progress=False)
    ps = get_parameter_set("II", over)
    changes = _phase_changes(tmp_path / "qd.lammps")
    with open_run(out) as run:
        frames = list(run)
    assert len(frames) == 2
    handoffs = [c for c in changes if c[0] == "HANDOFF"]
    assert len(handoffs) == 2
    for fr, (_, n_quench, fm, tm, hand) in zip(frames, handoffs, strict=True):
        # the pressure before the relaxation: within a few % of the relaxed frame's
        assert hand == pytest.approx(ps.relax_handoff * fr.meta["press"], rel=0.05)
        assert fm < hand and tm < hand
        assert 1 <= n_quench < fr.meta["relax_steps"]
        assert fr.meta["force_balanced"] and fr.meta["converged"]
    # frame 0 is FIRE's minimum, balanced already: the quench hands over at once, damped
    # dynamics run their tail, and the strain step's quench ran to the handoff and left damped
    # dynamics a residual above the final tolerance
    assert changes[0][:2] == ("HANDOFF", 1)
    assert changes[1][0] == "HANDOFF" and changes[1][1] > 10 and changes[1][2] > ps.qs_tol
    m = frames[1].meta
    n_quench = changes[1][1]
    if damped_steps == 100000:
        assert len(changes) == 2  # damped dynamics converged
        n_damped, n_finish = m["relax_steps"] - n_quench, 0
    else:
        assert [c[0] for c in changes] == ["HANDOFF", "HANDOFF", "FINISH"]
        n_damped = changes[2][1]
        # cut at its cap, the damped phase still runs its tail without contact damping
        from jamflow.simulate.inputs import damped_tail_steps
        tail = damped_tail_steps(ps, ps.damped_timestep)
        assert n_damped == damped_steps + tail and changes[2][2] > ps.qs_tol / 2
        n_finish = m["relax_steps"] - n_quench - n_damped
        assert n_finish > 0
    assert m["relax_time"] == pytest.approx((n_quench + n_finish) * ps.quench_timestep
                                            + n_damped * ps.damped_timestep, rel=1e-9)


@pytest.mark.slow
@pytest.mark.parametrize("relax", ["quench", "damped", "quench_damped"])
def test_sliding_contacts_of_a_set_iv_run_sit_on_the_cap(tmp_path, relax):
    # the campaign's path (frame 0 relaxed from a packing, then strain steps) with the default
    # quench, and with damped dynamics and their tail: contacts that slid stay on the Coulomb
    # cap, |f_t| = mu |f_n| to 1e-12, and far outnumber those just below it. With a relaxer that
    # zeroes v while contact damping is on, none is on the cap (issue 17: 0 of ~50,000 in the
    # default campaign's set IV)
    over = dict(N=64, phi=0.85, prep_max_iter=3000, prep_anneal_steps=200, relax=relax)
    pack = prepare_packing("IV", 1, tmp_path / "pack.h5", overrides=over, progress=False)
    out = run_simulation("IV", seed=1, protocol="quasistatic", strain_max=0.03,
                         frame_interval=0.0025, out=tmp_path / "qs.h5", overrides=over,
                         packing=pack, progress=False)
    on_cap = just_below = 0
    frames_on_cap = 0
    with open_run(out) as run:
        mu = run.attrs["params"]["mu"]
        for fr in run:
            assert fr.meta["force_balanced"] and fr.meta["converged"]
            b = frame_balance(fr.arrays)
            assert (b.fmax, b.tmax) == (fr.meta["fmax_contacts"], fr.meta["tmax_contacts"])
            net = fr.network
            bearing = np.hypot(net.fn, net.ft_magnitude) >= 1e-7
            ratio = net.ft_magnitude[bearing] / (mu * np.abs(net.fn[bearing]))
            assert ratio.max() <= 1 + 1e-12  # the cap holds
            n_cap = int(np.sum(ratio >= 1 - 1e-12))
            on_cap += n_cap
            frames_on_cap += n_cap > 0
            just_below += int(np.sum((ratio > 1 - 1e-8) & (ratio < 1 - 1e-12)))
    assert frames_on_cap >= 1
    # the default (damped dynamics with their tail) and the hybrid: at most 0.2x as many just
    # below the cap as on it; the quench's last oscillations leave more below it (its measured
    # bias, issue 24: 31 on it against 7 below in this run)
    assert on_cap >= (2 if relax == "quench" else 5) * just_below, (on_cap, just_below)


@pytest.mark.slow
def test_a_relaxation_that_reaches_its_cap_is_flagged_not_balanced(tmp_path):
    # set IV's default relaxer with a cap far below what a strain step needs (10^4 steps):
    # LAMMPS does not converge, and the frame is flagged whatever its recomputed residuals;
    # there is no retry at another dt, so the relaxation stops at the cap plus the damped tail
    over = dict(N=64, phi=0.85, prep_max_iter=3000, prep_anneal_steps=200, qs_max_steps=30)
    pack = prepare_packing("IV", 1, tmp_path / "pack.h5", overrides=over, progress=False)
    out = run_simulation("IV", seed=1, protocol="quasistatic", strain_max=0.005,
                         frame_interval=0.0025, out=tmp_path / "qs.h5", overrides=over,
                         packing=pack, progress=False)
    with open_run(out) as run:
        ps = ParameterSet.from_dict(run.attrs["params"])
        assert ps.relax == "damped"
        from jamflow.simulate.inputs import damped_tail_steps
        tail = damped_tail_steps(ps, ps.relax_timestep)
        strained = [fr for fr in run if fr.index > 0]
        assert len(strained) == 2
        for fr in strained:
            assert not fr.meta["converged"] and not fr.meta["force_balanced"]
            assert ps.qs_max_steps <= fr.meta["relax_steps"] <= ps.qs_max_steps + tail
