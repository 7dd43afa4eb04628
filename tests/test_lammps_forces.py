"""The contact law as LAMMPS runs it, checked against SI eqs. (1)-(6) by hand."""

import math

import numpy as np
import pytest

from lammps_helpers import dump_and_run, params, particles_input, run_and_load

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
