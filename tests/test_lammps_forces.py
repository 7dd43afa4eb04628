"""The contact law as LAMMPS runs it, checked against SI eqs. (1)-(6) by hand."""

import math

import numpy as np
import pytest

from jamflow.analysis.mobilization import mobilized_contacts
from jamflow.io.dumps import build_frame, read_dump
from jamflow.params import get_parameter_set
from jamflow.simulate import model_block, run_lammps
from jamflow.simulate.inputs import protocol_block
from jamflow.simulate.plan import make_plan
from lammps_helpers import dump_and_run, params, particles_input, run_and_load, system_input

pytestmark = pytest.mark.slow


def test_normal_force_is_spring_plus_mass_weighted_damping(tmp_path):
    # head-on approach along x: no tangential motion, so the force is purely normal
    ps = params(eta=0.0)
    d = 1.19  # centre distance; contact distance (1 + 1.4)/2 = 1.2
    atoms = [dict(type=1, x=4.0, y=5.0, vx=0.3), dict(type=2, x=4.0 + d, y=5.0, vx=-0.1)]
    fr = run_and_load(tmp_path, particles_input(ps, atoms) + dump_and_run(1))
    a = fr.arrays
    assert a["ci"].size == 1
    m1, m2 = math.pi * 0.5**2, math.pi * 0.7**2
    np.testing.assert_allclose(a["mass"], [m1, m2], rtol=1e-14)
    dist = np.linalg.norm(a["pos"][1] - a["pos"][0])
    delta = 1.2 - dist
    v_approach = a["vel"][0, 0] - a["vel"][1, 0]  # i moves towards j (along +x)
    m_eff = m1 * m2 / (m1 + m2)
    expected = ps.k_n * delta + m_eff * ps.eta_n * v_approach
    i = 0 if a["id"][a["ci"][0]] == 1 else 1
    assert a["fn"][0] == pytest.approx(expected, rel=1e-12)
    # the normal force pushes i away from j; no tangential part, no torque
    np.testing.assert_allclose(a["ft"][0], 0.0, atol=1e-15)
    np.testing.assert_allclose(a["torque"], 0.0, atol=1e-15)
    np.testing.assert_allclose(a["branch"][0], a["pos"][1 - i] - a["pos"][i], atol=1e-14)


def _slide(tmp_path, name, ps, v, steps):
    """A small disk sliding along a large one (relative tangential speed 2v)."""
    atoms = [dict(type=1, x=4.0, y=5.0, vy=v), dict(type=2, x=5.19, y=5.0, vy=-v)]
    (tmp_path / name).mkdir()
    fr = run_and_load(tmp_path / name, particles_input(ps, atoms) + dump_and_run(steps))
    a = fr.arrays
    assert a["ci"].size == 1
    ft = a["ft"][0]
    # the tangential force is perpendicular to the branch vector
    assert abs(np.dot(ft, a["branch"][0])) <= 1e-12 * np.linalg.norm(ft) * 1.2 + 1e-16
    # it opposes the sliding of i relative to j (i = the small disk moves +y relative to j)
    sign = 1.0 if a["id"][a["ci"][0]] == 1 else -1.0
    assert sign * ft[1] < 0
    return np.linalg.norm(ft), a["fn"][0]


def test_coulomb_cap_without_damping(tmp_path):
    ps = params(eta=0.0, eta_n=0.0, eta_t=0.0, mu=0.3, dt=0.001)
    # after 1 step the spring holds k_t * (relative displacement) < mu*F_n: sticking
    ft, fn = _slide(tmp_path, "stick", ps, 0.05, 1)
    assert fn == pytest.approx(ps.k_n * 0.01, rel=1e-3)
    assert ft == pytest.approx(ps.k_t * 0.1 * ps.dt, rel=1e-6)
    assert ft < ps.mu * fn
    # after 40 steps k_t * 0.1 * 0.04 = 8e-3 would exceed mu*F_n = 6e-3: capped exactly
    ft, fn = _slide(tmp_path, "slide", ps, 0.05, 40)
    assert ps.k_t * 0.1 * 40 * ps.dt > ps.mu * fn
    assert ft == pytest.approx(ps.mu * fn, rel=1e-12)


