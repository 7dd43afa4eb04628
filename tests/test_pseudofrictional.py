"""The pseudo-frictional analysis (SI Fig. 6c-d) against hand-derived counts and physics.

(3, 2) counting with every contact a double edge: a graph of n disks and E contacts has
3n - 2 degrees of freedom and 2E constraints; when the doubled graph is (3, 2)-independent,
the floppy modes are 3n - 2 - 2E (Maxwell) and nothing is redundant, and each redundant edge
adds one to that count.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from jamflow.analysis import AnalysisParams, analyze_frame
from jamflow.analysis.pseudofrictional import (
    PSEUDO_MODE,
    PSEUDO_RULES,
    analyze_pseudo_frictional,
    balance_matrix,
    parse_pseudo_mu,
)
from jamflow.analysis.pseudofrictional import solve_pseudo_forces as solve_pseudo_forces_by_rule
from jamflow.analysis.synthetic import lattice_network
from jamflow.campaign.config import Campaign, ConfigError
from jamflow.io.network import ContactNetwork

OVERLAP = 1e-3


def force_free(net: ContactNetwork) -> ContactNetwork:
    """The same contacts without forces: the input the pseudo-frictional procedure takes."""
    return ContactNetwork.from_arrays(net.positions, net.radii, net.box, net.i, net.j,
                                      fn=np.zeros(net.n_contacts), ft=np.zeros(net.n_contacts),
                                      shift=net.shift)


def strip_network(n: int) -> ContactNetwork:
    """A strip of n unit disks, each touching the two before it (triangles sharing edges),
    far from the edges of a large box: 2n - 3 contacts, no periodic wrap."""
    k = np.arange(n)
    pos = np.stack([10.0 + 0.5 * k, 10.0 + (k % 2) * np.sqrt(3) / 2], axis=1)
    ci = np.concatenate([k[1:] - 1, k[2:] - 2])
    cj = np.concatenate([k[1:], k[2:]])
    return ContactNetwork.from_arrays(pos, 0.5 * (1 + OVERLAP), (40.0, 40.0, 0.0), ci, cj,
                                      fn=np.zeros(ci.size), ft=np.zeros(ci.size))


@pytest.mark.parametrize("n, redundant", [(3, 0), (4, 0), (5, 1), (6, 2)])
def test_infinite_friction_counts_like_maxwell_on_double_edges(n, redundant):
    net = strip_network(n)
    n_contacts = 2 * n - 3
    row = analyze_pseudo_frictional(net, math.inf).row
    assert row["n_rattlers"] == 0 and row["n_contacts"] == n_contacts
    assert (row["k"], row["l"]) == (3, 2)
    assert row["n_bonds"] == 2 * n_contacts  # every contact a double edge
    assert row["n_m"] == 0 and row["Z_mu"] == row["Z_NR"]
    # rank of the doubled strip: 2E while independent (n <= 4), 3n - 2 once rigid (n >= 4)
    assert row["n_redundant"] == redundant
    assert row["n_floppy"] == 3 * n - 2 - (2 * n_contacts - redundant)
    # an isolated cluster cannot carry repulsive forces in balance (its virial would vanish)
    assert row["pseudo_balanced"] is False and row["pseudo_n_forceless"] == n_contacts
    assert row["analysis_mode"] == PSEUDO_MODE and math.isinf(row["pseudo_mu"])


def test_periodic_triangular_lattice():
    net = force_free(lattice_network(6, 6, shuffle=False))
    n = net.n_particles
    for mu in (math.inf, 1.0):
        for rule in PSEUDO_RULES:
            res = analyze_pseudo_frictional(net, mu, rule=rule)
            row = res.row
            assert row["Z_NR"] == 6 and row["n_m"] == 0 and row["n_rattlers"] == 0
            assert row["n_redundant"] == 2 * 3 * n - (3 * n - 2)  # 6N constraints, 3N - 2 dofs
            assert row["n_floppy"] == 0 and row["P_inf"] == 1.0
            assert row["pseudo_balanced"] and row["pressure"] == 0.0  # the frame's own forces
            assert np.all(res.forces.ft == 0)  # no friction needed anywhere
            loaded = res.forces.can_bear
            if rule == "forced":
                # isotropic compression balances every disk: every contact can carry force
                assert row["pseudo_n_forceless"] == 0
            else:
                # the least-friction solution is a vertex of the frictionless force polytope
                # of this hyperstatic lattice: a few loaded contacts, not all
                assert 0 < loaded.sum() < net.n_contacts
                assert row["pseudo_n_forceless"] == net.n_contacts - loaded.sum()


def test_frictionless_rows_match_the_standard_graph_with_double_edges():
    """For mu = inf the game is the standard one of a mu -> inf frame: compare with the standard
    analysis of the same contacts at a huge friction (no contact mobilized)."""
    net = force_free(lattice_network(10, 10, keep=0.7, rng=3))
    row = analyze_pseudo_frictional(net, math.inf).row
    ref = analyze_frame(net, AnalysisParams(mu=1e9)).row  # theta_min ~ 2e-9: only degree < 2
    for key in ("n_rattlers", "Z_NR", "n_bonds", "n_redundant", "n_floppy", "P_inf",
                "largest_cluster_size"):
        assert row[key] == ref[key], key


def zigzag_chain(n: int, alpha: float) -> ContactNetwork:
    """n (even) disks in a zig-zag chain that wraps the periodic box along x: bond angle
    +-alpha from the x axis, so every disk has two contacts at angle pi - 2 alpha."""
    d = 1.0
    k = np.arange(n)
    pos = np.stack([k * d * np.cos(alpha), 5.0 + (k % 2) * d * np.sin(alpha)], axis=1)
    box = (n * d * np.cos(alpha), 20.0, 0.0)
    ci, cj = k, (k + 1) % n
    return ContactNetwork.from_arrays(pos, 0.5 * d * (1 + OVERLAP), box, ci, cj,
                                      fn=np.zeros(n), ft=np.zeros(n))


@pytest.mark.parametrize("rule", PSEUDO_RULES)
def test_zigzag_chain_needs_friction_tan_alpha(rule):
    """A two-contact disk balances only with both forces along the line through its contact
    points, at angle alpha to the normals: |f_t|/f_n = tan(alpha) on every contact. The
    balanced network is unique, so both rules find it."""
    alpha = np.deg2rad(30.0)
    net = zigzag_chain(8, alpha)
    kept = np.ones(net.n_contacts, dtype=bool)
    need = np.tan(alpha)

    def solve_pseudo_forces(net, kept, mu):
        return solve_pseudo_forces_by_rule(net, kept, mu, rule)

    loose = solve_pseudo_forces(net, kept, 1.01 * need)
    assert loose.balanced and not loose.mobilized.any() and loose.can_bear.all()
    assert np.abs(loose.ft) / loose.fn == pytest.approx(np.full(8, need), rel=1e-6)
    assert loose.fn.mean() == pytest.approx(1.0)
    # at exactly the needed friction every contact sits on its Coulomb limit
    exact = solve_pseudo_forces(net, kept, need)
    assert exact.balanced and exact.mobilized.all()
    assert np.abs(exact.ft) == pytest.approx(need * exact.fn, rel=1e-9)
    # below it no balanced network exists
    tight = solve_pseudo_forces(net, kept, 0.99 * need)
    assert not tight.balanced and not tight.can_bear.any()
    # unbounded friction: balanced, nothing mobilized
    free = solve_pseudo_forces(net, kept, math.inf)
    assert free.balanced and not free.mobilized.any()
    # the whole analysis: mobilized contacts are single edges, Z_mu = Z_NR - n_m
    row = analyze_pseudo_frictional(net, 0.99 * need).row
    assert row["n_rattlers"] == 8  # below theta_min: all rattlers by the SI's rule


def test_right_angle_zigzag_is_fully_mobilized_at_mu_1():
    """Disks at integer positions (k, k % 2), bonds (1, +-1): every disk has two contacts at
    exactly 90 degrees, which mu = 1 balances only on the Coulomb limit (tan 45 = 1). So with
    mu = 1 every contact is mobilized, a single edge: n_m = 1, Z_mu = Z_NR - n_m = 1 and the
    (3,2) count of the ring of 8 single edges is 3*8 - 2 - 8 = 14 floppy modes; with mu = inf
    or 1.01 the same ring has double edges: 3*8 - 2 - 16 = 6; below mu = 1 all are rattlers."""
    n = 8
    k = np.arange(n)
    pos = np.stack([k * 1.0, 5.0 + (k % 2) * 1.0], axis=1)
    net = ContactNetwork.from_arrays(pos, 0.5 * np.sqrt(2) * (1 + OVERLAP), (float(n), 20.0, 0.0),
                                     k, (k + 1) % n, fn=np.zeros(n), ft=np.zeros(n))
    expect = {1.0: (1.0, 8, 14), math.inf: (0.0, 16, 6), 1.01: (0.0, 16, 6)}
    for mu, (n_m, n_bonds, n_floppy) in expect.items():
        res = analyze_pseudo_frictional(net, mu)
        row = res.row
        assert row["n_rattlers"] == 0 and row["Z_NR"] == 2 and row["pseudo_balanced"], mu
        assert (row["n_m"], row["n_bonds"], row["n_floppy"]) == (n_m, n_bonds, n_floppy), mu
        assert row["Z_mu"] == 2 - n_m and row["n_redundant"] == 0
        assert res.forces.mobilized.sum() == n_m * n
        # the chain carries a uniform force along x: |f_t| = f_n on every contact
        np.testing.assert_allclose(np.abs(res.forces.ft), res.forces.fn)
    assert analyze_pseudo_frictional(net, 0.99).row["n_rattlers"] == n


def jittered_packing(seed: int, keep: float = 0.85):
    """A diluted triangular lattice with jittered positions: generic contact geometry."""
    rng = np.random.default_rng(seed)
    base = lattice_network(8, 8, keep=keep, rng=seed)
    pos = base.positions + rng.normal(scale=0.01, size=base.positions.shape)
    return ContactNetwork.from_arrays(pos, 0.5 * 1.05, base.box, base.i, base.j,
                                      fn=np.zeros(base.n_contacts),
                                      ft=np.zeros(base.n_contacts), shift=base.shift)


@pytest.mark.parametrize("rule", PSEUDO_RULES)
@pytest.mark.parametrize("mu", [math.inf, 1.0, 0.3])
@pytest.mark.parametrize("seed", [0, 2])
def test_force_solution_is_balanced_and_inside_the_cones(mu, seed, rule):
    net = jittered_packing(seed)
    res = analyze_pseudo_frictional(net, mu, rule=rule)
    net = res.network  # the counted contacts, which the masks and forces index
    kept = res.frame.kept
    sol = res.forces
    assert sol.fn.shape == (int(kept.sum()),)
    if not sol.balanced:
        assert not sol.can_bear.any()
        return
    # force and torque balance on every non-rattler, computed independently of the LP matrix
    idx = np.flatnonzero(kept)
    nrm = net.normal[idx]
    tan = np.stack([-nrm[:, 1], nrm[:, 0]], axis=1)
    f_on_i = -sol.fn[:, None] * nrm + sol.ft[:, None] * tan
    force = np.zeros((net.n_particles, 2))
    np.add.at(force, net.i[idx], f_on_i)
    np.add.at(force, net.j[idx], -f_on_i)
    torque = np.zeros(net.n_particles)
    np.add.at(torque, net.i[idx], net.radii[net.i[idx]] * sol.ft)
    np.add.at(torque, net.j[idx], net.radii[net.j[idx]] * sol.ft)
    assert np.abs(force).max() < 1e-6 and np.abs(torque).max() < 1e-6
    assert sol.residual < 1e-6
    assert (sol.fn >= 0).all() and sol.fn.mean() == pytest.approx(1.0)
    if math.isfinite(mu):
        assert (np.abs(sol.ft) <= mu * sol.fn * (1 + 1e-9) + 1e-12).all()
        assert np.abs(sol.ft[sol.mobilized]) == pytest.approx(mu * sol.fn[sol.mobilized])
    # contacts that can bear force carry it (at mu = inf possibly tangential force alone, the
    # closure of the cones); the others carry none
    loaded = (sol.fn > 0) | (sol.ft != 0) if math.isinf(mu) else sol.fn > 0
    assert (loaded == sol.can_bear).all() and (sol.fn[~sol.can_bear] == 0).all()
    assert res.row["n_m"] == pytest.approx(sol.mobilized.sum() / res.row["n_nonrattlers"])


def least_total_friction(net, kept, mu):
    """min sum |ft| over the balanced networks with mean fn = 1, by a second formulation:
    ft free with |ft| <= u and |ft| <= mu fn, min sum u, interior point (no vertex needed)."""
    from scipy.optimize import linprog
    from scipy.sparse import csr_matrix, eye, hstack, vstack

    k = int(kept.sum())
    a = balance_matrix(net, kept)
    zero = csr_matrix((a.shape[0], k))
    a_eq = vstack([hstack([a[:, :k], a[:, k:], zero]),
                   csr_matrix(np.r_[np.ones(k), np.zeros(2 * k)][None, :])])
    b_eq = np.r_[np.zeros(a.shape[0]), k]
    i, o = eye(k), csr_matrix((k, k))
    a_ub = vstack([hstack([o, i, -i]), hstack([o, -i, -i]),        # |ft| <= u
                   hstack([-mu * i, i, o]), hstack([-mu * i, -i, o])])  # |ft| <= mu fn
    res = linprog(np.r_[np.zeros(2 * k), np.ones(k)], A_ub=a_ub, b_ub=np.zeros(4 * k),
                  A_eq=a_eq, b_eq=b_eq, method="highs-ipm",
                  bounds=[(0, None)] * k + [(None, None)] * k + [(0, None)] * k)
    assert res.status == 0
    return res.fun


@pytest.mark.parametrize("seed", [0, 2, 3])
def test_least_friction_vertex_is_optimal_and_mobilizes_where_forced_does_not(seed):
    """The least-friction solution reaches the least total friction found by a second LP, and
    puts contacts on the Coulomb limit where the intersection rule (forced) finds none: so with
    this rule panel (d) can differ from (c)."""
    net = jittered_packing(seed, keep=0.7)
    least = analyze_pseudo_frictional(net, 1.0, rule="least_friction")
    forced = analyze_pseudo_frictional(net, 1.0, rule="forced")
    kept = least.frame.kept
    assert least.row["pseudo_balanced"] and forced.row["pseudo_balanced"]
    total = np.abs(least.forces.ft).sum()
    assert total == pytest.approx(least_total_friction(least.network, kept, 1.0), rel=1e-6)
    assert forced.row["n_m"] == 0 and least.row["n_m"] > 0
    assert np.abs(forced.forces.ft).sum() >= total * (1 - 1e-9)  # any other network: more
    # same graph otherwise: mobilized contacts turn double edges into single ones
    assert least.row["n_bonds"] == forced.row["n_bonds"] - least.forces.mobilized.sum()


def test_frames_with_finite_forces_are_not_inputs():
    """A jammed frame (P >= 1e-7) is a real frictionless packing, not a pseudo-frictional
    input: its row carries P and the stress, and NaN graph columns."""
    net = lattice_network(6, 6, shuffle=False)  # loaded contacts: P > 0
    row = analyze_pseudo_frictional(net, math.inf).row
    want = analyze_frame(net, AnalysisParams(mu=0.0)).row
    assert want["pressure"] >= 1e-7
    assert row["pressure"] == pytest.approx(want["pressure"])
    assert row["sxy"] == pytest.approx(want["sxy"])
    assert row["pseudo_force_free"] is False and row["pseudo_balanced"] is False
    for key in ("Z", "Z_NR", "Z_mu", "n_redundant", "n_floppy", "P_inf", "redundant_fraction"):
        assert math.isnan(row[key]), key
    assert analyze_pseudo_frictional(force_free(net), math.inf).row["pseudo_force_free"] is True


def test_contacts_by_gap_in_the_pseudo_analysis():
    """With contact_gap the procedure analyses every pair closer than delta sigma, not the
    listed overlaps: here a triangular lattice whose bonds are open by 1e-4 sigma."""
    base = lattice_network(6, 6, shuffle=False)
    spacing = base.distance.max()
    net = ContactNetwork.from_arrays(base.positions, 0.5 * (spacing - 1e-4), base.box,
                                     [], [], fn=[], ft=np.zeros((0, 2)))  # nothing listed
    assert analyze_pseudo_frictional(net, math.inf).row["Z"] == 0
    for delta, z in ((1e-5, 0.0), (1e-3, 6.0)):
        row = analyze_pseudo_frictional(net, math.inf, contact_gap=delta).row
        assert row["Z"] == z and row["contact_gap"] == delta, delta
    res = analyze_pseudo_frictional(net, 1.0, contact_gap=1e-3)
    assert res.row["Z_NR"] == 6 and res.row["pseudo_balanced"]
    assert res.network.n_contacts == 3 * net.n_particles
    with pytest.raises(ValueError, match="contact gap"):
        analyze_pseudo_frictional(net, 1.0, contact_gap=0.0)


def test_balance_matrix_of_one_contact():
    net = ContactNetwork.from_arrays([[0.0, 0.0], [0.9, 0.0]], [0.5, 0.5], (10.0, 10.0, 0.0),
                                     [0], [1], fn=[1.0], ft=[0.0])
    a = balance_matrix(net, np.array([True])).toarray()
    # normal force pushes 0 to -x and 1 to +x; tangential force (+y on 0) turns both disks
    np.testing.assert_allclose(a[:, 0], [-1, 0, 0, 1, 0, 0])
    np.testing.assert_allclose(a[:, 1], [0, 1, 1, 0, -1, 1])


def test_parse_pseudo_mu():
    assert math.isinf(parse_pseudo_mu("inf")) and parse_pseudo_mu("1.0") == 1.0
    for bad in ("0", "-1", "nan", "abc", None):
        with pytest.raises(ValueError, match="pseudo-frictional mu"):
            parse_pseudo_mu(bad)


def _config(**analysis):
    return {
        "seeds": [1],
        "campaign": {
            "F0": {"set": "F0", "protocol": "quasistatic", "N": 32, "strain_max": 0.05,
                   "frame_interval": 0.025},
            "II": {"set": "II", "protocol": "quasistatic", "N": 32, "strain_max": 0.05,
                   "frame_interval": 0.025},
            "F0fr": {"set": "F0", "protocol": "finite_rate", "rates": [1e-3], "N": 32,
                     "strain_max": 0.05, "frame_interval": 0.025},
        },
        "analysis": analysis,
    }


def test_campaign_adds_pseudo_variants_to_quasistatic_frictionless_entries():
    camp = Campaign.from_config(_config())
    keys = [a.key for a in camp.entry("F0").analyses]
    assert keys[0] == "eps~1e-08_weak~0_contacts~geometric_kl~2-2_rattlers~angle"  # standard first
    # contacts by gap 1e-4 sigma and the least-friction solution unless the config says
    assert keys[1:] == [
        "eps~1e-12_weak~0_contacts~gap1e-04_kl~3-2_pseudo~inf_rule~least_friction",
        "eps~1e-12_weak~0_contacts~gap1e-04_kl~3-2_pseudo~1_rule~least_friction"]
    assert camp.analysis("F0", keys[2]).cli_args() == (
        "--contact-gap 0.0001 --k 3 --l 2 --pseudo-frictional --pseudo-mu 1.0"
        " --pseudo-rule least_friction")
    assert all(a.pseudo_mu is None for a in camp.entry("II").analyses)
    assert all(a.pseudo_mu is None for a in camp.entry("F0fr").analyses)
    none = Campaign.from_config(_config(pseudo_frictional=[]))
    assert len(none.entry("F0").analyses) == 1
    # a scan of gaps: one variant per (mu, gap); the listed contacts with contact_gap null
    scan = Campaign.from_config(_config(contact_gap_scan=[1e-6, 1e-4, 1e-2]))
    gaps = [(a.pseudo_mu, a.contact_gap) for a in scan.entry("F0").analyses[1:]]
    assert gaps == [(math.inf, 1e-4), (math.inf, 1e-6), (math.inf, 1e-2),
                    (1.0, 1e-4), (1.0, 1e-6), (1.0, 1e-2)]
    listed = Campaign.from_config(_config(contact_gap=None, pseudo_rule="forced"))
    assert listed.entry("F0").analyses[1].key == (
        "eps~1e-12_weak~0_contacts~geometric_kl~3-2_pseudo~inf_rule~forced")
    for bad, key in ((dict(pseudo_frictional=["soft"]), "pseudo_frictional"),
                     (dict(pseudo_frictional=1.0), "pseudo_frictional"),
                     (dict(contact_gap=-1e-4), "contact_gap"),
                     (dict(contact_gap_scan=[0.0]), "contact_gap"),
                     (dict(pseudo_rule="vertex"), "pseudo_rule"),
                     (dict(contacts="force"), "contact_gap")):
        with pytest.raises(ConfigError, match=key):
            Campaign.from_config(_config(**bad))


@pytest.fixture(scope="module")
def frictionless_run(tmp_path_factory):
    from jamflow.simulate import run_simulation

    out = tmp_path_factory.mktemp("f0") / "run.h5"
    run_simulation("F0", seed=1, protocol="quasistatic", strain_max=0.05, frame_interval=0.025,
                   N=32, out=out, progress=False)
    return out


@pytest.mark.slow
def test_cli_pseudo_frictional_table(frictionless_run, tmp_path):
    from jamflow.cli import main
    from jamflow.io.runfile import load_frame

    tables = {}
    for mu in ("inf", "1.0"):
        csv = tmp_path / f"pseudo_{mu}.csv"
        assert main(["analyze", str(frictionless_run), "--out", str(csv), "--pseudo-frictional",
                     "--pseudo-mu", mu, "--no-progress"]) == 0
        tables[mu] = pd.read_csv(csv)
    # contacts by gap and the forced rule through the command line: the rows of a direct call
    csv = tmp_path / "gap.csv"
    assert main(["analyze", str(frictionless_run), "--out", str(csv), "--pseudo-frictional",
                 "--pseudo-mu", "1.0", "--contact-gap", "1e-3", "--pseudo-rule", "forced",
                 "--no-progress"]) == 0
    gap = pd.read_csv(csv)
    assert (gap["contact_gap"] == 1e-3).all() and (gap["pseudo_rule"] == "forced").all()
    for q in range(len(gap)):
        row = analyze_pseudo_frictional(load_frame(frictionless_run, q), 1.0, contact_gap=1e-3,
                                        rule="forced").row
        for key in ("Z", "Z_mu", "n_redundant", "n_floppy", "pressure", "pseudo_force_free"):
            assert gap.loc[q, key] == pytest.approx(row[key], nan_ok=True), key
    std = tmp_path / "standard.csv"
    assert main(["analyze", str(frictionless_run), "--out", str(std), "--no-progress"]) == 0
    standard = pd.read_csv(std)
    assert (standard["analysis_mode"] == "standard").all() and standard["pseudo_mu"].isna().all()
    for mu, table in tables.items():
        assert len(table) == len(standard) == 3
        assert (table["analysis_mode"] == PSEUDO_MODE).all()
        assert (table["pseudo_mu"] == float(mu)).all() and (table["mu"] == 0).all()
        assert set(standard.columns) <= set(table.columns)
        for q in range(3):
            row = analyze_pseudo_frictional(load_frame(frictionless_run, q), float(mu)).row
            for key in ("Z", "Z_NR", "n_m", "Z_mu", "n_redundant", "n_floppy", "P_inf",
                        "pseudo_balanced", "pressure"):
                assert table.loc[q, key] == pytest.approx(row[key], nan_ok=True), key
            # the stress columns are the frame's own
            assert table.loc[q, "pressure"] == pytest.approx(standard.loc[q, "pressure"])
    assert main(["analyze", str(frictionless_run), "--out", str(tmp_path / "x.csv"),
                 "--pseudo-mu", "1.0"]) == 1  # --pseudo-mu without --pseudo-frictional
    assert main(["analyze", str(frictionless_run), "--out", str(tmp_path / "x.csv"),
                 "--pseudo-frictional", "--pseudo-mu", "-2"]) == 1
    for bad in (["--contact-gap", "1e-4"],  # without --pseudo-frictional
                ["--pseudo-frictional", "--pseudo-rule", "vertex"],
                ["--pseudo-frictional", "--contact-gap", "-1"],
                ["--pseudo-frictional", "--contact-gap", "1e-4", "--contacts", "force"]):
        assert main(["analyze", str(frictionless_run), "--out", str(tmp_path / "x.csv"),
                     *bad]) == 1, bad


def test_pseudo_refuses_frictional_runs(tmp_path):
    from jamflow.analysis.run import _pseudo_analysis

    with pytest.raises(ValueError, match="frictionless runs"):
        _pseudo_analysis("run.h5", AnalysisParams(mu=1.0), 1.0, None, None, None, False, 1)
    with pytest.raises(ValueError, match="--epsilon"):
        _pseudo_analysis("run.h5", AnalysisParams(mu=0.0), 1.0, 1e-6, None, None, False, 1)



@pytest.mark.slow
def test_pseudo_z_of_force_free_frames_does_not_move_with_qs_tol(tmp_path):
    """The same packing (phi = 0.82, below jamming) sheared three quasi-static steps with the
    quench stopped at qs_tol = 1e-9 and 1e-8: every frame is force-free, and where the quench
    leaves the disks depends on where it stopped, but the pseudo-frictional analysis of the
    contacts by gap (delta = 1e-4, the campaign's default) does not."""
    from jamflow.campaign.config import DEFAULT_CONTACT_GAP
    from jamflow.io.runfile import open_run
    from jamflow.simulate import run_simulation

    rows, positions = {}, {}
    for tol in (1e-9, 1e-8):
        out = tmp_path / f"tol{tol}.h5"
        run_simulation("F0", seed=3, protocol="quasistatic", strain_max=0.03,
                       frame_interval=0.01, N=64, overrides={"phi": 0.82, "qs_tol": tol},
                       out=out, progress=False)
        with open_run(out) as run:
            nets = [run.frame(q).network for q in range(len(run))]
        positions[tol] = [net.positions for net in nets]
        rows[tol] = {gap: [analyze_pseudo_frictional(net, 1.0, contact_gap=gap).row
                           for net in nets] for gap in (None, DEFAULT_CONTACT_GAP)}
    by_gap = list(zip(rows[1e-9][DEFAULT_CONTACT_GAP], rows[1e-8][DEFAULT_CONTACT_GAP],
                      strict=True))
    assert len(by_gap) == 4
    for a, b in by_gap:
        assert a["pseudo_force_free"] and b["pseudo_force_free"]
        for key in ("Z", "Z_NR", "n_m", "Z_mu", "n_redundant", "n_floppy", "P_inf"):
            assert a[key] == pytest.approx(b[key], nan_ok=True), key
    assert any(a["Z_mu"] > 3 for a, _ in by_gap)  # the frames carry structure to compare
    # the control: the relaxations stopped in other places (the quench leaves the disks where
    # the residual force fell below qs_tol), so the states differ, though not their gaps < delta
    assert any(np.abs(a - b).max() > 1e-9
               for a, b in zip(positions[1e-9], positions[1e-8], strict=True))


def test_a_load_rounded_to_none_carries_no_friction(monkeypatch):
    """The simplex leaves a contact with a normal load below LOAD_TOLERANCE, rounded to none,
    and a tangential load above it: the Coulomb bound |ft| <= mu fn must hold again after the
    rounding, so the contact carries no friction and is not mobilized (with |ft| > 0 at
    fn = 0 the threshold |ft|/fn > mu - eps would call it mobilized; found in the default
    campaign's F0 frames)."""
    import jamflow.analysis.pseudofrictional as P

    real = P._linprog

    def sloppy(*args, **kwargs):
        res = real(*args, **kwargs)
        nk = res.x.size // 3
        res.x[0], res.x[nk], res.x[2 * nk] = 0.5 * P.LOAD_TOLERANCE, 2 * P.LOAD_TOLERANCE, 0.0
        return res

    monkeypatch.setattr(P, "_linprog", sloppy)
    net = zigzag_chain(8, np.deg2rad(30.0))
    forces = P.solve_pseudo_forces(net, np.ones(net.n_contacts, bool), 1.0, "least_friction")
    assert forces.fn[0] == 0.0 and forces.ft[0] == 0.0 and not forces.mobilized[0]
    assert np.all(np.abs(forces.ft) <= 1.0 * forces.fn + 1e-15)
