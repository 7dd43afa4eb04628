"""Config fields survive validation (issue 26, cases 3 and 7): schema defaults fill only what the
user left out, a field given twice is an error naming both places, every enumerated field is
checked wherever it appears, phi stays below hexagonal close packing, rate folders are canonical.

Two property-based tests (hypothesis) check the schema as a whole: a config the validator accepts
reaches ``parameters.json`` with the user's values, and a value outside a field's documented
range is refused with the key named.
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from jamflow.campaign.config import Campaign, ConfigError, format_rate
from jamflow.campaign.schema import (
    ConfigSchemaError,
    effective_schema,
    load_yaml,
    parameter_field_specs,
    validate_config,
)
from jamflow.commands.cost import load_campaign
from jamflow.params import BUILTIN_SETS, PHI_HEXAGONAL, get_parameter_set

ROOT = Path(__file__).resolve().parents[1]
SCHEMA_PATH = ROOT / "workflow" / "schemas" / "config.schema.yaml"
SCHEMA = yaml.safe_load(SCHEMA_PATH.read_text())
FIELD_SPECS = parameter_field_specs(SCHEMA)
CASE = {"sets": {"X": {"base": "II", "relax": "damped", "qs_tol": 1.0e-6, "relax_dt": 0.01}},
        "campaign": {"X": {"set": "X", "protocol": "quasistatic", "N": 64,
                           "strain_max": 0.01, "frame_interval": 0.005}}}


def campaign_of(config: dict) -> Campaign:
    validate_config(config, SCHEMA, source="test config")
    return Campaign.from_config(config)


def parameters_json(campaign: Campaign, entry: str) -> dict:
    return json.loads(campaign.parameters_json(entry))[entry]


def test_set_fields_survive_validation_in_plan(tmp_path, monkeypatch):
    cfg = tmp_path / "c.yaml"
    cfg.write_text(yaml.safe_dump(CASE))
    monkeypatch.chdir(ROOT)  # where `jamflow plan` finds the schema
    p = parameters_json(load_campaign(cfg), "X")
    assert (p["relax"], p["qs_tol"], p["relax_dt"]) == ("damped", 1e-6, 0.01)
    # the schema's defaults are still filled in where nothing was given
    config = copy.deepcopy(CASE)
    validate_config(config, SCHEMA)
    assert config["campaign"]["X"]["overrides"] == {}
    assert config["campaign"]["X"]["ranks"] == 1 and config["seeds"] == [1, 2]
    assert "relax" not in config["sets"]["X"] or config["sets"]["X"]["relax"] == "damped"


@pytest.mark.slow
def test_set_fields_survive_validation_in_snakemake(tmp_path):
    from test_workflow import copy_workflow, snakemake

    work = copy_workflow(tmp_path)
    (work / "c.yaml").write_text(yaml.safe_dump(CASE))
    snakemake("results/X/parameters.json", "--cores", "1", "--configfile", "c.yaml", cwd=work)
    p = json.loads((work / "results/X/parameters.json").read_text())["X"]
    assert (p["relax"], p["qs_tol"], p["relax_dt"]) == ("damped", 1e-6, 0.01)
    bad = copy.deepcopy(CASE)
    bad["sets"]["X"]["relax"] = "nonsense"
    (work / "bad.yaml").write_text(yaml.safe_dump(bad))
    proc = snakemake("-n", "--cores", "1", "--configfile", "bad.yaml", cwd=work, check=False)
    assert proc.returncode != 0
    text = proc.stdout + proc.stderr
    assert "sets.X.relax: 'nonsense' is not one of" in text and "Job stats" not in text
    (work / "twice.yaml").write_text("campaign:\n  X: {protocol: quasistatic}\n"
                                     "seeds: [1]\nseeds: [2]\n")
    proc = snakemake("-n", "--cores", "1", "--configfile", "twice.yaml", cwd=work, check=False)
    assert proc.returncode != 0 and "key 'seeds' given twice" in proc.stdout + proc.stderr


def test_an_enumerated_field_is_checked_in_sets_too():
    bad = copy.deepcopy(CASE)
    bad["sets"]["X"]["relax"] = "nonsense"
    with pytest.raises(ConfigSchemaError, match=r"sets\.X\.relax: 'nonsense' is not one of"):
        campaign_of(bad)
    # and in Python, where no schema is at hand, for every set, used or not
    unused = {"sets": {"Y": {"base": "IV", "relax": "nonsense"}},
              "campaign": {"II": {"protocol": "quasistatic", "N": 64}}}
    with pytest.raises(ConfigError, match=r"^sets\.Y\.relax: .*'nonsense'"):
        Campaign.from_config(unused)


def test_the_mechanism_is_generic_over_where_a_field_is_defined():
    # a field defined only under sets: is checked under overrides as well, and the other way
    schema = copy.deepcopy(SCHEMA)
    sets_obj = schema["properties"]["sets"]["additionalProperties"]
    sets_obj["properties"]["colour"] = {"type": "string", "enum": ["red"], "description": "x"}
    merged = effective_schema(schema)
    overrides = (merged["properties"]["campaign"]["additionalProperties"]["properties"]
                 ["overrides"]["properties"])
    assert overrides["colour"]["enum"] == ["red"]
    assert "base" not in overrides  # a key marked x-local stays where it is
    for name, spec in FIELD_SPECS.items():
        assert merged["properties"]["sets"]["additionalProperties"]["properties"][name] == spec


def test_n_given_twice_with_different_values_names_both_places():
    config = copy.deepcopy(CASE)
    config["campaign"]["X"]["overrides"] = {"N": 128}
    with pytest.raises(ConfigError, match=r"campaign\.X\.N: 64 disagrees with "
                       r"campaign\.X\.overrides\.N: 128"):
        campaign_of(config)
    config["campaign"]["X"]["overrides"] = {"N": 64}  # the same value twice is harmless
    assert parameters_json(campaign_of(config), "X")["N"] == 64


def test_a_key_given_twice_in_a_yaml_file_names_both_lines(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("campaign:\n  X:\n    protocol: quasistatic\n    N: 32\n    N: 64\n")
    with pytest.raises(ConfigSchemaError, match=r"c\.yaml:5: key 'N' given twice in one "
                       r"mapping \(lines 4 and 5\)"):
        load_yaml(f)


def test_phi_at_or_above_hexagonal_close_packing_is_refused():
    assert PHI_HEXAGONAL == pytest.approx(0.9069, abs=1e-4)
    for phi in (0.9069, 0.95, 0.99):
        with pytest.raises(ValueError, match=r"field 'phi' = .* hexagonal close packing"):
            get_parameter_set("II", {"phi": phi})
        config = copy.deepcopy(CASE)
        config["campaign"]["X"]["overrides"] = {"phi": phi}
        with pytest.raises(ConfigError, match=r"^campaign\.X\.overrides\.phi: "):
            campaign_of(config)
    assert get_parameter_set("II", {"phi": 0.9}).phi == 0.9


def test_prepare_refuses_phi_above_close_packing(tmp_path, capsys):
    from jamflow.cli import main

    rc = main(["prepare", "--set", "II", "--N", "64", "--set-override", "phi=0.95", "--seed",
               "1", "--out", str(tmp_path / "p.h5")])
    assert rc == 1 and "'phi'" in capsys.readouterr().err
    assert not (tmp_path / "p.h5").exists()


def test_rate_folders_are_canonical():
    # the default campaign's rates keep their names
    for rate, name in ((2.0e-3, "2e-03"), (1.0e-3, "1e-03"), (5.0e-4, "5e-04"),
                       (5.0e-6, "5e-06"), (5e-8, "5e-08"), (2.5e-5, "2.5e-05"),
                       (1.6e-3, "1.6e-03"), (1.6e-4, "1.6e-04"), (0.0, "0")):
        assert format_rate(rate) == name
        assert rate == 0 or float(name) == rate
    # however a rate is written, one name
    assert {format_rate(r) for r in (1.0e-3, 0.001, 1e-3, 10e-4)} == {"1e-03"}
    base = {"campaign": {"I": {"protocol": "finite_rate", "N": 64, "strain_max": 0.02,
                               "frame_interval": 0.01}}}
    config = copy.deepcopy(base)
    config["campaign"]["I"]["rates"] = [1.0e-3, 0.001]
    with pytest.raises(ConfigError, match=r"campaign\.I\.rates: repeated rate .*rate~1e-03"):
        campaign_of(config)
    # a rate the folder name cannot hold exactly is refused, naming the value to give
    config = copy.deepcopy(base)
    config["campaign"]["I"]["rates"] = [1.0e-3, 1.0000001e-3]
    with pytest.raises(ConfigError, match=r"campaign\.I\.rates: 0\.0010000001 has more than 6 "
                       r"significant digits; its folder would be rate~1e-03"):
        campaign_of(config)
    config["campaign"]["I"]["rates"] = [1.6e-3]
    c = campaign_of(config)
    assert c.runs()[0].dir == "results/I/finite_rate/rate~1.6e-03/seed~1"
    assert c.rate_value("I", "1.6e-03") == 1.6e-3


# ----------------------------------------------------------------------------- properties
def _positive(lo=1e-12, hi=1e3):
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


#: ParameterSet fields a user may set, with values inside the documented ranges (the schema's
#: where it documents them)
def _field_value(name: str):
    spec = FIELD_SPECS.get(name, {})
    if "enum" in spec:
        return st.sampled_from(spec["enum"])
    return {
        "qs_tol": _positive(1e-12, 1e-3),
        "qs_tol_rel": _positive(1e-6, 0.5),
        "relax_dt": st.sampled_from([0.0, 0.001, 0.005]),
        "relax_handoff": _positive(1e-3, 10),
        "relax_damped_steps": st.integers(1, 10**6),
        "mu": st.sampled_from([0.0, 0.1, 0.5, 1.0]),
        "phi": st.floats(0.5, 0.9, allow_nan=False),
        "eta": _positive(0.01, 10),
        "prep_anneal_steps": st.integers(0, 10**4),
        "qs_max_steps": st.integers(1, 10**6),
        "skin": _positive(0.05, 0.5),
    }[name]


USER_FIELDS = sorted({"qs_tol", "relax_dt", "relax_handoff", "relax_damped_steps", "mu", "phi",
                      "eta", "prep_anneal_steps", "qs_max_steps", "skin", *FIELD_SPECS})


@st.composite
def layered_configs(draw):
    """A config with a set under ``sets:`` (its fields), an entry of that set (maybe N) and
    the entry's overrides: the user's values at each level."""
    base = draw(st.sampled_from(sorted(BUILTIN_SETS)))
    set_fields = draw(st.dictionaries(st.sampled_from(USER_FIELDS), st.none(), max_size=5))
    set_fields = {k: draw(_field_value(k)) for k in set_fields}
    over = draw(st.dictionaries(st.sampled_from(USER_FIELDS), st.none(), max_size=3))
    over = {k: draw(_field_value(k)) for k in over}
    entry = {"set": "X", "protocol": draw(st.sampled_from(["quasistatic", "finite_rate"])),
             "strain_max": 0.02, "frame_interval": 0.01}
    if entry["protocol"] == "finite_rate":
        entry["rates"] = draw(st.lists(st.sampled_from([2e-3, 1e-3, 5e-4, 1.6e-3, 5e-6]),
                                       min_size=1, max_size=3, unique=True))
    if draw(st.booleans()):
        entry["N"] = draw(st.integers(16, 256)) * 2
    if over or draw(st.booleans()):
        entry["overrides"] = over
    return {"sets": {"X": {"base": base, **set_fields}}, "campaign": {"E": entry}}


@settings(max_examples=150, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(config=layered_configs())
def test_accepted_configs_reach_parameters_json_with_the_users_values(config, tmp_path_factory):
    text = yaml.safe_dump(config)
    f = tmp_path_factory.mktemp("cfg") / "c.yaml"
    f.write_text(text)
    loaded = load_yaml(f)
    # every drawn value lies inside its documented range, so the config must be accepted (a
    # refusal here would also make the check below vacuous)
    campaign = campaign_of(loaded)
    params = parameters_json(campaign, "E")
    user = config["sets"]["X"]
    entry = config["campaign"]["E"]
    expected = {k: v for k, v in BUILTIN_SETS[user["base"]].to_dict().items()
                if k not in ("name", "description")}
    expected.update({k: v for k, v in user.items() if k != "base"})
    if "N" in entry:
        expected["N"] = entry["N"]
    expected.update(entry.get("overrides") or {})
    for key, want in expected.items():
        assert params[key] == want, (key, params[key], want, text)


def _leaves(schema: dict, path=()):
    """(dotted path, spec) of every leaf property with a documented range or choice; the
    entry, set and figure names of a path are E, X and the property's own name."""
    out = []
    for name, spec in (schema.get("properties") or {}).items():
        p = (*path, name)
        if spec.get("type") == "object" or "properties" in spec:
            out += _leaves(spec, p)
            extra = spec.get("additionalProperties")
            if isinstance(extra, dict) and extra.get("type") == "object":
                key = {"campaign": "E", "sets": "X"}.get(name, "k")
                out += _leaves(extra, (*p, key))
            continue
        items = spec.get("items") if spec.get("type") == "array" else None
        if isinstance(items, dict) and any(k in items for k in ("enum", "minimum",
                                                                  "exclusiveMinimum")):
            out.append((p, {**items, "x-in-list": True}))
        elif any(k in spec for k in ("enum", "minimum", "exclusiveMinimum", "maximum")) or \
                spec.get("type") in ("integer", "number", "boolean"):
            out.append((p, spec))
    return out


