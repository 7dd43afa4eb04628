"""Binning per-frame rows across seeds, checked against hand computation."""

import numpy as np
import pandas as pd
import pytest

from jamflow.aggregate import LONG_COLUMNS, aggregate, bin_frames
from jamflow.cli import main


def frames_table():
    rows = []
    for rate in (1e-4, 1e-3):
        for seed in (1, 2):
            for q, zmu in enumerate([2.91, 2.95, 3.02, 3.08, 3.15]):
                rows.append(dict(set="I", protocol="finite_rate", rate=rate, mu=1.0, N=64,
                                 epsilon=1e-12, seed=seed, frame=q, strain=0.01 * q,
                                 Z_mu=zmu + 0.001 * seed, P_inf=float(zmu > 3) * seed / 2))
    return pd.DataFrame(rows)


def test_bin_means_sems_counts_by_hand():
    agg = bin_frames(frames_table(), "Z_mu", 0.1)
    assert list(agg.columns) == LONG_COLUMNS
    sel = agg[(agg.rate == 1e-4) & (agg.quantity == "P_inf")]
    # Z_mu bins of width 0.1: [2.9,3.0) has 2 frames x 2 seeds, [3.0,3.1) 2x2, [3.1,3.2) 1x2
    assert sel.bin_lo.round(6).tolist() == [2.9, 3.0, 3.1]
    assert sel["count"].tolist() == [4, 4, 2]
    assert sel.n_seeds.tolist() == [2, 2, 2]
    # P_inf = 0 below 3; above, seed 1 gives 0.5 and seed 2 gives 1.0
    np.testing.assert_allclose(sel["mean"], [0.0, 0.75, 0.75])
    vals = np.array([0.5, 0.5, 1.0, 1.0])
    assert sel["sem"].iloc[1] == pytest.approx(vals.std(ddof=1) / 2)


def test_bad_binning_named():
    with pytest.raises(KeyError, match="Z_foo"):
        bin_frames(frames_table(), "Z_foo", 0.1)
    with pytest.raises(ValueError, match="bin width"):
        bin_frames(frames_table(), "Z_mu", 0.0)


def test_aggregate_command_round_trip(tmp_path):
    t = frames_table()
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    t[t.seed == 1].to_csv(a, index=False)
    t[t.seed == 2].to_csv(b, index=False)
    out = tmp_path / "agg.csv"
    assert main(["aggregate", str(a), str(b), "--bin", "Z_mu=0.1", "--bin", "strain=0.02",
                 "--out", str(out)]) == 0
    agg = pd.read_csv(out)
    ref = aggregate(t, {"Z_mu": 0.1, "strain": 0.02})
    assert len(agg) == len(ref)
    assert set(agg["by"]) == {"Z_mu", "strain"}
    assert main(["aggregate", str(a), "--bin", "Z_mu", "--out", str(out)]) == 1
