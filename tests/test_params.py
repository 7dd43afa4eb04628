"""Parameter sets: Table I values, validation naming the field, overrides and extra sets."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from jamflow.analysis.linear_modes import fastest_contact_mode
from jamflow.analysis.synthetic import lattice_network
from jamflow.params import (
    BUILTIN_SETS,
    DAMPING_DT_PRODUCT,
    DT_OMEGA_CONTACT,
    RELAX_METHODS,
    ParameterSet,
    get_parameter_set,
    load_sets_file,
)


def test_table_one_rows():
    # values typed from SI Table I
    rows = {
        "I": (2.0, 2.0, 1e-4, 3.0, 1.0, 1 / 0.35, 0.81, 16384),
        "II": (2.0, 2.0, 1e-3, 3.0, 1.0, 1 / 0.35, 0.81, 2000),
        "III": (1.0, 1.0, 1e-4, 0.1, 0.1, 10.0, 0.83, 4096),
        "IV": (1.0, 1.0, 1e-3, 0.1, 0.1, 0.1, 0.83, 4096),
    }
    for name, (kn, kt, dg, etan, mu, eta, phi, n) in rows.items():
        ps = get_parameter_set(name)
        assert (ps.k_n, ps.k_t, ps.delta_gamma, ps.eta_n, ps.mu, ps.phi, ps.N) == (
            kn, kt, dg, etan, mu, phi, n)
        assert ps.eta == pytest.approx(eta)
        assert ps.eta_t == pytest.approx(etan / 2)
        assert (ps.dt, ps.rho, ps.diameter_ratio) == (0.002, 1.0, 1.4)


def test_frictionless_set_is_II_with_mu_zero_at_the_jamming_density():
    f0, ii = get_parameter_set("F0"), get_parameter_set("II")
    assert f0.mu == 0.0 and f0.phi == 0.84
    diff = {k for k, v in f0.to_dict().items() if ii.to_dict()[k] != v}
    assert diff == {"name", "mu", "phi", "description"}


def test_derived_masses_and_box():
    ps = get_parameter_set("II")
    m1, m2 = ps.masses
    assert m1 == pytest.approx(math.pi / 4) and m2 == pytest.approx(math.pi * 0.49)
    # packing fraction of the box recomputed by hand
    disk_area = 1000 * math.pi * (0.25 + 0.49)
    assert disk_area / ps.box_length**2 == pytest.approx(0.81)


@pytest.mark.parametrize(
    "field,value",
    [("phi", 1.2), ("phi", 0.0), ("k_n", 0.0), ("k_t", -1.0), ("N", 63), ("dt", 0.5),
     ("mu", -0.1), ("damping", "sideways"), ("diameter_ratio", 0.5), ("qs_tol", 0.0)],
)
def test_invalid_values_name_the_field(field, value):
    with pytest.raises(ValueError, match=f"'{field}'"):
        get_parameter_set("II", overrides={field: value})


def test_dt_bound_follows_stiffness():
    # dt = 0.002 is fine for k_n = 2, but a 10^5 times stiffer spring needs a smaller step
    with pytest.raises(ValueError, match="'dt'.*stability bound"):
        get_parameter_set("II", overrides={"k_n": 2e5})
    assert get_parameter_set("II", overrides={"k_n": 2e5, "dt": 1e-5}).dt == 1e-5


def test_unknown_override_field_is_named():
    with pytest.raises(ValueError, match="'kn'"):
        get_parameter_set("II", overrides={"kn": 3})


def test_string_overrides_are_coerced():
    ps = get_parameter_set("II", overrides={"N": "64", "mu": "0.5", "eta_mass_scaled": "no"})
    assert ps.N == 64 and ps.mu == 0.5 and ps.eta_mass_scaled is False
    with pytest.raises(ValueError, match="'N'"):
        get_parameter_set("II", overrides={"N": "6.5"})


def test_extra_sets_with_base_and_full(tmp_path):
    extra = {
        "soft": {"base": "II", "k_n": 1.0, "k_t": 1.0, "N": 64},
        "mine": {k: v for k, v in BUILTIN_SETS["IV"].to_dict().items()
                 if k not in ("name", "description")},
    }
    soft = get_parameter_set("soft", extra_sets=extra)
    assert (soft.k_n, soft.N, soft.mu) == (1.0, 64, 1.0)
    assert get_parameter_set("mine", extra_sets=extra).eta == 0.1
    with pytest.raises(ValueError, match="missing field"):
        get_parameter_set("x", extra_sets={"x": {"k_n": 1.0}})
    with pytest.raises(ValueError, match="unknown base"):
        get_parameter_set("x", extra_sets={"x": {"base": "VII"}})
    with pytest.raises(ValueError, match="unknown parameter set 'VII'"):
        get_parameter_set("VII")
    p = tmp_path / "sets.json"
    p.write_text(json.dumps({"sets": extra}))
    assert get_parameter_set("soft", extra_sets=load_sets_file(p)).N == 64
    y = tmp_path / "sets.yaml"
    y.write_text("soft:\n  base: II\n  N: 32\n")
    assert get_parameter_set("soft", extra_sets=load_sets_file(y)).N == 32


def test_roundtrip_dict():
    ps = get_parameter_set("III")
    assert ParameterSet.from_dict(json.loads(ps.to_json())) == ps


def test_damping_coefficients():
    # the SI's literal reading by default: one eta (in units of the mass unit) for all
    ps = get_parameter_set("II")
    assert ps.damping_coefficients() == pytest.approx((1 / 0.35, 1 / 0.35))
    ps2 = get_parameter_set("II", overrides={"eta_mass_scaled": True})
    m1, m2 = ps2.masses
    g1, g2 = ps2.damping_coefficients()
    assert g1 == pytest.approx(m1 / 0.35) and g2 == pytest.approx(m2 / 0.35)


def test_dt_bound_includes_the_rotational_damping_rate_where_it_is_explicit():
    # set III, one eta = 10: the small disk (m = pi/4, r = 1/2, I = m r^2 / 2) relaxes its
    # spin at eta / I = 10 / (pi/32) = 101.9 per time, 8x its translational rate eta / m
    ps = get_parameter_set("III")
    m = math.pi / 4
    assert ps.rotational_damping_rate_max == pytest.approx(10 / (0.5 * m * 0.25))
    assert ps.damping_rate_max == pytest.approx(10 / m)
    # by default (rot_damping: affine) a finite-rate run relaxes each spin exactly: no term,
    # and Table I's dt passes with room to spare
    assert not ps.rotational_damping_explicit
    assert "global rotational damping" not in ps.dt_bounds()
    assert get_parameter_set("III", overrides={"dt": 0.006}).dt == 0.006
    # fix viscous/sphere integrates it explicitly: absolute spin damping bounds the shear's dt
    ps = get_parameter_set("III", overrides={"rot_damping": "absolute"})
    assert ps.dt_max == pytest.approx(DAMPING_DT_PRODUCT / ps.rotational_damping_rate_max)
    assert ps.dt == 0.002 <= ps.dt_max
    with pytest.raises(ValueError, match="'dt'.*smallest of: global rotational damping 0.009817"):
        get_parameter_set("III", overrides={"rot_damping": "absolute", "dt": 0.012})
    # damped relaxation integrates it explicitly too: it bounds relax_dt, not the shear's dt
    ps = get_parameter_set("III", overrides={"relax": "damped"})
    assert ps.relax_dt_max == pytest.approx(DAMPING_DT_PRODUCT / ps.rotational_damping_rate_max)
    assert ps.dt_max > ps.relax_dt_max
    # mass-scaled: 2 eta / r^2 = 80 for the small disks
    assert get_parameter_set("III", overrides={"eta_mass_scaled": True}
                             ).rotational_damping_rate_max == pytest.approx(80.0)


def test_contact_mode_bounds_by_hand():
    # set II, disks of diameter 1 and 1.4 (m = pi/4, 0.49 pi): at most 6 contacts on a small
    # disk, 7 on a large one; max z/m = 6 / (pi/4). Normal mode: omega^2 <= 2 k_n z/m; the
    # tangential mode has the disks' inverse mass 1/m + R^2/I = 3/m: omega^2 <= 2 * 3 k_t z/m
    ps = get_parameter_set("II")
    assert ps.max_contacts() == (6, 7)
    zm = 6 / (math.pi / 4)
    w = ps.contact_mode_frequencies()
    assert w["normal contact"] == pytest.approx(math.sqrt(2 * 2.0 * zm))
    assert w["tangential contact"] == pytest.approx(math.sqrt(2 * 3 * 2.0 * zm))
    bounds = ps.dt_bounds()
    assert bounds["tangential contact mode"] == pytest.approx(DT_OMEGA_CONTACT / math.sqrt(
        2 * 3 * 2.0 * zm))
    # the contact damping m_eff eta: a small disk's heaviest partner is a large one,
    # m_eff / m_small = 0.49 / 0.74; tangential rate 3 eta_t, and eta_t = eta_n / 2
    zw = 6 * 0.49 / 0.74
    assert bounds["tangential contact damping"] == pytest.approx(
        DAMPING_DT_PRODUCT / (2 * 3 * 1.5 * zw))
    assert ps.dt_max == min(bounds.values()) == bounds["tangential contact damping"]
    # a quench has no damping at all: its bound is the tangential contact mode
    assert ps.relax_dt_bounds() == ps.contact_mode_dt_bounds()
    assert ps.relax_dt_max == pytest.approx(1 / math.sqrt(2 * 3 * 2.0 * zm))
    # without friction there is no tangential mode: F0's quench is bound by the normal one
    f0 = get_parameter_set("F0")
    assert set(f0.contact_mode_frequencies()) == {"normal contact"}
    assert f0.relax_dt_max == pytest.approx(DT_OMEGA_CONTACT / math.sqrt(2 * 2.0 * zm))


def test_linearized_modes_against_the_bound():
    # one pair: the normal mode is k_n / m_eff, the tangential one 3 k_t / m_eff when the arms
    # are the radii (no overlap), by hand
    m = np.array([math.pi / 4, math.pi * 0.49])
    radius = np.array([0.5, 0.7])
    m_eff = m[0] * m[1] / m.sum()
    one = dict(radius=radius, mass=m, ci=np.array([0]), cj=np.array([1]),
               branch=np.array([[1.2, 0.0]]))
    assert fastest_contact_mode(**one, k_n=2.0, k_t=0.1, tangential=True) == pytest.approx(
        math.sqrt(2.0 / m_eff))
    assert fastest_contact_mode(**one, k_n=0.1, k_t=2.0, tangential=True) == pytest.approx(
        math.sqrt(3 * 2.0 / m_eff))
    # a triangular crystal of small disks, 6 contacts each, the densest case: its fastest
    # mode lies above every pair's and below the bound of ParameterSet
    net = lattice_network(8, 8, shuffle=False)
    ps = get_parameter_set("II")
    crystal = fastest_contact_mode(net.radii, np.pi * net.radii**2, net.i, net.j, net.branch,
                                   k_n=2.0, k_t=2.0)
    pair = math.sqrt(3 * 2.0 / (math.pi / 8))
    assert pair < crystal <= ps.contact_mode_frequencies()["tangential contact"]


def test_schema_override_defaults_are_the_parameter_set_defaults():
    # snakemake fills every entry's 'overrides' with the schema's defaults, so a schema default
    # that differs from the ParameterSet field's would silently change every campaign run
    schema = yaml.safe_load((Path(__file__).resolve().parents[1] / "workflow" / "schemas"
                             / "config.schema.yaml").read_text())
    overrides = (schema["properties"]["campaign"]["additionalProperties"]["properties"]
                 ["overrides"]["properties"])
    defaults = {f: getattr(BUILTIN_SETS["IV"], f) for f in overrides}
    assert {"relax", "relax_handoff", "relax_damped_steps", "relax_dt", "qs_tol"} <= set(defaults)
    # relax has no schema default: each set has its own (damped for III and IV, quench for
    # the others), which a default filled in by snakemake would override
    assert "default" not in overrides["relax"]
    assert tuple(overrides["relax"]["enum"]) == RELAX_METHODS
    for name, spec in overrides.items():
        if name != "relax":
            assert spec["default"] == defaults[name], name


def test_finite_rate_frame_interval_rounds_to_whole_steps():
    from jamflow.simulate.plan import make_plan

    ps = get_parameter_set("I", overrides={"dt": 0.003})
    # 0.01 / (2e-3 * 0.003) = 1666.67 steps: 1667, and the plan holds the strain reached
    plan = make_plan(ps, "finite_rate", 0.05, rate=2e-3, frame_interval=0.01)
    assert plan.frame_steps == 1667
    assert plan.frame_strain == pytest.approx(1667 * 2e-3 * 0.003, rel=1e-15)
    assert plan.n_frames == 5  # 0.050010 > 0.05: the fifth interval is not reached
    with pytest.raises(ValueError, match="below one MD step.*6e-06"):
        make_plan(ps, "finite_rate", 0.05, rate=2e-3, frame_interval=2e-6)