def test_coulomb_cap_with_damping(tmp_path):
    # with eta_n, eta_t > 0 the cap uses the full normal force (spring + damping); LAMMPS
    # applies it with the half-step velocities of the integrator, the stored forces use the
    # full-step ones, so equality holds to O(dt) only
    ps = params(eta=0.0, mu=0.3, dt=0.001)
    # tangential damping alone (m_eff eta_t v_t ~ 0.05) exceeds mu*F_n ~ 0.006: sliding at once
    for steps in (1, 40):
        ft, fn = _slide(tmp_path, f"damped{steps}", ps, 0.05, steps)
        assert fn > 0
        assert ft <= ps.mu * abs(fn) * (1 + 1e-3)
        assert ft >= ps.mu * abs(fn) * (1 - 1e-2)


# ---------------------------------------------------------------- frames hold the applied forces


def shear_two_disks(tmp_path, ps, rate, frame_interval, n_frames):
    """Two disks touching along y, sheared at ``rate`` by jamflow's own finite-rate protocol:
    the streaming profile gives them the relative tangential velocity rate * 1.19. Returns the
    frames (index 0..n_frames-1) as stored arrays."""
    plan = make_plan(ps, "finite_rate", frame_interval * (n_frames - 1), rate, frame_interval)
    atoms = [dict(type=1, x=5.0, y=4.0), dict(type=2, x=5.0, y=5.19)]
    text = (system_input(ps, atoms) + model_block(ps, thermo_every=100000) + "\n"
            + protocol_block(ps, plan, 0, None))
    for sub in ("frames", "restarts"):
        (tmp_path / sub).mkdir(parents=True, exist_ok=True)
    run_lammps(text, "two.in", tmp_path, label=f"two disks {tmp_path.name}")
    frames = []
    for k in range(n_frames):
        step = k * plan.frame_steps
        atoms_block = next(read_dump(tmp_path / "frames" / f"atoms.{step}.dump"))
        contacts = next(read_dump(tmp_path / "frames" / f"contacts.{step}.dump"))
        frames.append(build_frame(atoms_block, contacts, k, k * plan.frame_strain).arrays)
    return frames


def _ratio(a):
    assert a["ci"].size == 1
    return float(np.linalg.norm(a["ft"][0]) / abs(a["fn"][0]))


def test_frames_hold_the_applied_contact_forces_of_a_sliding_pair(tmp_path):
    # no global damping: the per-atom force LAMMPS integrated is the contact force alone, so
    # the stored contact must reproduce it; contact damping on, so the force depends on the
    # velocities of the force evaluation (the half step), not those at the end of the step
    ps = params(eta=0.0, mu=0.3, dt=0.001)
    frames = shear_two_disks(tmp_path, ps, rate=0.05, frame_interval=0.005, n_frames=6)
    sliding = 0
    for a in frames[1:]:
        on_i = -a["fn"][0] * a["branch"][0] / np.linalg.norm(a["branch"][0]) + a["ft"][0]
        np.testing.assert_allclose(on_i, a["force"][a["ci"][0]], rtol=0, atol=1e-14)
        np.testing.assert_allclose(-on_i, a["force"][a["cj"][0]], rtol=0, atol=1e-14)
        # the tangential damping alone (m_eff eta_t v_t ~ 0.02) exceeds mu F_n (~ 0.006):
        # sliding in every frame, and the stored ratio is mu to rounding
        ratio = _ratio(a)
        assert abs(ratio - ps.mu) <= 1e-12 * ps.mu
        sliding += 1
        # the frame's velocities are those at the end of the step (the stored state)
        v_rel = a["vel"][0] - a["vel"][1]
        assert abs(v_rel[0]) > 0.01
    assert sliding == 5
    net_mob = mobilized_contacts(_network(frames[-1]), ps.mu, 1e-12)
    assert net_mob.tolist() == [True]


