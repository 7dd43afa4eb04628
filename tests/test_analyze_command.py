"""`jamflow analyze RUN.h5`: the table equals the rigidity core applied frame by frame."""

from __future__ import annotations

import importlib.util

import pandas as pd
import pytest

from jamflow.analysis import AnalysisParams, analyze_frame
from jamflow.cli import main
from jamflow.io.runfile import load_frame, open_run
from jamflow.simulate import run_simulation


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "run.h5"
    run_simulation("I", seed=2, protocol="finite_rate", rate=5e-3, strain_max=0.03,
                   frame_interval=0.01, N=32, out=out, progress=False)
    return out


def test_table_matches_frame_by_frame_analysis(small_run, tmp_path):
    csv = tmp_path / "frames.csv"
    assert main(["analyze", str(small_run), "--out", str(csv), "--epsilon", "1e-6",
                 "--label", "campaign=test", "--no-progress"]) == 0
    table = pd.read_csv(csv)
    with open_run(small_run) as run:
        assert len(table) == len(run) == 4
        strains = run.strains
    assert table["strain"].tolist() == pytest.approx(list(strains))
    assert set(table["campaign"]) == {"test"}
    assert (table["set"] == "I").all() and (table["protocol"] == "finite_rate").all()
    assert (table["rate"] == 5e-3).all() and (table["seed"] == 2).all()
    # a finite-rate run: the SI's one-contact rattler rule, kinetic stress relative to the flow
    params = AnalysisParams(mu=1.0, epsilon=1e-6, rattler_rule="one_contact", shear_rate=5e-3)
    for k in range(4):
        net = load_frame(small_run, k)
        assert net.positions[:, 1].min() >= -0.1  # the box starts at ylo = 0
        row = analyze_frame(net, params).row
        for key in ("Z", "Z_NR", "Z_mu", "n_redundant", "P_inf", "pressure"):
            assert table.loc[k, key] == pytest.approx(row[key], nan_ok=True), key


def test_bad_requests_are_named(small_run, tmp_path):
    assert main(["analyze", str(tmp_path / "missing.h5"), "--out", str(tmp_path / "x.csv")]) == 1
    assert main(["analyze", str(small_run), "--out", str(tmp_path / "x.csv"),
                 "--label", "novalue"]) == 1
    if importlib.util.find_spec("pyarrow") is None:
        assert main(["analyze", str(small_run), "--out", str(tmp_path / "x.parquet"),
                     "--no-progress"]) == 1
        assert not (tmp_path / "x.parquet").exists()