LEAVES = _leaves(effective_schema(SCHEMA))


def _valid_config() -> dict:
    return {"sets": {"X": {"base": "II"}},
            "campaign": {"E": {"set": "X", "protocol": "finite_rate", "rates": [1e-3],
                               "N": 64, "strain_max": 0.02, "frame_interval": 0.01}}}


@st.composite
def out_of_range(draw):
    path, spec = draw(st.sampled_from(LEAVES))
    types = spec.get("type")
    types = types if isinstance(types, list) else [types]
    choices = []
    if "enum" in spec:
        choices.append(st.text(min_size=1, max_size=8).filter(lambda s: s not in spec["enum"]))
    if "minimum" in spec:
        m = spec["minimum"]
        choices.append(st.floats(m - 1e6, m, exclude_max=True, allow_nan=False).map(
            lambda v: int(math.floor(v)) if "integer" in types else v))
    if "exclusiveMinimum" in spec:
        m = spec["exclusiveMinimum"]
        choices.append(st.floats(m - 1e6, m, allow_nan=False))
    if "integer" in types and "number" not in types:
        choices.append(st.sampled_from([0.5, 2.25, -3.75]))
    if types and set(types) <= {"integer", "number", "null"}:
        choices.append(st.sampled_from(["abc", "1e-3x", True]))
    if "boolean" in types:
        choices.append(st.sampled_from(["yes", 1.5]))
    if not choices:
        choices.append(st.just({"not": "a scalar"}))
    value = draw(st.one_of(choices))
    return path, [value] if spec.get("x-in-list") else value