def _network(a):
    from jamflow.io.network import ContactNetwork

    return ContactNetwork.from_arrays(a["pos"], a["radius"], (10.0, 10.0, 0.0), a["ci"], a["cj"],
                                      fn=a["fn"], ft=a["ft"], branch=a["branch"])


def test_a_sticking_contact_just_below_the_cap_is_not_mobilized(tmp_path):
    # slow shear, mu = 1: the tangential force grows through sticking frames. A second run
    # with mu just above the ratio of frame 3 is the same trajectory up to frame 3 (the cap is
    # never reached before), so frame 3 sticks 1e-9 below its cap -- and frame 4 slides
    ps = params(eta=0.0, mu=1.0, dt=0.001)
    frames = shear_two_disks(tmp_path / "mu1", ps, rate=0.005, frame_interval=0.0005, n_frames=5)
    ratios = [_ratio(a) for a in frames[1:]]
    assert all(np.diff(ratios) > 0) and ratios[-1] < 0.9 * ps.mu  # loading, far from mu = 1
    mu_cap = ratios[2] * (1 + 1e-9)
    ps2 = params(eta=0.0, mu=mu_cap, dt=0.001)
    again = shear_two_disks(tmp_path / "cap", ps2, rate=0.005, frame_interval=0.0005,
                            n_frames=5)
    np.testing.assert_array_equal(again[3]["ft"], frames[3]["ft"])
    sticking = _ratio(again[3])
    assert mu_cap - sticking == pytest.approx(1e-9 * sticking, rel=1e-3)
    assert not mobilized_contacts(_network(again[3]), mu_cap, 1e-12)[0]
    # one frame later the spring has passed the cap: sliding, at mu to rounding
    assert abs(_ratio(again[4]) - mu_cap) <= 1e-12 * mu_cap
    assert mobilized_contacts(_network(again[4]), mu_cap, 1e-12)[0]


@pytest.mark.parametrize("rot_damping", ["absolute", "affine"])
def test_sliding_pair_reads_mu_with_global_damping(tmp_path, rot_damping):
    # with the global damping on (translation relative to the flow, rotation against zero or
    # against the vorticity -gdot/2) the half-step velocities are still recovered exactly: a
    # frame reads mu to rounding or lies clearly below it (while the spins spin up towards
    # -gdot/2 the pair sticks for a while), never just below
    ps = params(mu=0.02, dt=0.001, rot_damping=rot_damping, eta_mass_scaled=False)
    frames = shear_two_disks(tmp_path, ps, rate=0.05, frame_interval=0.005, n_frames=5)
    gaps = np.array([(ps.mu - _ratio(a)) / ps.mu for a in frames[1:]])
    at_cap = np.abs(gaps) <= 1e-12
    assert np.all(at_cap | (gaps > 1e-3)), gaps
    assert at_cap[-2:].all()


def test_spin_relaxes_to_the_affine_vorticity(tmp_path):
    # one free disk in a sheared box: with rotational damping relative to the vorticity its
    # spin relaxes from 0 to -gdot/2 at the rate g / I, I = m r^2 / 2 (SI-literal g = eta)
    ps = params(rot_damping="affine", eta_mass_scaled=False, eta=0.5)
    rate, interval = 0.05, 0.005
    plan = make_plan(ps, "finite_rate", 3 * interval, rate, interval)
    text = (system_input(ps, [dict(type=1, x=5.0, y=5.0)]) + model_block(ps) + "\n"
            + protocol_block(ps, plan, 0, None))
    for sub in ("frames", "restarts"):
        (tmp_path / sub).mkdir()
    run_lammps(text, "one.in", tmp_path, label="one disk")
    m, r = np.pi * 0.5**2, 0.5
    kappa = ps.eta / (0.5 * m * r * r)
    for k in range(1, 4):
        step = k * plan.frame_steps
        a = next(read_dump(tmp_path / "frames" / f"atoms.{step}.dump"))
        omega = a.column("omegaz")[0]
        expected = -0.5 * rate * (1 - np.exp(-kappa * step * ps.dt))
        assert omega == pytest.approx(expected, rel=1e-12)


