"""Analysis variants of a campaign: the rattler rule per protocol names the analysis directory."""

from pathlib import Path

import pytest
import yaml

from jamflow.campaign.config import Campaign, ConfigError

ROOT = Path(__file__).resolve().parents[1]


def campaign(**analysis):
    config = yaml.safe_load((ROOT / "config/test.yaml").read_text())
    config["analysis"].update(analysis)
    return Campaign.from_config(config)


def test_rattler_rule_defaults_per_protocol_and_names_the_directory():
    c = campaign()
    for name, rule in (("I", "one_contact"), ("III", "one_contact"), ("II", "angle"),
                       ("IV", "angle"), ("F0", "angle")):
        for a in c.entry(name).analyses:
            if a.pseudo_mu is not None:  # the pseudo-frictional mode has its own rattler rule
                continue
            assert a.rattler_rule == rule
            assert a.key.endswith(f"_rattlers~{rule}")
            assert f"--rattler-rule {rule}" in a.cli_args()
    # a different rule is a different analysis directory, the runs stay the same
    forced = campaign(rattler_rule="angle")
    assert forced.run_files() == c.run_files()
    keys = {a.key for a in c.entry("I").analyses}
    forced_keys = {a.key for a in forced.entry("I").analyses}
    assert keys.isdisjoint(forced_keys)
    assert {a.key for a in forced.entry("II").analyses} == {a.key for a in c.entry("II").analyses}


def test_bad_rattler_rule_names_the_key():
    with pytest.raises(ConfigError, match="rattler_rule"):
        campaign(rattler_rule="both")


def test_resource_needs_follow_the_rules_and_limits_refuse_naming_the_entry():
    from jamflow.campaign.resources import check_resources, resource_needs, simulate_mem_mb

    c = campaign()
    needs = {(r["entry"], r["rule"]): r for r in resource_needs(c)}
    # N = 32 everywhere in the test config: 500 + N // 10 MB per LAMMPS job, 10 min minimum
    assert needs[("I", "simulate")]["mem_mb"] == simulate_mem_mb(c.entry("I")) == 503
    assert needs[("I", "simulate")]["runtime"] == 10
    # the pseudo-frictional analyses of F0 ask for 480 min
    assert needs[("F0", "analyze")]["runtime"] == 480
    assert check_resources(c, mem_mb=2000, runtime=480)
    with pytest.raises(ConfigError, match=r"campaign\.I\.N: 32 disks need 1000 MB per prepare"):
        check_resources(c, mem_mb=999, runtime=None)
    with pytest.raises(ConfigError, match=r"campaign\.I: a prepare job needs 10 min"):
        check_resources(c, mem_mb=None, runtime=9)
