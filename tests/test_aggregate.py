"""Binning per-frame rows across seeds, checked against hand computation."""

import numpy as np
import pandas as pd
import pytest

from jamflow.campaign.aggregate import LONG_COLUMNS, aggregate, bin_frames, left_out_table
from jamflow.cli import main


def frames_table():
    """Sheared finite-rate frames (strain > 0: frame 0 is tested on its own below)."""
    rows = []
    for rate in (1e-4, 1e-3):
        for seed in (1, 2):
            for q, zmu in enumerate([2.91, 2.95, 3.02, 3.08, 3.15]):
                rows.append(dict(set="I", protocol="finite_rate", rate=rate, mu=1.0, N=64,
                                 epsilon=1e-12, seed=seed, frame=q, strain=0.01 * (q + 1),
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
    # The error is over seeds, not frames: the seed means 0.5 and 1.0 give
    # std = 0.5 / sqrt(2) (ddof 1) and sem = std / sqrt(2 seeds) = 0.25.
    assert sel["sem"].iloc[1] == pytest.approx(0.25)
    assert sel["sem"].iloc[0] == 0.0  # both seeds give 0 below Z_mu = 3
    assert (sel[["n_nan", "n_by_nan", "n_unbalanced"]] == 0).all().all()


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


def test_undefined_values_are_left_out_of_bins():
    t = frames_table()
    t["floppy_per_particle"] = np.where(t["Z_mu"] < 3, np.nan, 0.25)
    agg = bin_frames(t, "Z_mu", 0.1)
    sel = agg[(agg.quantity == "floppy_per_particle") & (agg.rate == 1e-4)]
    # the bin below Z_mu = 3 holds only NaN: no row; the others average the defined values
    assert sel.bin_lo.round(6).tolist() == [3.0, 3.1]
    np.testing.assert_allclose(sel["mean"], 0.25)
    assert (sel["n_nan"] == 0).all()


def test_nan_quantities_are_counted_and_nan_bins_never_filled():
    t = frames_table()
    t["floppy_per_particle"] = 0.25
    # seed 2's frame 2 (Z_mu 3.022) has an undefined ratio; frame 0 of seed 1 an undefined Z_mu
    t.loc[(t.seed == 2) & (t.frame == 2), "floppy_per_particle"] = np.nan
    t.loc[(t.seed == 1) & (t.frame == 0), "Z_mu"] = np.nan
    agg = bin_frames(t, "Z_mu", 0.1)
    sel = agg[(agg.quantity == "floppy_per_particle") & (agg.rate == 1e-4)]
    assert sel.bin_lo.round(6).tolist() == [2.9, 3.0, 3.1]  # no bin at 0 or below
    # [2.9, 3.0): seed 1's frame 0 is in no bin, so 3 frames; [3.0, 3.1): one NaN of 4 frames
    assert sel["count"].tolist() == [3, 3, 2]
    assert sel["n_nan"].tolist() == [0, 1, 0]
    assert (sel["n_by_nan"] == 1).all()  # one frame of each rate's group has Z_mu = NaN
    np.testing.assert_allclose(sel["mean"], 0.25)
    # binned by strain, the frame with NaN Z_mu is binned normally
    by_strain = bin_frames(t, "strain", 0.01)
    sel = by_strain[(by_strain.quantity == "Z_mu") & (by_strain.rate == 1e-4)]
    assert sel.loc[np.isclose(sel.bin_lo, 0.01), ["count", "n_nan"]].values.tolist() == [[1, 1]]
    assert (sel["n_by_nan"] == 0).all()


def test_finite_rate_frame_0_lies_in_no_Z_bin_but_in_the_strain_bins():
    # SI section IV bins P_inf by Z_mu over strained samples: a finite-rate run's frame 0 (the
    # prepared packing) is counted, not binned; quasi-static frame 0 (a relaxed state) is binned
    t = frames_table()
    zero = t[t.frame == 0].assign(frame=-1, strain=0.0, Z_mu=3.55, P_inf=0.77)
    qs = zero.assign(protocol="quasistatic", rate=0.0, set="II")
    t = pd.concat([t, zero, qs], ignore_index=True)
    agg = bin_frames(t, "Z_mu", 0.1)
    fr = agg[(agg.protocol == "finite_rate") & (agg.quantity == "P_inf")]
    assert not np.isclose(fr.bin_lo, 3.5).any()  # frame 0's Z_mu bin is not drawn
    assert (fr["n_unsheared"] == 2).all()  # one frame 0 per seed, in each rate's group
    assert fr[fr.rate == 1e-4]["count"].sum() == 10  # the sheared frames only
    q = agg[(agg.protocol == "quasistatic") & (agg.quantity == "P_inf")]
    assert np.isclose(q.bin_lo, 3.5).any() and (q["n_unsheared"] == 0).all()
    by_strain = bin_frames(t, "strain", 0.01)
    s0 = by_strain[(by_strain.protocol == "finite_rate") & (by_strain.quantity == "P_inf")
                   & np.isclose(by_strain.bin_lo, 0.0)]
    assert s0["count"].tolist() == [2, 2] and (by_strain["n_unsheared"] == 0).all()
    left = left_out_table(t, ["Z_mu", "strain"])
    fr_left = left[(left.protocol == "finite_rate")]
    assert fr_left.loc[fr_left.by == "Z_mu", "n_unsheared"].tolist() == [2, 2]
    assert fr_left.loc[fr_left.by == "strain", "n_unsheared"].tolist() == [0, 0]


def random_table(seed=3, n_seeds=4):
    rng = np.random.default_rng(seed)
    rows = []
    for s in range(1, n_seeds + 1):
        for q in range(30):
            rows.append(dict(set="II", protocol="quasistatic", rate=0.0, mu=1.0, N=64,
                             epsilon=1e-12, seed=s, frame=q, strain=0.01 * q,
                             Z_mu=2.5 + rng.random() * 1.2 + 0.1 * (s == 1),
                             P_inf=rng.random(), force_balanced=bool(rng.random() > 0.2)))
    return pd.DataFrame(rows)


def test_sem_over_seeds_matches_a_loop():
    t = random_table()
    t = t[~((t.seed == 4) & (t.Z_mu > 3.3))]  # some bins end up with fewer seeds
    agg = bin_frames(t, "Z_mu", 0.2, include_unbalanced=True)
    sel = agg[agg.quantity == "P_inf"]
    b = np.floor(t.Z_mu / 0.2 + 1e-9).astype(int)
    assert sorted(sel.bin_lo.round(9)) == sorted({round(x * 0.2, 9) for x in b})
    for _, row in sel.iterrows():
        inbin = t[b == round(row.bin_lo / 0.2)]
        seed_means = [g.P_inf.mean() for _, g in inbin.groupby("seed")]
        assert row["count"] == len(inbin) and row["n_seeds"] == len(seed_means)
        assert row["mean"] == pytest.approx(inbin.P_inf.mean())
        if len(seed_means) > 1:
            want = np.std(seed_means, ddof=1) / np.sqrt(len(seed_means))
            assert row["sem"] == pytest.approx(want)
        else:
            assert np.isnan(row["sem"])
    assert (sel["n_seeds"] < 4).any()


def test_single_seed_bins_have_no_error_bar():
    t = frames_table()
    t = t[t.seed == 1]
    agg = bin_frames(t, "Z_mu", 0.1)
    sel = agg[agg.quantity == "P_inf"]
    assert (sel["n_seeds"] == 1).all() and sel["sem"].isna().all()
    assert sel["count"].max() == 2  # two frames, but one seed: still no bar


def test_unbalanced_quasistatic_frames_are_left_out_and_counted():
    t = random_table()
    fr = frames_table().assign(force_balanced=False)  # finite rate: never filtered
    both = pd.concat([t, fr], ignore_index=True)
    flagged = (both.protocol == "quasistatic") & (both.force_balanced == False)  # noqa: E712
    agg = bin_frames(both, "Z_mu", 0.2)
    kept = bin_frames(both[~flagged].drop(columns="force_balanced"), "Z_mu", 0.2)
    cols = ["set", "rate", "bin_lo", "quantity", "mean", "sem", "count", "n_seeds"]
    pd.testing.assert_frame_equal(agg[cols], kept[cols])
    qs = agg[agg.protocol == "quasistatic"]
    assert (qs["n_unbalanced"] == int(flagged.sum())).all() and flagged.sum() > 0
    assert (agg.loc[agg.protocol == "finite_rate", "n_unbalanced"] == 0).all()
    # read back from CSV the flag is text; the result is the same
    text = both.assign(force_balanced=both.force_balanced.map({True: "True", False: "False"}))
    pd.testing.assert_frame_equal(bin_frames(text, "Z_mu", 0.2)[cols], agg[cols])
    # --include-unbalanced keeps them
    allq = bin_frames(both, "Z_mu", 0.2, include_unbalanced=True)
    assert allq.loc[allq.protocol == "quasistatic", "count"].sum() > qs["count"].sum()
    assert (allq["n_unbalanced"] == 0).all()
    # a table without the column is not filtered
    pd.testing.assert_frame_equal(
        bin_frames(both.drop(columns="force_balanced"), "Z_mu", 0.2)[cols], allq[cols])
    left = left_out_table(both, ["Z_mu"])
    assert left.loc[left.protocol == "quasistatic", "n_unbalanced"].tolist() == [flagged.sum()]
    with pytest.raises(ValueError, match="force_balanced.*maybe"):
        bin_frames(both.assign(force_balanced="maybe"), "Z_mu", 0.2)


def test_analysis_modes_never_mix():
    t = random_table(n_seeds=2)
    pseudo_inf = t.assign(analysis_mode="pseudo_frictional", pseudo_mu=np.inf, P_inf=7.0)
    pseudo_1 = t.assign(analysis_mode="pseudo_frictional", pseudo_mu=1.0, P_inf=9.0)
    std = t.assign(analysis_mode="", pseudo_mu=np.nan)  # empty mode = standard
    agg = bin_frames(pd.concat([std, pseudo_inf, pseudo_1]), "Z_mu", 0.2,
                     include_unbalanced=True)
    sel = agg[agg.quantity == "P_inf"]
    assert set(sel.analysis_mode) == {"standard", "pseudo_frictional"}
    np.testing.assert_allclose(sel.loc[np.isinf(sel.pseudo_mu), "mean"], 7.0)
    np.testing.assert_allclose(sel.loc[sel.pseudo_mu == 1.0, "mean"], 9.0)
    ref = bin_frames(t, "Z_mu", 0.2, include_unbalanced=True)
    ref = ref[ref.quantity == "P_inf"]
    got = sel[sel.analysis_mode == "standard"]
    np.testing.assert_allclose(got["mean"], ref["mean"])
    assert got["pseudo_mu"].isna().all() and (ref.analysis_mode == "standard").all()


def test_aggregate_command_reports_left_out_frames(tmp_path, capsys):
    t = random_table()
    t.to_csv(tmp_path / "t.csv", index=False)
    out, left = tmp_path / "agg.csv", tmp_path / "left.csv"
    assert main(["aggregate", str(tmp_path / "t.csv"), "--bin", "Z_mu=0.2", "--out", str(out),
                 "--left-out", str(left)]) == 0
    n_bad = int((~t.force_balanced).sum())
    err = capsys.readouterr().err
    assert f"left out {n_bad} unbalanced quasi-static frames" in err
    assert pd.read_csv(left)["n_unbalanced"].tolist() == [n_bad]
    assert pd.read_csv(out)["count"].groupby(pd.read_csv(out)["quantity"]).sum()["P_inf"] == (
        len(t) - n_bad)


def test_maxwell_window_counts_frames_with_redundant_bonds_and_floppy_modes_at_once():
    from jamflow.campaign.aggregate import maxwell_window

    base = dict(set="F0_80", protocol="quasistatic", rate=0.0, mu=0.0, N=64, epsilon=1e-12,
                force_balanced=True)
    # (Z_mu, n_redundant, n_floppy, seed): by hand, the window 2.8 < Z_mu < 3.2 holds the
    # first six; frames 2 (below 3, redundant) and 4 (above 3, floppy) break Maxwell counting
    rows = [(2.85, 0, 9, 1), (2.9, 0, 5, 1), (2.95, 3, 4, 2), (3.0, 0, 0, 2),
            (3.05, 6, 1, 2), (3.19, 8, 0, 1), (3.2, 9, 2, 1), (2.5, 1, 20, 1),
            (float("nan"), 0, 0, 1)]
    frames = pd.DataFrame([dict(base, Z_mu=z, n_redundant=r, n_floppy=f, seed=s, frame=k)
                           for k, (z, r, f, s) in enumerate(rows)])
    frames["analysis_mode"], frames["pseudo_mu"] = "pseudo_frictional", np.inf
    unbalanced = frames.iloc[[4]].assign(force_balanced=False, frame=99)  # left out
    other = frames.assign(pseudo_mu=1.0, n_floppy=0)  # another curve: no frame with both
    got = maxwell_window(pd.concat([frames, unbalanced, other]), "Z_mu", 3.0)
    assert len(got) == 2
    inf = got[np.isinf(got.pseudo_mu)].iloc[0]
    assert (inf.n_window, inf.n_below, inf.n_above, inf.n_seeds) == (6, 3, 3, 2)
    assert (inf.n_both, inf.n_both_below, inf.n_both_above) == (2, 1, 1)
    assert inf.fraction == pytest.approx(2 / 6)
    one = got[got.pseudo_mu == 1.0].iloc[0]
    assert one.n_window == 6 and one.n_both == 0 and one.fraction == 0.0
    # the frictionless window sits at its own isostatic point
    assert maxwell_window(frames, "Z_mu", 4.0).empty
    with pytest.raises(KeyError, match="n_floppy"):
        maxwell_window(frames.drop(columns="n_floppy"), "Z_mu", 3.0)


def test_pseudo_frictional_summary_by_hand():
    from jamflow.campaign.aggregate import crosses_isostatic, pseudo_frictional_summary, truthy

    assert truthy(["True", "false", 1, 0.0, "nan", None, True]).tolist() == [
        True, False, True, False, False, False, True]
    rows = []
    # seed 1 crosses (2.8 then 3.15 later), seed 2 does not (3.15 first, then 2.8)
    for seed, zs in ((1, [2.8, 3.0, 3.15]), (2, [3.15, 2.95, 2.8])):
        for q, z in enumerate(zs):
            rows.append(dict(set="F0_80", protocol="quasistatic", rate=0.0, mu=0.0, N=64,
                             epsilon=1e-12, seed=seed, frame=q, strain=0.01 * q,
                             analysis_mode="pseudo_frictional", pseudo_mu=np.inf,
                             contact_gap=1e-4, pseudo_rule="least_friction", Z=z - 0.2,
                             Z_NR=z, n_m=0.0, Z_mu=z, n_redundant=int(z > 3.1),
                             n_floppy=int(z < 3.1), pseudo_force_free="True",
                             pseudo_balanced=str(q == 2)))
    jammed = dict(rows[0], frame=9, strain=0.09, Z=np.nan, Z_NR=np.nan, Z_mu=np.nan,
                  pseudo_force_free="False", pseudo_balanced="False")
    frames = pd.DataFrame(rows + [jammed])
    assert crosses_isostatic(frames[frames.seed == 1])
    assert not crosses_isostatic(frames[frames.seed == 2])
    got = pseudo_frictional_summary(frames)
    assert len(got) == 1
    r = got.iloc[0]
    assert (r.frames, r.jammed_left_out, r.balanced, r.seeds, r.seeds_crossing) == (6, 1, 2, 2, 1)
    assert r.mobilizing == 0
    assert r.Z_mu == pytest.approx(np.mean([2.8, 3.0, 3.15, 3.15, 2.95, 2.8]))
    # window 2.8 < Z_mu < 3.2 holds 3.0, 3.15, 3.15, 2.95; none has both redundant and floppy
    assert (r.window, r.both, r.fraction) == (4, 0, 0.0)
