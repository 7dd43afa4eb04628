"""Stored contacts against LAMMPS's own per-atom forces and pressure tensor."""

import numpy as np
import pytest

from jamflow.analysis.stress import stress_tensor
from jamflow.io.dumps import build_frame, read_dump
from jamflow.io.network import ContactNetwork
from jamflow.io.runfile import open_run
from jamflow.params import ParameterSet
from jamflow.simulate import model_block, run_lammps, run_simulation
from jamflow.simulate.inputs import protocol_block
from jamflow.simulate.plan import make_plan
from lammps_helpers import params, system_input

pytestmark = pytest.mark.slow

UNDAMPED = dict(eta=0.0, eta_n=0.0, eta_t=0.0, N=64, phi=0.85, prep_max_iter=3000,
                prep_anneal_steps=500)


def contact_virial(net):
    """(1/A) sum_c b_a f_b with b from i to j and f the force on i: (2, 2)."""
    f = net.force_on_i
    return np.einsum("ca,cb->ab", net.branch, f) / net.box.area


@pytest.fixture(scope="module")
def undamped_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("undamped") / "run.h5"
    run_simulation("II", seed=4, protocol="finite_rate", rate=0.01, strain_max=0.04,
                   frame_interval=0.01, out=out, overrides=UNDAMPED, progress=False,
                   store_forces=True)  # LAMMPS's own per-atom totals, to check against
    return out


def test_contacts_sum_to_lammps_forces(undamped_run):
    # with every damping off the only forces are contact forces, so the per-particle sum of
    # the stored contact forces must reproduce LAMMPS's fx, fy: checks i/j, the sign of
    # dx = x_i - x_j and of the tangential force
    with open_run(undamped_run) as run:
        assert len(run) == 5
        checked = 0
        for fr in run:
            assert fr.forces_stored
            net = fr.network
            scale = max(1e-300, float(np.abs(fr["force"]).max()))
            np.testing.assert_allclose(net.net_contact_force(), fr["force"], atol=1e-12 * scale
                                       + 1e-15)
            if net.n_contacts:
                checked += 1
                if fr.index > 0:  # frame 0 is the unsheared state: springs unloaded
                    assert np.abs(net.ft).max() > 1e-4
                # torques from the tangential forces; LAMMPS puts the contact point at
                # R - delta/2 from each centre: i gets arm_i n x f_t, j gets (-arm_j n) x (-f_t)
                tq = np.zeros(fr.n_particles)
                r, n, half = net.radii, net.normal, net.overlap / 2
                cross = n[:, 0] * net.ft[:, 1] - n[:, 1] * net.ft[:, 0]
                np.add.at(tq, net.i, (r[net.i] - half) * cross)
                np.add.at(tq, net.j, (r[net.j] - half) * cross)
                np.testing.assert_allclose(tq, fr["torque"], atol=1e-12 * scale + 1e-15)
        assert checked >= 3


def test_contact_stress_equals_lammps_virial_pressure(undamped_run):
    with open_run(undamped_run) as run:
        for fr in run:
            net = fr.network
            if not net.n_contacts:
                continue
            w = contact_virial(net)
            # LAMMPS: P_ab = (1/A) sum (x_i - x_j)_a F_i,b = -(1/A) sum b_a f_b
            m = fr.meta
            p = max(abs(m["pxx_virial"]), 1e-300)
            assert -w[0, 0] == pytest.approx(m["pxx_virial"], rel=1e-9, abs=1e-12 * p)
            assert -w[1, 1] == pytest.approx(m["pyy_virial"], rel=1e-9, abs=1e-12 * p)
            assert -w[0, 1] == pytest.approx(m["pxy_virial"], rel=1e-9, abs=1e-12 * p)
            # the tangential forces make the virial asymmetric: LAMMPS's pxy is sum b_x f_y,
            # and the other ordering is measurably different
            if fr.index > 0:
                assert abs(w[0, 1] - w[1, 0]) > 1e-6 * abs(w[0, 0])


