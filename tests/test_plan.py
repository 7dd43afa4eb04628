"""jamflow plan: runs, frames, CPU hours and disk of a tiny config, against a hand count."""

from pathlib import Path

import pytest
import yaml

from jamflow.campaign import costs
from jamflow.campaign.config import Campaign, ConfigError
from jamflow.cli import main

REPO = Path(__file__).resolve().parents[1]
PREP = {"prep_max_iter": 1000, "prep_anneal_steps": 0}
TINY = {
    "seeds": [1, 2],
    "campaign": {
        "A": {"set": "I", "protocol": "finite_rate", "rates": [1.0e-2, 5.0e-3], "N": 64,
              "strain_max": 0.02, "frame_interval": 0.01, "store_every": 2,
              "overrides": PREP},
        "Q": {"set": "II", "protocol": "quasistatic", "N": 32, "seeds": [1],
              "strain_max": 0.003, "frame_interval": 0.001,
              "overrides": {**PREP, "qs_max_steps": 5000}},
    },
}


def test_costs_by_hand():
    table = {c.name: c for c in costs.campaign_costs(
        Campaign.from_config(TINY), atom_steps_per_second=1e6, relax_steps=2000,
        contacts_per_particle=1.5)}
    a, q = table["A"], table["Q"]
    # A: dt = 0.002; rate 1e-2 -> 500 steps per frame, 5e-3 -> 1000; 3 frames (2 intervals);
    # 2 seeds; plus one packing per seed of 1000 FIRE iterations
    assert (a.runs, a.frames_per_run, a.frames) == (4, 3, 12)
    atom_steps_a = 64 * (2 * 500 + 2 * 1000) * 2 + 2 * 64 * 1000
    assert a.cpu_hours == pytest.approx(atom_steps_a / 1e6 / 3600, rel=1e-12)
    # the slowest run: 64 atoms x 2000 steps on one rank
    assert a.wall_hours_per_run == pytest.approx(64 * 2000 / 1e6 / 3600, rel=1e-12)
    # store_every 2 keeps frames 0 and 2; frame 1 keeps one analysis row (one variant).
    # A lean frame at N = 64: 5 float64 + 2 int8 per particle = 42 bytes, ci cj uint8 +
    # sx sy int8 + 5 float64 per contact = 44 bytes, 1.5 * 64 = 96 contacts
    assert a.kept_per_run == 2
    frame = costs.FRAME_OVERHEAD_BYTES + 64 * 42 + 96 * 44
    assert costs.frame_bytes(64, 1.5) == frame
    run_bytes = costs.RUN_FILE_BYTES + 2 * frame + costs.THINNED_FRAME_BYTES + costs.ROW_BYTES
    packing = costs.RUN_FILE_BYTES + frame
    assert a.disk_bytes == pytest.approx(4 * run_bytes + 2 * packing, rel=1e-12)
    # jamflow's share: frames 0, 1, 2 of each run converted from dumps (frame 0 is written by
    # the run from the packing), all 3 analysed (frame 1 in the simulate job, where it is
    # thinned)
    convert = (costs.DUMP_BYTES_PER_PARTICLE * 64 + costs.DUMP_BYTES_PER_CONTACT * 96) \
        * costs.DUMP_SECONDS_PER_BYTE
    analyse = costs.ANALYSIS_SECONDS_PER_PARTICLE * 64
    assert a.frame_hours == pytest.approx(4 * (3 * convert + 3 * analyse) / 3600, rel=1e-12)
    # Q: 4 frames, 3 strain steps of min(2000, 5000) relaxation + 10 ramp + 1 dump steps
    assert (q.runs, q.frames, q.kept_per_run) == (1, 4, 4)
    assert q.cpu_hours == pytest.approx((32 * 3 * 2011 + 32 * 1000) / 1e6 / 3600, rel=1e-12)
    # a cap below the relaxation steps wins
    capped = costs.entry_cost(Campaign.from_config(TINY).entry("Q"), 1e6, relax_steps=1e7)
    assert capped.cpu_hours == pytest.approx((32 * 3 * 5011 + 32 * 1000) / 1e6 / 3600)