@settings(max_examples=200, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(case=out_of_range())
def test_values_outside_documented_ranges_are_refused_naming_the_key(case):
    path, value = case
    config = _valid_config()
    node = config
    for key in path[:-1]:
        node = node.setdefault(key, {})
        if not isinstance(node, dict):
            return  # a path through a list (none in this schema today)
    node[path[-1]] = value
    with pytest.raises((ConfigSchemaError, ConfigError)) as err:
        campaign_of(config)
    dotted = ".".join(path)
    assert dotted in str(err.value), (dotted, str(err.value))


def test_the_range_property_test_covers_the_schema():
    names = {".".join(p) for p, _ in LEAVES}
    for needle in ("campaign.E.N", "campaign.E.rates", "campaign.E.overrides.qs_tol",
                   "sets.X.qs_tol", "sets.X.relax", "campaign.E.overrides.relax",
                   "analysis.contacts", "limits.mem_mb", "campaign.E.store_every", "seeds",
                   "analysis.epsilon_scan"):
        assert needle in names, needle


def test_an_entrys_analysis_is_checked_as_the_global_one_and_keeps_its_settings():
    config = {"campaign": {"F0": {"protocol": "quasistatic", "N": 64, "strain_max": 0.02,
                                  "frame_interval": 0.01,
                                  "analysis": {"weak_as_sliding": "maybe"}}}}
    with pytest.raises(ConfigSchemaError, match=r"campaign\.F0\.analysis\.weak_as_sliding: "
                       "'maybe' is not of type 'boolean'"):
        campaign_of(config)
    # the entry's analysis gets no defaults that would hide the global settings
    config = {"campaign": {"II": {"protocol": "quasistatic", "N": 64, "strain_max": 0.02,
                                  "frame_interval": 0.01, "analysis": {"k": 3, "l": 3}}},
              "analysis": {"weak_as_sliding": True, "epsilon_scan": []}}
    validate_config(config, SCHEMA)
    assert config["campaign"]["II"]["analysis"] == {"k": 3, "l": 3}
    (variant,) = Campaign.from_config(config).entry("II").analyses
    assert variant.weak_as_sliding and (variant.k, variant.l) == (3, 3)