# ---------------------------------------------------------------- a relaxer keeps the cap


def _first_pair_coeff(text: str) -> str:
    return next(line for line in text.splitlines() if line.startswith("pair_coeff"))


def _stopped_after_sliding(tmp_path, ps, law: str, v: float, steps: int):
    """A small disk and a large one driven past each other at the tangential speed 2v (fix
    move: the overlap stays 0.01) for ``steps`` steps under the contact law ``law``, then
    stopped (v, omega zeroed) and evaluated at rest without a step, as a quasi-static frame
    is (templates/at_rest_frame.in). Returns the contact of that evaluation, then of one with
    the model's damped law re-issued (still at rest), as (ft on the small disk, fn) pairs."""
    from jamflow.simulate.inputs import at_rest_frame, contact_law

    atoms = [dict(type=1, x=4.0, y=5.0), dict(type=2, x=5.19, y=5.0)]
    text = "\n".join([
        particles_input(ps, atoms), law, "unfix integ", "group small id 1", "group large id 2",
        f"fix drive1 small move linear 0.0 {v!r} 0.0",
        f"fix drive2 large move linear 0.0 {-v!r} 0.0",
        f"run {steps}", "unfix drive1", "unfix drive2", "fix integ all nve/sphere disc",
        at_rest_frame("0"), contact_law(ps, damped=True), at_rest_frame("1"),
    ]) + "\n"
    (tmp_path / "frames").mkdir(parents=True)
    run_lammps(text, "stop.in", tmp_path, label=f"stopped slide {tmp_path.name}")
    out = []
    for tag in ("0", "1"):
        atoms_block = next(read_dump(tmp_path / "frames" / f"atoms.{tag}.dump"))
        contacts = next(read_dump(tmp_path / "frames" / f"contacts.{tag}.dump"))
        a = build_frame(atoms_block, contacts, 0, 0.0).arrays
        assert a["ci"].size == 1
        sign = 1.0 if a["id"][a["ci"][0]] == 1 else -1.0
        out.append((sign * a["ft"][0], a["fn"][0]))
    return out


@pytest.mark.parametrize("v", [0.001, 0.05])
def test_a_contact_sliding_when_the_relaxer_stops_stays_on_the_cap(tmp_path, v):
    from jamflow.simulate.inputs import contact_law, relax_run

    # mu = 0.3, F_n = k_n 0.01: the cap 6e-3 is reached after 6e-3 / (k_t 2v) time, and the
    # contact slides for as long again before it is stopped. Slow: the damping force of the
    # model's law, m_eff eta_t 2v = 1.6e-3, is below the cap; fast: 7.8e-2, 13x above it
    ps = params(eta=0.0, mu=0.3)
    steps = 2 * math.ceil(ps.mu * ps.k_n * 0.01 / (ps.k_t * 2 * v) / ps.dt)
    law = _first_pair_coeff(relax_run(ps, ""))  # the contact law the default relaxer runs
    (ft, fn), (ft_again, fn_again) = _stopped_after_sliding(tmp_path / "relaxer", ps, law, v,
                                                            steps)
    assert fn == pytest.approx(ps.k_n * 0.01, rel=1e-2)  # the slide opens the gap by ~1e-5
    # on the cap, in its own direction: against the small disk's former motion (+y)
    assert abs(np.linalg.norm(ft) - ps.mu * fn) <= 1e-12 * ps.mu * fn
    assert ft[1] < -0.99 * np.linalg.norm(ft)
    # re-issuing pair_coeff keeps the tangential history: the same force at rest
    np.testing.assert_allclose(ft_again, ft, rtol=0, atol=1e-15)
    assert fn_again == fn
    # the same stop from the model's law with contact damping (the relaxer of issue 17's
    # report): the stored spring is the cap minus the damping force, so at rest the contact
    # is below the cap (slow) or pushes the small disk along its former motion, at the cap
    # (fast)
    (ft_old, fn_old), _ = _stopped_after_sliding(tmp_path / "damped_law", ps,
                                                  contact_law(ps, damped=True), v, steps)
    damping = ps.eta_t * np.prod(ps.masses) / sum(ps.masses) * 2 * v
    cap = ps.mu * fn_old
    assert ft_old[1] == pytest.approx(np.clip(-cap + damping, -cap, cap), rel=1e-2)
    assert (ft_old[1] > 0) == (v == 0.05)


