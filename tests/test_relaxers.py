"""The relaxer registry (:mod:`jamflow.relaxers`) and the balance test relative to the force
scale (:meth:`jamflow.io.forcebalance.Balance.balanced`, issue 24)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import numpy as np
import pytest
import yaml

from jamflow import relaxers
from jamflow.io.forcebalance import balance_meta, frame_balance
from jamflow.params import BUILTIN_SETS, QS_TOL_REL, get_parameter_set


def test_unknown_relaxer_is_rejected_naming_the_key():
    with pytest.raises(ValueError, match="key 'relax' must be one of 'damped', 'quench', "
                       "'quench_damped'"):
        relaxers.get("fire")
    with pytest.raises(ValueError, match="field 'relax' = 'fire' must be one of"):
        get_parameter_set("IV", {"relax": "fire"})


def test_every_module_is_a_registered_relaxer_with_its_template():
    pkg = Path(relaxers.__file__).parent
    modules = {p.stem for p in pkg.glob("*.py")} - {"__init__", "base"}
    assert modules == set(relaxers.REGISTRY) == {"quench", "damped", "quench_damped"}
    for name, r in relaxers.REGISTRY.items():
        assert r.name == name
        assert resources.files("jamflow").joinpath("templates", f"{r.template}.in").is_file()
        ps = get_parameter_set("IV", {"relax": name})
        assert ps.relax_timestep == r.timestep(ps) > 0
        assert ps.relax_dt_max == min(r.dt_bounds(ps).values())


def test_schema_enum_is_the_registry():
    schema = yaml.safe_load((Path(__file__).resolve().parents[1] / "workflow" / "schemas"
                             / "config.schema.yaml").read_text())
    spec = (schema["properties"]["campaign"]["additionalProperties"]["properties"]
            ["overrides"]["properties"]["relax"])
    assert tuple(spec["enum"]) == relaxers.names()


def test_default_relaxer_per_set():
    # mu = 0.1 relaxes by the SI's damped dynamics (at their stability bound), the others by
    # the quench (set II's damped dynamics do not converge within 1e6 steps)
    assert {n: s.relax for n, s in BUILTIN_SETS.items()} == {
        "I": "quench", "II": "quench", "III": "damped", "IV": "damped", "F0": "quench"}
    iv = get_parameter_set("IV")
    # 0.9 of the tangential contact mode's bound, the smallest term for set IV
    assert iv.relax_timestep == pytest.approx(0.9 * iv.contact_mode_dt_bounds()[
        "tangential contact mode"])


def ring(fn: np.ndarray) -> dict:
    """Three disks in a row along x in a periodic box (0-1, 1-2, 2 with 0's image): with
    equal normal forces every disk is balanced; disk k's net force is fn[k-1] - fn[k] (hand
    derived: contact c pushes disk c in -x and disk c+1 in +x)."""
    return dict(radius=np.full(3, 0.5), ci=np.array([0, 1, 2]), cj=np.array([1, 2, 0]),
                fn=np.asarray(fn, float), ft=np.zeros((3, 2)),
                branch=np.array([[0.99, 0.0]] * 3))


def test_a_frame_whose_forces_sit_at_the_tolerance_is_not_balanced():
    tol = 1e-9
    # contact forces 1e-8 (P ~ 1e-8, set II's noise floor) and a net force of 5e-10 on two
    # disks: below qs_tol, but 5 % of the contact forces: not a balanced state
    weak = frame_balance(ring([1e-8, 1e-8, 1e-8 - 5e-10]))
    assert weak.fmax == pytest.approx(5e-10, rel=1e-6)
    assert weak.fmax < tol
    assert not weak.balanced(tol)
    assert not balance_meta(ring([1e-8, 1e-8, 1e-8 - 5e-10]), tol)["force_balanced"]
    # the same residual under contact forces of 1e-4 is balanced (5e-6 of them) ...
    strong = frame_balance(ring([1e-4, 1e-4, 1e-4 - 5e-10]))
    assert strong.balanced(tol) and strong.fscale == pytest.approx(1e-4, rel=1e-4)
    # ... as is a frame whose every contact force is below qs_tol (force-free), whatever its
    # relative residual
    free = frame_balance(ring([6e-10, 6e-10, 1e-10]))
    assert free.fmax == pytest.approx(5e-10) and free.balanced(tol)
    # and above qs_tol nothing is balanced
    assert not frame_balance(ring([1e-3, 1e-3, 1e-3 - 2e-9])).balanced(tol)
    # the relative threshold is QS_TOL_REL: 0.5 % passes, 2 % fails
    assert frame_balance(ring([1e-7, 1e-7, 1e-7 - 5e-10])).balanced(tol, QS_TOL_REL)
    assert not frame_balance(ring([1e-7, 1e-7, 1e-7 - 2e-9])).balanced(1e-8, QS_TOL_REL)


def test_lammps_balance_expression_has_every_threshold():
    from jamflow.simulate.inputs import balanced

    ps = get_parameter_set("II", {"qs_tol": 2e-9, "qs_tol_rel": 0.04})
    text = balanced(ps)
    # at half of each threshold, torques against the force scale times the small radius
    for part in ("v_fm<1e-09", "v_tm<1e-09", "v_fm<0.02*c_cfa", "v_tm<0.01*c_cfa",
                 "c_cfx<1e-09", "c_cfm>-1e-09"):
        assert part in text, part
