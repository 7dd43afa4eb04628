"""Issue 29, one place per extension (``docs/development/extending.md``).

* An analysis setting is declared once (:data:`jamflow.analysis.options.OPTIONS`); the CLI, the
  schema, a campaign's folder names and command lines and the figures' options are made from
  it, and the names made are today's (``tests/data/analysis_variants.json``, written by the
  code before the table).
* A :class:`~jamflow.analysis.frame.FrameAnalysis` subclass named in a config reaches
  ``jamflow analyze``'s table, the campaign's command line and the aggregate.
* A new setting and a new per-frame quantity, added as the Developing page says in a copy of
  the repository: the setting touches ``analysis/options.py`` and ``analysis/frame.py`` and
  reaches the CLI, the schema, the folder names, the command lines and the figures' options;
  the quantity touches ``analysis/frame.py``, the plain reference of the frame tests
  (``tests/reference_frame.py``) and its line in ``docs/guide/frame-table.md``, and reaches
  ``jamflow analyze``'s table.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from jamflow.analysis.options import FRAME_OPTIONS, OPTIONS, parse_analysis_options
from jamflow.analysis.run import row_key_settings, run_analysis
from jamflow.campaign.config import Campaign, ConfigError
from jamflow.campaign.schema import (
    ConfigSchemaError,
    effective_schema,
    load_schema,
    load_yaml,
    validate_config,
)
from jamflow.cli import build_parser, main
from jamflow.io.network import Box
from jamflow.io.runfile import FrameData, RunWriter, open_run

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
CONFIGS = ["config.yaml"] + sorted(f"config/{p.name}" for p in (ROOT / "config").glob("*.yaml"))


def campaign_of(path: str | Path, **analysis) -> Campaign:
    config = load_yaml(ROOT / path)
    config.setdefault("analysis", {}).update(analysis)
    validate_config(config, SCHEMA)
    return Campaign.from_config(config)


def variants(campaign: Campaign) -> dict:
    return {name: [[a.key, a.cli_args()] for a in e.analyses] + [campaign.storage_args(name)]
            for name, e in campaign.entries.items()}


def test_folder_names_and_command_lines_are_todays():
    want = json.loads((ROOT / "tests" / "data" / "analysis_variants.json").read_text())
    assert sorted(want) == CONFIGS
    for path in CONFIGS:
        assert variants(campaign_of(path)) == want[path], path


def test_every_setting_reaches_the_cli_the_schema_and_the_figures():
    analyze = build_parser().parse_args(["analyze", "run.h5", "--out", "x.csv"])
    for option in OPTIONS:
        assert hasattr(analyze, option.name), option.name
    schema = effective_schema(load_schema(SCHEMA))
    glob = schema["properties"]["analysis"]["properties"]
    entry = schema["properties"]["campaign"]["additionalProperties"]["properties"]["analysis"]
    for option in OPTIONS:
        if option.schema is not None:
            assert glob[option.name] == option.schema
            assert entry["properties"][option.name] == option.schema
    packing = build_parser().parse_args(["figures", "packing", "--run", "r.h5", "--out", "o"])
    assert all(hasattr(packing, o.name) for o in FRAME_OPTIONS)
    # the command line of every variant reads back as its settings
    for a in campaign_of("config.yaml").entry("IV").analyses:
        kw = parse_analysis_options(a.cli_args())
        for name in ("epsilon", "contacts", "k", "l", "rattler_rule", "weak_as_sliding"):
            assert kw[name] == getattr(a, name), name


def tiny_run(path: Path) -> Path:
    """Three disks in a row, two contacts (tests/test_runfile.py), three frames."""
    n = 3
    with RunWriter.create(path, {"protocol": "finite_rate", "rate": 1e-3, "set": "T", "seed": 1,
                                 "params": {"mu": 1.0, "N": n}, "status": "complete"}) as w:
        for k in range(3):
            arrays = {
                "id": np.arange(1, n + 1), "type": np.ones(n, int), "radius": np.full(n, 0.5),
                "mass": np.full(n, np.pi / 4),
                "pos": np.array([[1.0, 1.0], [1.9, 1.0], [2.8, 1.0]]),
                "image": np.zeros((n, 2), int), "vel": np.zeros((n, 2)), "omega": np.zeros(n),
                "force": np.zeros((n, 2)), "torque": np.zeros(n),
                "ci": np.array([0, 2]), "cj": np.array([1, 0]),
                "fn": np.array([0.2 * (k + 1), 0.01]), "ft": np.zeros((2, 2)),
                "branch": np.array([[0.9, 0.0], [0.9, 0.0]]),
                "shift": np.array([[0, 0], [1, 0]]),
            }
            w.append(FrameData(index=k, strain=0.01 * k, step=100 * k,
                               box=Box(3.7, 5.0, 0.1 * k), arrays=arrays,
                               meta={"relax_steps": 1, "converged": True}))
        w.set_attrs(status="complete")
    return path


SUBCLASS = '''
from jamflow.analysis.frame import FrameAnalysis


class WithStrong(FrameAnalysis):
    """Adds n_strong: the contacts with f_n > 0.3."""

    def single_frame(self, meta, network):
        row = super().single_frame(meta, network)
        row["n_strong"] = int((network.fn > 0.3).sum())
        return row


class NotOne:
    pass
'''


@pytest.fixture
def subclass_module(tmp_path, monkeypatch):
    (tmp_path / "jamflow_test_ana.py").write_text(SUBCLASS)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "jamflow_test_ana"
    sys.modules.pop("jamflow_test_ana", None)


def test_a_frame_analysis_named_in_the_config_reaches_the_tables(tmp_path, subclass_module):
    from jamflow.campaign.aggregate import aggregate

    run = tiny_run(tmp_path / "run.h5")
    csv = tmp_path / "frames.csv"
    name = f"{subclass_module}:WithStrong"
    assert main(["analyze", str(run), "--out", str(csv), "--frame-analysis", name,
                 "--no-progress"]) == 0
    table = pd.read_csv(csv)
    assert table["n_strong"].tolist() == [0, 1, 1]
    plain = tmp_path / "plain.csv"
    assert main(["analyze", str(run), "--out", str(plain), "--no-progress"]) == 0
    pd.testing.assert_frame_equal(table.drop(columns="n_strong"), pd.read_csv(plain))
    binned = aggregate(table, {"strain": 0.01})
    assert "n_strong" in set(binned["quantity"])

    # named in a config: the standard variants' command lines and folders carry it
    campaign = campaign_of("config.yaml", frame_analysis=name)
    plain_names = campaign_of("config.yaml")
    for entry, e in campaign.entries.items():
        for a, b in zip(e.analyses, plain_names.entry(entry).analyses, strict=True):
            if a.pseudo_mu is None:
                assert a.cli_args() == f"{b.cli_args()} --frame-analysis {name}"
                assert a.key == f"{b.key}_frame~{subclass_module}.WithStrong"
                assert parse_analysis_options(a.cli_args())["frame_analysis"] == name
            else:  # the pseudo-frictional analysis has its own
                assert a == b
    for bad, why in ((f"{subclass_module}:NotOne", "not a subclass"),
                     ("no_such_module_xyz:A", "cannot import"),
                     (f"{subclass_module}:Missing", "has no 'Missing'"),
                     ("WithStrong", "not of the form")):
        with pytest.raises(ConfigError, match=rf"analysis\.frame_analysis: .*{why}"):
            campaign_of("config.yaml", frame_analysis=bad)


# The additions of the Developing page (docs/development/extending.md), as a reviewer would
# make them: one setting (strong_force) in analysis/options.py and AnalysisParams, one
# per-frame quantity (n_strong) in analysis/frame.py's ROW_COLUMNS and row, in the reference
# row of tests/reference_frame.py and in docs/guide/frame-table.md.
EDITS = {
    "src/jamflow/analysis/options.py": [(
        "\n)\n\nOPTION = {o.name: o for o in OPTIONS}",
        '''
    AnalysisOption(
        "strong_force", "--strong-force",
        dict(type=float, default=None, help="f_n above which a contact is strong"),
        schema={"description": "f_n above which a contact is strong (n_strong).",
                "type": "number", "exclusiveMinimum": 0, "default": 0.3}),
)

OPTION = {o.name: o for o in OPTIONS}''')],
    "src/jamflow/analysis/frame.py": [
        ("    shear_rate: float = 0.0\n", "    shear_rate: float = 0.0\n"
         "    strong_force: float = 0.3\n"),
        ('    "finite_force_fraction"\n).split()',
         '    "finite_force_fraction n_strong"\n).split()'),
        ("        finite_force_fraction=n_finite / n_kf if n_kf else math.nan,\n",
         "        finite_force_fraction=n_finite / n_kf if n_kf else math.nan,\n"
         "        n_strong=int((network.fn > params.strong_force).sum()),\n"),
    ],
    "tests/reference_frame.py": [
        ("        finite_force_fraction=(kf >= 1e-7).mean() if kf.size else math.nan,\n",
         "        finite_force_fraction=(kf >= 1e-7).mean() if kf.size else math.nan,\n"
         "        n_strong=int((net.fn > 0.3).sum()),\n")],
    "docs/guide/frame-table.md": [
        ("Ratios over an empty set", "`n_strong` counts the contacts with f_n > strong_force "
         "(0.3).\nRatios over an empty set")],
}

CHECK = '''
import json, sys
import pandas as pd
from jamflow.cli import build_parser, main
from jamflow.campaign.config import Campaign
from jamflow.campaign.schema import ConfigSchemaError, load_yaml, validate_config

run, out, schema, config_path = sys.argv[1:]
from jamflow.analysis import ROW_COLUMNS, AnalysisParams, analyze_frame
from jamflow.analysis.synthetic import overlap_network
import reference_frame

net = overlap_network(300, 4.5, tangential_ratio=0.5, rng=3)
row = analyze_frame(net, AnalysisParams(mu=1.0)).row
want, _ = reference_frame.analyze(net, 1.0, 1e-12)
assert set(row) == set(want) == set(ROW_COLUMNS), set(row) ^ set(want)
result = {"reference": [row["n_strong"], want["n_strong"]]}
from jamflow.analysis.run import run_analysis
from jamflow.io.runfile import open_run

with open_run(run) as r:
    attrs = dict(r.attrs)
# a thinned frame's row key: at the new setting's default as before it, set a new one
result["row_keys"] = [run_analysis(attrs)[2], run_analysis(attrs, strong_force=0.1)[2]]
for args, name in (([], "default"), (["--strong-force", "0.1"], "set")):
    assert main(["analyze", run, "--out", f"{out}/{name}.csv", "--no-progress", *args]) == 0
    result[name] = pd.read_csv(f"{out}/{name}.csv")["n_strong"].tolist()
keys = {}
for value in (None, 0.1):
    config = load_yaml(config_path)
    if value is not None:
        config["analysis"]["strong_force"] = value
    validate_config(config, schema)
    keys[str(value)] = [[a.key, a.cli_args()] for a in Campaign.from_config(config).entry(
        "IV").analyses]
result["keys"] = keys
config = load_yaml(config_path)
config["analysis"]["strong_force"] = "big"
try:
    validate_config(config, schema)
except ConfigSchemaError as exc:
    result["schema_error"] = str(exc)
packing = build_parser().parse_args(["figures", "packing", "--run", "r.h5", "--out", "o",
                                     "--strong-force", "0.2"])
result["packing"] = packing.strong_force
print(json.dumps(result))
'''


def test_a_new_setting_and_quantity_touch_the_files_the_page_names(tmp_path):
    copy = tmp_path / "repo"
    # __pycache__ comes along: numba's caches of the unchanged modules stay valid
    shutil.copytree(ROOT / "src" / "jamflow", copy / "src" / "jamflow")
    for rel in ("tests/reference_frame.py", "docs/guide/frame-table.md"):
        (copy / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(ROOT / rel, copy / rel)
    for rel, edits in EDITS.items():
        path = copy / rel
        text = path.read_text()
        for old, new in edits:
            assert text.count(old) == 1, (rel, old)
            text = text.replace(old, new)
        path.write_text(text)
    changed = {str(p.relative_to(copy)) for p in copy.rglob("*")
               if p.is_file() and "__pycache__" not in p.parts
               and p.read_bytes() != (ROOT / p.relative_to(copy)).read_bytes()}
    assert changed == set(EDITS)

    run = tiny_run(tmp_path / "run.h5")
    out = subprocess.run(
        [sys.executable, "-c", CHECK, str(run), str(tmp_path), str(SCHEMA),
         str(ROOT / "config.yaml")],
        capture_output=True, text=True, cwd=tmp_path,
        env={"PYTHONPATH": f"{copy / 'src'}:{copy / 'tests'}", "PATH": "/usr/bin:/bin"})
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout.splitlines()[-1])
    assert got["default"] == [0, 1, 1] and got["set"] == [1, 1, 1]
    assert got["reference"][0] == got["reference"][1] > 0
    with open_run(run) as r:
        analysis, _, before = run_analysis(dict(r.attrs))
    assert row_key_settings(analysis.params) == analysis.params.as_dict()  # today's keys
    assert got["row_keys"][0] == before != got["row_keys"][1]
    assert json.loads(got["row_keys"][1])["strong_force"] == 0.1
    todays = json.loads((ROOT / "tests" / "data" / "analysis_variants.json").read_text())
    assert got["keys"]["None"] == todays["config.yaml"]["IV"][:-1]  # at its default: as today
    for (key, args), (key0, args0) in zip(got["keys"]["0.1"], got["keys"]["None"], strict=True):
        assert key == f"{key0}_strong_force~0.1" and args == f"{args0} --strong-force 0.1"
    assert "analysis.strong_force" in got["schema_error"]
    assert got["packing"] == 0.2


def test_the_schema_names_a_bad_setting():
    with pytest.raises(ConfigSchemaError, match=r"analysis\.frame_analysis"):
        config = load_yaml(ROOT / "config.yaml")
        config["analysis"]["frame_analysis"] = 3
        validate_config(config, SCHEMA)