@pytest.mark.parametrize("v", [0.001, 0.02])
def test_default_relaxer_at_its_step_cap_leaves_a_sliding_contact_on_the_cap(tmp_path, v):
    from jamflow.simulate.inputs import at_rest_frame, relax_run, relax_setup

    # set IV's default relaxer, damped dynamics with contact damping, driven through its whole
    # relaxation with the two disks still sliding past each other (fix move), so it never
    # converges and ends on its step cap: the tail without contact damping must still run, or
    # the spring stays the cap minus the damping force m_eff eta_t 2v (slow: 4 % of the cap
    # mu k_n 0.01 = 1e-3; fast: 104 %, the spring reversed). The frame at rest then has the
    # contact on the cap, in its own direction, and LAMMPS reports the relaxation not
    # converged.
    ps = get_parameter_set("IV", {"qs_max_steps": 20})
    assert ps.relax == "damped"
    damping = ps.eta_t * np.prod(ps.masses) / sum(ps.masses) * 2 * v
    assert (0.03 < damping / (ps.mu * ps.k_n * 0.01) < 0.1) == (v == 0.001)
    assert (damping > ps.mu * ps.k_n * 0.01) == (v == 0.02)
    atoms = [dict(type=1, x=4.0, y=5.0), dict(type=2, x=5.19, y=5.0)]
    text = "\n".join([
        particles_input(ps, atoms), relax_setup(ps), "unfix integ", "group small id 1",
        "group large id 2", f"fix drive1 small move linear 0.0 {v!r} 0.0",
        f"fix drive2 large move linear 0.0 {-v!r} 0.0", "variable rstart equal $(step)",
        f"timestep {ps.relax_timestep!r}", relax_run(ps, ""),
        'print "RELAXED $(step-v_rstart) $(v_conv)" file relaxed.txt',
        "unfix drive1", "unfix drive2", "fix integ all nve/sphere disc", at_rest_frame("0"),
    ]) + "\n"
    (tmp_path / "frames").mkdir(parents=True)
    run_lammps(text, "cap.in", tmp_path, label=f"capped damped relaxation {tmp_path.name}")
    _, steps, conv = (tmp_path / "relaxed.txt").read_text().split()
    assert float(conv) == 0.0  # not balanced: the frame would be flagged
    assert int(steps) >= ps.qs_max_steps
    atoms_block = next(read_dump(tmp_path / "frames" / "atoms.0.dump"))
    contacts = next(read_dump(tmp_path / "frames" / "contacts.0.dump"))
    a = build_frame(atoms_block, contacts, 0, 0.0).arrays
    assert a["ci"].size == 1
    sign = 1.0 if a["id"][a["ci"][0]] == 1 else -1.0
    ft, fn = sign * a["ft"][0], a["fn"][0]
    assert fn > 0
    assert abs(np.linalg.norm(ft) - ps.mu * fn) <= 1e-12 * ps.mu * fn
    assert ft[1] < -0.99 * np.linalg.norm(ft)  # against the small disk's motion (+y)