def test_quasistatic_frame_stress_with_damping(tmp_path):
    # at force balance the damping forces vanish, so with the Table I damping the stored
    # contacts also give LAMMPS's pressure and its per-atom forces
    out = tmp_path / "qs.h5"
    run_simulation("II", seed=2, protocol="quasistatic", strain_max=0.002, out=out,
                   overrides=dict(N=32, phi=0.86, prep_max_iter=3000, prep_anneal_steps=500,
                                  qs_tol=1e-8, qs_max_steps=300000), progress=False,
                   store_forces=True)
    with open_run(out) as run:
        assert len(run) == 3
        fr = run.frame(-1)
        net = fr.network
        assert net.n_contacts > fr.n_particles  # jammed at phi = 0.86
        assert fr.meta["converged"] and fr.meta["fmax"] < 1e-7
        w = contact_virial(net)
        for (a, b), key in (((0, 0), "pxx_virial"), ((1, 1), "pyy_virial"),
                            ((0, 1), "pxy_virial")):
            assert -w[a, b] == pytest.approx(fr.meta[key], rel=1e-6)
        # mechanical balance: the contact forces alone balance (LAMMPS's force also holds the
        # damping -eta m v, which the convergence test bounds separately)
        assert np.abs(net.net_contact_force()).max() < 2e-8
        ps = ParameterSet.from_dict(run.attrs["params"])
        g = np.array(ps.damping_coefficients())[fr["type"] - 1]
        damping = g[:, None] * fr["vel"]
        np.testing.assert_allclose(net.net_contact_force(), fr["force"] + damping, atol=1e-10)


def test_frame_stress_matches_lammps_pressure_with_a_streaming_bias(tmp_path):
    # a sheared, damped 6 x 6 square crystal (overlap 0.02), through jamflow's own finite-rate
    # protocol; LAMMPS's compute pressure with a temp/deform bias (kinetic term relative to
    # the streaming profile) printed at every frame step must equal jamflow's stress of the
    # stored frame -- the contact part now with the applied (half-step) damping forces too
    ps = params(mu=0.5)
    rate, n = 0.02, 6
    spacing = 0.98
    L = n * spacing
    atoms = [dict(type=1, x=(q % n + 0.5) * spacing, y=(q // n + 0.5) * spacing)
             for q in range(n * n)]
    plan = make_plan(ps, "finite_rate", 0.04, rate, 0.01)
    probe = (
        "compute         tdef all temp/deform\n"
        "compute         pdef all pressure tdef\n"
        f"fix             pdefprint all print {plan.frame_steps} \"PDEF $(step) "
        "$(c_pdef[1]:%.17g) $(c_pdef[2]:%.17g) $(c_pdef[4]:%.17g)\" append pdef.txt screen no\n"
    )
    text = (system_input(ps, atoms, L) + model_block(ps, thermo_every=100000) + "\n" + probe
            + protocol_block(ps, plan, 0, None))
    for sub in ("frames", "restarts"):
        (tmp_path / sub).mkdir()
    run_lammps(text, "crystal.in", tmp_path, label="crystal")
    # fix print also prints at the setup of the next run, after the frame: keep the first
    lammps = {}
    for line in (tmp_path / "pdef.txt").read_text().splitlines():
        if line.startswith("PDEF"):
            w = line.split()
            lammps.setdefault(int(w[1]), np.array(w[2:], float))
    checked = 0
    for k in range(1, plan.n_frames):
        step = k * plan.frame_steps
        atoms_block = next(read_dump(tmp_path / "frames" / f"atoms.{step}.dump"))
        contacts = next(read_dump(tmp_path / "frames" / f"contacts.{step}.dump"))
        fr = build_frame(atoms_block, contacts, k, k * plan.frame_strain)
        a = fr.arrays
        net = ContactNetwork.from_arrays(a["pos"], a["radius"], fr.box, a["ci"], a["cj"],
                                         fn=a["fn"], ft=a["ft"], branch=a["branch"],
                                         masses=a["mass"], velocities=a["vel"],
                                         meta={"origin": fr.origin})
        sigma = stress_tensor(net, shear_rate=rate)
        kinetic = sigma - stress_tensor(net, kinetic=False)
        pxx, pyy, pxy = lammps[step]
        scale = abs(pxx)
        assert sigma[0, 0] == pytest.approx(pxx, rel=1e-10, abs=1e-13 * scale)
        assert sigma[1, 1] == pytest.approx(pyy, rel=1e-10, abs=1e-13 * scale)
        assert sigma[0, 1] == pytest.approx(pxy, rel=1e-10, abs=1e-13 * scale)
        # the peculiar kinetic stress is small but not zero, and the streaming profile would
        # have added m (gdot y)^2 / V to sxx
        full = stress_tensor(net)
        assert abs(full[0, 0] - sigma[0, 0]) > 100 * abs(kinetic[0, 0]) > 0
        checked += 1
    assert checked == plan.n_frames - 1