def test_old_layout_model_is_the_issue_figure():
    # the issue's 59 KB per frame at N = 256 and 3.8 MB at N = 16384 in the old layout
    assert costs.frame_bytes_v1(256, 1.6) == pytest.approx(59e3, rel=0.05)
    assert costs.frame_bytes_v1(16384, 1.65) == pytest.approx(3.8e6, rel=0.02)


def _write(tmp_path, config):
    path = tmp_path / "c.yaml"
    path.write_text(yaml.safe_dump(config))
    return path


def test_plan_command_prints_entries_and_total(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(REPO)
    path = _write(tmp_path, TINY)
    assert main(["plan", "--configfile", str(path), "--atom-steps-per-second", "1e6",
                 "--relax-steps", "2000", "--contacts-per-particle", "1.5"]) == 0
    out = capsys.readouterr().out
    lines = {ln.split()[0]: ln.split() for ln in out.splitlines() if ln.strip()}
    assert lines["A"][:7] == ["A", "finite_rate", "64", "4", "3", "2", "12"]
    assert lines["Q"][:7] == ["Q", "quasistatic", "32", "1", "4", "4", "4"]
    assert lines["total"][1:3] == ["5", "16"]  # runs, frames
    # the real configs plan too
    for cfg in ("config.yaml", "config/paper.yaml"):
        assert main(["plan", "--configfile", str(REPO / cfg)]) == 0
    assert "total" in capsys.readouterr().out


@pytest.mark.parametrize("change, message", [
    (lambda c: c["campaign"]["A"].update(rates=[-1.0]), "campaign.A.rates"),
    (lambda c: c["campaign"]["A"].update(store_evry=3), "store_evry"),
    (lambda c: c["campaign"]["A"].update(store_every=0), "campaign.A.store_every"),
    (lambda c: c["campaign"]["Q"].update(set="XI"), "campaign.Q.set"),
])
def test_plan_bad_config_names_the_key(tmp_path, capsys, monkeypatch, change, message):
    monkeypatch.chdir(REPO)
    config = yaml.safe_load(yaml.safe_dump(TINY))
    change(config)
    assert main(["plan", "--configfile", str(_write(tmp_path, config))]) == 1
    err = capsys.readouterr().err
    assert err.startswith("jamflow plan: error:") and message in err


def test_store_every_validated_without_schema():
    bad = yaml.safe_load(yaml.safe_dump(TINY))
    bad["campaign"]["A"]["store_every"] = 1.5
    with pytest.raises(ConfigError, match="campaign.A.store_every"):
        Campaign.from_config(bad)
    assert Campaign.from_config(TINY).entry("Q").store_every == 1


def test_pseudo_frictional_analyses_cost_their_linear_programs():
    config = {"campaign": {"P": {"set": "F0", "protocol": "quasistatic", "N": 32,
                                 "seeds": [1], "strain_max": 0.002, "frame_interval": 0.001,
                                 "overrides": PREP}}}
    entry = Campaign.from_config(config).entry("P")
    pseudo = [a for a in entry.analyses if a.pseudo_mu is not None]
    assert len(pseudo) == 2 and len(entry.analyses) == 3  # mu = inf and 1, and the standard one
    c = costs.entry_cost(entry, 1e6, 2000, 1.5)
    convert = (costs.DUMP_BYTES_PER_PARTICLE * 32 + costs.DUMP_BYTES_PER_CONTACT * 48) \
        * costs.DUMP_SECONDS_PER_BYTE
    analyse = 32 * (costs.ANALYSIS_SECONDS_PER_PARTICLE + 2 * costs.PSEUDO_SECONDS_PER_PARTICLE)
    assert c.frame_hours == pytest.approx((3 * convert + 3 * analyse) / 3600, rel=1e-12)


def test_dt_converged_entry_and_the_cost_both_ways(tmp_path, monkeypatch, capsys):
    from jamflow import params

    monkeypatch.setitem(params.CONVERGED_DT, "I", 0.01)
    config = yaml.safe_load(yaml.safe_dump(TINY))
    config["campaign"]["A"]["dt"] = "converged"
    config["campaign"]["B"] = {**TINY["campaign"]["A"], "store_every": 1}
    campaign = Campaign.from_config(config)
    a, b = campaign.entry("A"), campaign.entry("B")
    assert a.parameters["dt"] == 0.01 and a.dt_option == "converged"
    assert b.parameters["dt"] == 0.002 and b.dt_option == "table"
    assert costs.alternative_dt(a) == ("table", 0.002)
    assert costs.alternative_dt(b) == ("converged", 0.01)
    # steps scale as 1/dt (rate 1e-2: 100 steps a frame at 0.01, 500 at 0.002); the packing
    # (1000 FIRE iterations per seed) does not
    ca, cb = (costs.entry_cost(e, 1e6) for e in (a, b))
    packing = 2 * 64 * 1000 / 1e6 / 3600
    assert (cb.cpu_hours - packing) == pytest.approx(5 * (ca.cpu_hours - packing), rel=1e-12)
    assert costs.entry_cost(costs.at_dt(a, 0.002), 1e6).cpu_hours == pytest.approx(cb.cpu_hours)
    note = costs.entry_notes(a, ca, 1e6)
    assert note.startswith("A: dt 0.01 (converged)") and "at dt: table (0.002)" in note
    # jamflow plan prints both
    monkeypatch.chdir(REPO)
    assert main(["plan", "--configfile", str(_write(tmp_path, config)),
                 "--atom-steps-per-second", "1e6"]) == 0
    out = capsys.readouterr().out
    assert "B: dt 0.002 (table)" in out and "at dt: converged (0.01)" in out


@pytest.mark.parametrize("change, message", [
    (lambda e: e.update(dt="converged", overrides={**PREP, "mu": 0.5}), "no timestep study"),
    (lambda e: e.update(dt="converged", protocol="quasistatic", rates=[]), "finite-rate"),
    (lambda e: e.update(dt=0.01, overrides={**PREP, "dt": 0.005}), "not both"),
    (lambda e: e.update(dt=1.0), "stability bound"),
    (lambda e: e.update(dt="fast"), "'fast'"),
])
def test_bad_dt_option_names_the_key(monkeypatch, change, message):
    from jamflow import params

    monkeypatch.setitem(params.CONVERGED_DT, "I", 0.01)
    config = yaml.safe_load(yaml.safe_dump(TINY))
    change(config["campaign"]["A"])
    with pytest.raises(ConfigError, match=f"campaign.A.dt.*{message}"):
        Campaign.from_config(config)


def test_each_run_is_priced_at_its_damping(monkeypatch):
    config = yaml.safe_load(yaml.safe_dump(TINY))
    config["campaign"]["N"] = {**TINY["campaign"]["A"],
                               "overrides": {**PREP, "damping": "absolute",
                                             "rot_damping": "absolute"}}
    campaign = Campaign.from_config(config)
    monkeypatch.setenv("JAMFLOW_DAMPING_PLUGIN", "0")  # no plugin: the variables' speed
    assert costs.damping_implementation(campaign.entry("A")) == "variables"
    monkeypatch.setenv("JAMFLOW_DAMPING_PLUGIN", "1")
    assert costs.damping_implementation(campaign.entry("A"), plugin=True) == "plugin"
    assert costs.damping_implementation(campaign.entry("N")) == "native"
    assert costs.damping_implementation(campaign.entry("Q")) == "native"
    speed = costs.DAMPING_SPEEDS["native"][0]
    by_hand = costs.entry_cost(campaign.entry("N"), speed)
    assert costs.entry_cost(campaign.entry("N")).cpu_hours == pytest.approx(by_hand.cpu_hours)
    # the speeds are the pair style's times the measured loop fractions
    for key, (value, _) in costs.DAMPING_SPEEDS.items():
        assert value == pytest.approx(costs.PAIR_ATOM_STEPS_PER_SECOND
                                      * costs.LOOP_FRACTIONS[key])
