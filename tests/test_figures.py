"""The SI figures: every figure renders from a small synthetic table, the files are valid, and
the data drawn (read back from the matplotlib artists) are the table's data."""

from __future__ import annotations

import argparse
import struct
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
from matplotlib.colors import to_rgba

from jamflow import figures as F
from jamflow.commands import figures as figures_cmd
from jamflow.figures import frame as frame_mod
from jamflow.figures._common import caption, read_tables, sci
from jamflow.io.network import Box, ContactNetwork

sys.path.insert(0, str(Path(__file__).parent))
from _synth import aggregate_table, frames_table  # noqa: E402

RATES = (5e-4, 5e-6, 5e-8)


# -- helpers -----------------------------------------------------------------------------


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    assert data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def assert_outputs(stem: Path, min_px: int = 300) -> None:
    png, pdf = stem.with_name(stem.name + ".png"), stem.with_name(stem.name + ".pdf")
    w, h = png_size(png)
    assert min_px <= w <= 4000 and 200 <= h <= 4000, (w, h)
    raw = pdf.read_bytes()
    assert raw[:5] == b"%PDF-" and len(raw) > 2000 and b"%%EOF" in raw[-64:]


def errorbars(ax) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """gid -> (x, y, yerr) of every error-bar container of ``ax`` (yerr NaN where no bar)."""
    out = {}
    for c in ax.containers:
        line = c.lines[0]
        segs = c.lines[2][0].get_segments()
        yerr = np.array([(s[1, 1] - s[0, 1]) / 2 if len(s) else np.nan for s in segs])
        out[line.get_gid()] = (np.asarray(line.get_xdata()), np.asarray(line.get_ydata()), yerr)
    return out


def errorbars_asym(ax) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    """gid -> (x, y, lower, upper): each bar's extent below and above its point."""
    out = {}
    for c in ax.containers:
        line = c.lines[0]
        y = np.asarray(line.get_ydata(), float)
        segs = c.lines[2][0].get_segments()
        lower = np.array([yy - s[0, 1] if len(s) else np.nan
                          for yy, s in zip(y, segs, strict=True)])
        upper = np.array([s[1, 1] - yy if len(s) else np.nan
                          for yy, s in zip(y, segs, strict=True)])
        out[line.get_gid()] = (np.asarray(line.get_xdata(), float), y, lower, upper)
    return out


def clipped(mean, sem, lo=0.0, hi=1.0):
    """The bars a fraction must show: the standard error, cut at the quantity's range."""
    return np.minimum(sem, mean - lo), np.minimum(sem, hi - mean)


def lines_by_gid(ax) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    return {
        ln.get_gid(): (np.asarray(ln.get_xdata(), float), np.asarray(ln.get_ydata(), float))
        for ln in ax.get_lines()
        if ln.get_gid()
    }


def expected(agg, quantity, by, **cond):
    """Independent selection of the rows a curve must show, sorted by bin centre."""
    m = (agg["quantity"] == quantity) & (agg["by"] == by)
    for k, v in cond.items():
        m &= np.isclose(agg[k], v) if isinstance(v, float) else agg[k] == v
    sub = agg[m].sort_values("bin_center")
    return sub["bin_center"].to_numpy(), sub["mean"].to_numpy(), sub["sem"].to_numpy()


def assert_curve(got, exp):
    for g, e in zip(got, exp, strict=True):
        np.testing.assert_allclose(g, e, rtol=1e-12, equal_nan=True)


def has_no_data_text(ax) -> bool:
    return any(t.get_gid() == "no-data" for t in ax.texts)


@pytest.fixture(scope="module")
def agg():
    groups = [
        dict(set=s, protocol="finite_rate", rate=r, mu=mu, N=256, epsilon=1e-8)
        for s, mu in (("I", 1.0), ("III", 0.1))
        for r in RATES
    ]
    groups += [
        dict(set=s, protocol="quasistatic", rate=0.0, mu=mu, N=128, epsilon=1e-8, n_seeds=4)
        for s, mu in (("II", 1.0), ("IV", 0.1), ("F0", 0.0))
    ]
    return aggregate_table(groups)


@pytest.fixture(scope="module")
def frames():
    runs = [dict(set="IV", protocol="quasistatic", rate=0.0, seed=s, mu=0.1, N=64) for s in (2, 1)]
    runs.append(dict(set="II", protocol="quasistatic", rate=0.0, seed=1, mu=1.0, N=64))
    fr = frames_table(runs)
    # Make seed 2 distinguishable from seed 1.
    fr.loc[fr["seed"] == 2, "n_m"] += 10.0
    return fr


# -- labels ------------------------------------------------------------------------------


def test_sci_and_caption(agg):
    assert sci(5e-6) == r"5\times10^{-6}"
    assert sci(1e-8) == "10^{-8}"
    assert sci(2.5e-3) == r"2.5\times10^{-3}"
    assert sci(0.0) == "0"
    sub = agg[(agg["set"] == "II")]
    lo, hi = int(sub["n_seeds"].min()), int(sub["n_seeds"].max())
    assert (lo, hi) == (1, 4)  # the synthetic table has single-seed bins
    assert caption(sub) == (
        "set II | N = 128 | 1-4 seeds per bin | rate: quasi-static | eps: 1e-08"
    )
    # Frames left out are quoted once per curve (group-level counts repeat on every row).
    counted = sub.assign(n_unbalanced=3, n_by_nan=np.where(sub["by"] == "Z_mu", 2, 0))
    z = counted[counted["by"] == "Z_mu"]
    assert caption(z).endswith(
        "\n3 unbalanced frames left out; 2 frames with Z_mu = NaN in no bin"
    )
    assert caption(sub.assign(n_seeds=1)).startswith("set II | N = 128 | 1 seed per bin |")


# -- Fig. 2 and 3 ------------------------------------------------------------------------


def test_fig2_one_curve_per_rate_matching_table(agg, tmp_path):
    fig = F.fig2(agg, tmp_path / "fig2")
    assert_outputs(tmp_path / "fig2")
    ax, ax_reach = fig.axes
    curves = errorbars_asym(ax)
    assert len(curves) == 3  # the mu = 0.1 and quasi-static rows are not drawn
    markers = set()
    for r in RATES:
        gid = f"P_inf|$\\dot\\gamma = {sci(r)}$"
        assert gid in curves, curves.keys()
        x, y, lower, upper = curves[gid]
        ex, ey, esem = expected(agg, "P_inf", "Z_mu", mu=1.0, rate=r, protocol="finite_rate")
        np.testing.assert_allclose(x, ex)
        np.testing.assert_allclose(y, ey)
        # bars: the standard error over seeds, never below P_inf = 0 or above 1
        want_lo, want_hi = clipped(ey, esem)
        np.testing.assert_allclose(lower, want_lo, equal_nan=True, atol=1e-12)
        np.testing.assert_allclose(upper, want_hi, equal_nan=True, atol=1e-12)
        assert np.nanmin(y - lower) >= -1e-12 and np.nanmax(y + upper) <= 1 + 1e-12
        markers.add(lines_by_gid(ax)[gid][0].size and
                    next(ln.get_marker() for ln in ax.lines if ln.get_gid() == gid))
        # the strip below: one bar from the curve's first bin to its last
        rx, ry = lines_by_gid(ax_reach)[f"reach|$\\dot\\gamma = {sci(r)}$"]
        np.testing.assert_allclose(rx, [ex.min(), ex.max()])
    assert len(markers) == 3  # every curve its own marker
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend[:3] == [f"$\\dot\\gamma = {sci(r)}$" for r in RATES]
    sub = agg[(agg["quantity"] == "P_inf") & (agg["by"] == "Z_mu") & (agg["mu"] == 1.0)
              & (agg["protocol"] == "finite_rate")]
    lo, hi = sub["n_seeds"].min(), sub["n_seeds"].max()
    assert f"set I | N = 256 | {lo}-{hi} seeds per bin" in ax.get_title(loc="left")
    # the open markers of single-seed bins are explained in the legend when there are any
    assert (len(legend) == 4) == bool((sub["n_seeds"] == 1).any())
    # the isostatic line is in the x range and its label left of it, inside the axes
    assert ax.get_xlim()[0] < 3.0 < ax.get_xlim()[1]
    label = next(t for t in ax.texts if "Z_\\mu = 3" in t.get_text())
    fig.canvas.draw()
    box, frame = label.get_window_extent(), ax.get_window_extent()
    assert frame.x0 <= box.x0 and box.x1 <= frame.x1  # inside the axes, beside its line


def test_single_seed_bins_have_open_markers_and_no_bar(agg, tmp_path):
    one = agg.copy()
    few = one["count"] <= 3
    one.loc[few, "n_seeds"] = 1
    one.loc[few, "sem"] = np.nan
    fig = F.fig2(one, tmp_path / "fig2")
    ax = fig.axes[0]
    curves = errorbars(ax)
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend[-1].startswith("open: one seed in the bin")
    n_single = 0
    for r in RATES:
        gid = f"P_inf|$\\dot\\gamma = {sci(r)}$"
        x, _, yerr = curves[gid]
        single = lines_by_gid(ax).get(gid + "|single-seed", (np.zeros(0), None))[0]
        sub = one[(one["quantity"] == "P_inf") & (one["by"] == "Z_mu") & (one["mu"] == 1.0)
                  & np.isclose(one["rate"], r)]
        want = np.sort(sub.loc[sub.n_seeds == 1, "bin_center"])
        np.testing.assert_allclose(np.sort(single), want)
        assert np.isnan(yerr[np.isin(x, single)]).all()
        assert np.isfinite(yerr[np.isfinite(x) & ~np.isin(x, single)]).all()
        n_single += len(want)
    assert n_single > 0
    assert "1-3 seeds per bin" in ax.get_title(loc="left")
    # the x label moved to the strip below, which shares the axis
    assert fig.axes[1].get_xlabel() == r"$Z_\mu$" and ax.get_ylabel() == r"$P_\infty$"


def test_fig3_stress_and_P_inf_for_mu_0_1(agg, tmp_path):
    fig = F.fig3(agg, tmp_path / "fig3")
    assert_outputs(tmp_path / "fig3")
    ax_a, ax_b, ax_reach = fig.axes
    ca, cb = errorbars(ax_a), errorbars_asym(ax_b)
    assert len(ca) == len(cb) == 3
    for r in RATES:
        lab = f"$\\dot\\gamma = {sci(r)}$"
        cond = dict(mu=0.1, rate=r, protocol="finite_rate")
        assert_curve(ca[f"shear_stress|{lab}"], expected(agg, "shear_stress", "strain", **cond))
        x, y, lower, upper = cb[f"P_inf|{lab}"]
        ex, ey, esem = expected(agg, "P_inf", "Z_mu", **cond)
        np.testing.assert_allclose(np.c_[x, y], np.c_[ex, ey])
        np.testing.assert_allclose(np.c_[lower, upper], np.c_[clipped(ey, esem)],
                                   equal_nan=True, atol=1e-12)
        assert f"reach|{lab}" in lines_by_gid(ax_reach)
    assert "epsilon/\\sigma^2" in ax_a.get_ylabel()  # units of stress
    # the column is -sxy, and the label says so
    assert "-\\sigma_{xy}" in ax_a.get_ylabel()
    assert ax_b.get_ylim()[0] <= 0 and ax_b.get_ylim()[1] >= 1  # P_inf's whole range
    assert "set III" in ax_a.get_title(loc="left")


# -- Fig. 4 ------------------------------------------------------------------------------


def test_fig4_forces_left_cluster_right(agg, tmp_path):
    fig = F.fig4(agg, tmp_path / "fig4")
    assert_outputs(tmp_path / "fig4")
    # Axes: left panel, right panel, then their twins (right-hand y axes).
    left, right, twin_l, twin_r = fig.axes
    for ax, twin, by in ((left, twin_l, "Z_mu"), (right, twin_r, "Z_NR")):
        cond = dict(mu=0.1, protocol="quasistatic")
        forces, cluster = errorbars(ax), errorbars(twin)
        assert set(forces) == {"mean_contact_force|quasi-static", "mean_total_force|quasi-static"}
        assert set(cluster) == {"largest_cluster_fraction|quasi-static"}
        for q in ("mean_contact_force", "mean_total_force"):
            assert_curve(forces[f"{q}|quasi-static"], expected(agg, q, by, **cond))
        assert_curve(
            cluster["largest_cluster_fraction|quasi-static"],
            expected(agg, "largest_cluster_fraction", by, **cond),
        )
        assert "set IV" in ax.get_title(loc="left")
        assert "epsilon/\\sigma" in ax.get_ylabel()


# -- Fig. 5 ------------------------------------------------------------------------------


def test_fig5_per_epsilon_lines_of_one_sample(frames, tmp_path):
    fig = F.fig5(frames, tmp_path / "fig5")
    assert_outputs(tmp_path / "fig5")
    ax_a, ax_b, ax_c, twin_a, twin_c = fig.axes
    # Default sample: the smallest seed (1) of set IV for mu = 0.1.
    s1 = frames[(frames["set"] == "IV") & (frames["seed"] == 1)]
    la, lb, ltw = lines_by_gid(ax_a), lines_by_gid(ax_b), lines_by_gid(twin_a)
    p = s1[s1["epsilon"] == 1e-3].sort_values("strain")
    np.testing.assert_allclose(la["pressure"][1], p["pressure"])
    np.testing.assert_allclose(la["finite-force-threshold"][1], [1e-7, 1e-7])
    assert ax_a.get_yscale() == "log"
    for e in (1e-3, 1e-6, 1e-8):
        g = s1[np.isclose(s1["epsilon"], e)].sort_values("strain")
        np.testing.assert_allclose(ltw[f"P_inf|{e:g}"][1], g["P_inf"])
        np.testing.assert_allclose(lb[f"n_m|{e:g}"][0], g["strain"])
        np.testing.assert_allclose(lb[f"n_m|{e:g}"][1], g["n_m"])
    assert "seed 1" in ax_b.get_title(loc="left")
    # Panel (c): the mu = 1 sample (set II).
    s2 = frames[frames["set"] == "II"]
    g = s2[np.isclose(s2["epsilon"], 1e-6)].sort_values("strain")
    np.testing.assert_allclose(lines_by_gid(twin_c)["P_inf|1e-06"][1], g["P_inf"])
    assert "set II" in ax_c.get_title(loc="left")


def test_fig5_chosen_seed_and_epsilon_subset(frames, tmp_path):
    fig = F.fig5(frames, tmp_path / "fig5s", seed=2, epsilons=[1e-8])
    lb = lines_by_gid(fig.axes[1])
    assert set(lb) == {"n_m|1e-08"}
    s2 = frames[(frames["seed"] == 2) & np.isclose(frames["epsilon"], 1e-8)]
    np.testing.assert_allclose(lb["n_m|1e-08"][1], s2.sort_values("strain")["n_m"])
    # Seed 2 does not exist for mu = 1: panel (c) says so rather than failing.
    assert has_no_data_text(fig.axes[2])


# -- Fig. 6 ------------------------------------------------------------------------------


def test_fig6_four_panels_each_against_its_isostatic_variable(agg, tmp_path):
    pseudo = [
        agg[agg["set"] == "F0"].assign(analysis_mode="pseudo_frictional", pseudo_mu=pm,
                                       mean=lambda d, k=k: d["mean"] + 10.0 * (k + 1))
        for k, pm in enumerate((np.inf, 1.0))
    ]  # fmt: skip
    full = pd.concat([agg.assign(analysis_mode="standard", pseudo_mu=np.nan), *pseudo],
                     ignore_index=True)  # fmt: skip
    fig = F.fig6(full, tmp_path / "fig6")
    assert_outputs(tmp_path / "fig6")
    assert len(fig.axes) == 4
    ax_a, ax_b, ax_c, ax_d = fig.axes
    ca, cb, cc, cd = (errorbars(ax) for ax in fig.axes)
    assert set(ca) == {"redundant_fraction|quasi-static", "floppy_per_particle|quasi-static"}
    for q in ("redundant_fraction", "floppy_per_particle"):
        # (a) frictionless against Z_NR, (b) mu = 1 against Z_mu: quasi-static only (set II)
        assert_curve(ca[f"{q}|quasi-static"], expected(agg, q, "Z_NR", mu=0.0))
        assert_curve(cb[f"{q}|quasi-static"],
                     expected(agg, q, "Z_mu", mu=1.0, protocol="quasistatic"))
        # (c), (d): the pseudo-frictional rows, never mixed with the standard F0 rows
        assert_curve(cc[f"{q}|quasi-static"], expected(pseudo[0], q, "Z_mu", mu=0.0))
        assert_curve(cd[f"{q}|quasi-static"], expected(pseudo[1], q, "Z_mu", mu=0.0))
    assert len(cb) == 2
    assert ax_a.get_xlabel() == "$Z_{NR}$"
    assert [ax.get_xlabel() for ax in (ax_b, ax_c, ax_d)] == [r"$Z_\mu$"] * 3
    assert [ln for ln in lines_by_gid(ax_a) if ln.startswith("zline")] == ["zline|4"]
    for ax in (ax_b, ax_c, ax_d):
        assert [ln for ln in lines_by_gid(ax) if ln.startswith("zline")] == ["zline|3"]
    assert ax_c.get_title(loc="left").startswith("(c) pseudo-frictional")
    # Every protocol on request: the finite-rate set I curves appear in (b), labelled by rate.
    fig = F.fig6(full, tmp_path / "fig6all", protocol=None)
    cb = errorbars(fig.axes[1])
    assert len(cb) == 2 * 4
    lab = f"$\\dot\\gamma = {sci(5e-6)}$, set I, N = 256"
    assert_curve(cb[f"floppy_per_particle|{lab}"],
                 expected(agg, "floppy_per_particle", "Z_mu", mu=1.0, rate=5e-6))


def test_fig6_empty_pseudo_panels_say_why(agg, tmp_path):
    fig = F.fig6(agg, tmp_path / "fig6")  # a table without analysis_mode: all standard
    assert len(fig.axes) == 4
    assert errorbars(fig.axes[0]) and errorbars(fig.axes[1])
    for ax, pm in ((fig.axes[2], "inf"), (fig.axes[3], "1")):
        assert has_no_data_text(ax) and not ax.containers
        text = next(t.get_text() for t in ax.texts if t.get_gid() == "no-data")
        assert "no pseudo-frictional rows" in text and f"pseudo_mu = {pm})" in text


# -- empty selections --------------------------------------------------------------------


def test_every_figure_survives_an_empty_campaign(agg, frames, tmp_path):
    empty_agg = agg.iloc[:0]
    only_mu1 = agg[agg["mu"] == 1.0]
    for name, fig in (
        ("fig2", F.fig2(empty_agg, tmp_path / "e2")),
        ("fig3", F.fig3(only_mu1, tmp_path / "e3")),
        ("fig4", F.fig4(only_mu1, tmp_path / "e4")),
        ("fig5", F.fig5(frames.iloc[:0], tmp_path / "e5")),
        ("fig6", F.fig6(empty_agg, tmp_path / "e6")),
        ("diag", F.run_diagnostics(frames.iloc[:0], tmp_path / "ed")),
    ):
        assert all(has_no_data_text(ax) for ax in fig.axes), name
        assert not any(ax.containers for ax in fig.axes), name
    for stem in ("e2", "e3", "e4", "e5", "e6", "ed"):
        assert_outputs(tmp_path / stem, min_px=200)
    # Fig. 3 with only mu = 1 rows says which selection was empty.
    fig = F.fig3(only_mu1, tmp_path / "e3b")
    assert "mu = 0.1" in fig.axes[0].texts[0].get_text()


def test_missing_column_is_named(agg, tmp_path):
    bad = agg.drop(columns=["sem"])
    bad.attrs["source"] = "agg.csv"
    with pytest.raises(ValueError, match=r"agg.csv: missing column\(s\) 'sem'"):
        F.fig2(bad, tmp_path / "x")
    bad = agg.copy()
    bad.loc[0, "protocol"] = "slow"
    with pytest.raises(ValueError, match="unknown value.*'slow'"):
        F.fig2(bad, tmp_path / "x")


# -- diagnostics -------------------------------------------------------------------------


def test_run_diagnostics_draws_the_run(frames, tmp_path):
    one = frames[(frames["set"] == "IV") & (frames["seed"] == 1)]
    one = one.assign(relax_steps=(one["frame"] + 1) * 100,
                     force_balanced=one["frame"] != 5)  # fmt: skip
    fig = F.run_diagnostics(one, tmp_path / "diag")
    assert_outputs(tmp_path / "diag")
    a0, a1, a2, a3, a4 = fig.axes
    base = one[one["epsilon"] == 1e-3].sort_values("strain")
    l0, l1, l2, l3 = (lines_by_gid(a) for a in (a0, a1, a2, a3))
    np.testing.assert_allclose(l0["shear_stress"][1], base["shear_stress"])
    np.testing.assert_allclose(l0["pressure"][1], base["pressure"])
    # The synthetic table has exactly one unconverged frame (frame 3).
    np.testing.assert_allclose(l0["unconverged"][0], base.loc[base["frame"] == 3, "strain"])
    np.testing.assert_allclose(l1["Z_NR"][1], base["Z_NR"])
    for e in (1e-3, 1e-6, 1e-8):
        g = one[np.isclose(one["epsilon"], e)].sort_values("strain")
        np.testing.assert_allclose(l1[f"Z_mu|{e:g}"][1], g["Z_mu"])
        np.testing.assert_allclose(l2[f"P_inf|{e:g}"][1], g["P_inf"])
        np.testing.assert_allclose(
            l2[f"largest_cluster_fraction|{e:g}"][1], g["largest_cluster_fraction"]
        )
        np.testing.assert_allclose(l3[f"redundant_fraction|{e:g}"][1], g["redundant_fraction"])
    l4 = lines_by_gid(a4)
    # frame 0, the prepared packing, is no strain step
    np.testing.assert_allclose(l4["relax_steps"][0], base.loc[base["frame"] > 0, "strain"])
    np.testing.assert_allclose(l4["relax_steps"][1], base.loc[base["frame"] > 0, "relax_steps"])
    np.testing.assert_allclose(l4["relax_steps|unbalanced"][0],
                               base.loc[base["frame"] == 5, "strain"])
    assert a4.get_yscale() == "log"
    title = fig.get_suptitle()
    assert "set IV" in title and "seed 1" in title and "N = 64" in title
    # a finite-rate run has no relaxation panel data, and says so
    fr = one.assign(protocol="finite_rate", rate=1e-3)
    assert has_no_data_text(F.run_diagnostics(fr, tmp_path / "dfr").axes[4])


def test_run_diagnostics_refuses_several_runs(frames, tmp_path):
    with pytest.raises(ValueError, match="holds 3 runs"):
        F.run_diagnostics(frames, tmp_path / "d")


# -- Fig. 1b -----------------------------------------------------------------------------


def hand_network():
    """A 10x10 box with tilt 2 and known two-contact geometry:

    - A (0) at (5, 9.6) touches C (2) at (4, 9.6) directly and B (1) at (4, 0.1) through the
      top boundary: B's image is B + (xy, Ly) = (6, 10.1), so A->B = (1, 0.5). The angle at A
      is pi - atan(0.5).
    - J (3) at (8, 5) touches K (4) at (7, 5) and L (5) at (9, 5): a straight line, angle pi,
      and the J-L force is exactly zero.
    - D (6) at (2, 5) has three contacts (7, 8, 9): not a two-contact particle.
    - H (10) at (5, 3) touches 11 and, with a negative overlap (not a contact), 12.
    """
    pos = np.array(
        [
            [5, 9.6], [4, 0.1], [4, 9.6], [8, 5], [7, 5], [9, 5], [2, 5], [1, 5], [3, 5],
            [2, 6], [5, 3], [6, 3], [5, 4.5],
        ],
        float,
    )  # fmt: skip
    # A-C and J-L are listed with the two-contact particle as j, so both ends are exercised.
    i = [0, 2, 3, 5, 6, 6, 6, 10, 10]
    j = [1, 0, 4, 3, 7, 8, 9, 11, 12]
    fn = [0.3, 0.02, 1e-9, 0.0, 1.0, 1.0, 1.0, 0.5, 0.5]
    net = ContactNetwork.from_arrays(pos, 0.6, Box(10.0, 10.0, 2.0), i, j, fn, np.zeros(9))
    return net


def test_two_contact_angles_by_hand():
    net = hand_network()
    np.testing.assert_allclose(net.branch[0], [1.0, 0.5])  # the periodic image across the top
    ids, theta, fn = F.two_contact_angles(net)
    assert ids.tolist() == [0, 3]
    np.testing.assert_allclose(theta, [np.pi - np.arctan(0.5), np.pi])
    np.testing.assert_allclose(fn, [[0.3, 0.02], [1e-9, 0.0]])
    # Counting force-bearing contacts (|f| >= 1e-7, overlap not checked): J has none left and
    # drops out; A stays; H gains its non-overlapping but force-carrying contact to 12.
    ids, _, _ = F.two_contact_angles(net, net.contact_mask("force"))
    assert ids.tolist() == [0, 10]
    with pytest.raises(ValueError, match="counted mask has 3 entries"):
        F.two_contact_angles(net, np.ones(3, bool))


@pytest.mark.parametrize("mu", [0.0, 0.1, 1.0, 10.0])
def test_theta_min_solves_the_coulomb_condition(mu):
    t = F.theta_min(mu)
    assert 0 < t <= np.pi
    np.testing.assert_allclose(np.tan(np.pi / 2 - t / 2), mu, atol=1e-12)


def test_theta_min_special_values():
    assert F.theta_min(0.0) == pytest.approx(np.pi)  # frictionless: only opposite contacts
    assert F.theta_min(1.0) == pytest.approx(np.pi / 2)
    with pytest.raises(ValueError, match="mu must be >= 0"):
        F.theta_min(-0.1)


def test_fig1b_plots_every_two_contact_force(tmp_path):
    net = hand_network()
    fig = F.fig1b(net, tmp_path / "fig1b", mu=0.1)
    assert_outputs(tmp_path / "fig1b")
    ax = fig.axes[0]
    coll = {c.get_gid(): c.get_offsets() for c in ax.collections}
    t_a = np.pi - np.arctan(0.5)
    # theta_min(0.1) = 2.942; A's angle 2.678 is below it, J's (pi) above it.
    assert t_a < F.theta_min(0.1) < np.pi
    np.testing.assert_allclose(coll["fn-below"], [[t_a, 0.3], [t_a, 0.02]])
    np.testing.assert_allclose(coll["fn-above"], [[np.pi, 1e-9]])
    # The zero force is drawn at a floor one decade below the smallest positive force.
    np.testing.assert_allclose(coll["fn-zero"], [[np.pi, 1e-10]])
    lines = lines_by_gid(ax)
    np.testing.assert_allclose(lines["theta_min"][0], [np.pi - 2 * np.arctan(0.1)] * 2)
    np.testing.assert_allclose(lines["finite-force"][1], [1e-7, 1e-7])
    assert ax.get_yscale() == "log"
    title = ax.get_title(loc="left")
    assert "N = 13" in title
    assert r"$\theta < \theta_{min}$: 1 particle (1 with a finite force)" in title
    assert r"$\theta \geq \theta_{min}$: 1 particle (0 with a finite force)" in title
    # the zoom holds the same points and shows theta from below theta_min to pi
    zoom = fig.axes[1]
    zcoll = {c.get_gid(): c.get_offsets() for c in zoom.collections}
    np.testing.assert_allclose(zcoll["zoom|fn-above"], coll["fn-above"])
    lo, hi = zoom.get_xlim()
    assert lo < F.theta_min(0.1) and hi >= np.pi


# -- packing picture ---------------------------------------------------------------------


def lattice_network(xy: float = 0.0):
    """A 6x6 triangular lattice of touching disks (periodic), shifted so some positions lie
    outside the primary cell."""
    nx, ny = 6, 6
    h = np.sqrt(3) / 2
    pos = np.array([[c + 0.5 * (r % 2), r * h] for r in range(ny) for c in range(nx)])
    pos = pos + [-0.2, -0.1]  # row 0 lies below y = 0 and column 0 left of x = 0
    box = Box(float(nx), ny * h, xy)
    ii, jj = [], []
    for a in range(len(pos)):
        for b in range(a + 1, len(pos)):
            d = pos[b] - pos[a]
            s = box.minimum_image_shift(d[None])
            if np.linalg.norm(d + box.shift_vectors(s)[0]) < 1.01:
                ii.append(a)
                jj.append(b)
    c = len(ii)
    return ContactNetwork.from_arrays(pos, 0.505, box, ii, jj, np.ones(c), np.zeros(c))


def distance_to_polygon(p, corners):
    """Distance from point p to a convex polygon (0 inside), by hand."""
    edges = [(corners[k], corners[(k + 1) % len(corners)]) for k in range(len(corners))]
    cross = [(b - a)[0] * (p - a)[1] - (b - a)[1] * (p - a)[0] for a, b in edges]
    if all(x >= 0 for x in cross) or all(x <= 0 for x in cross):
        return 0.0
    d = []
    for a, b in edges:
        t = np.clip(np.dot(p - a, b - a) / np.dot(b - a, b - a), 0.0, 1.0)
        d.append(np.linalg.norm(p - (a + t * (b - a))))
    return min(d)


def assert_images_cover_cell(net, disks):
    """Every disk image that overlaps the cell is drawn (brute force over all 9 images), and
    far-away images are pruned."""
    n = net.n_particles
    drawn = {tuple(np.round(o, 9)) for o in disks.get_offsets()}
    vec = net.box.vectors
    corners = np.array([[0, 0], vec[0], vec[0] + vec[1], vec[1]])
    wrapped = frame_mod.wrap_positions(net)
    must = 0
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            for k, p in enumerate(wrapped + sx * vec[0] + sy * vec[1]):
                if distance_to_polygon(p, corners) < net.radii[k]:
                    must += 1
                    assert tuple(np.round(p, 9)) in drawn, (k, sx, sy)
    assert n < must <= len(drawn) < 9 * n


def fake_result(n, c):
    vc = -np.ones(n, int)
    vc[:12] = 4  # the largest cluster has label 4
    vc[12:18] = 7
    vc[18:21] = 1
    rattler = np.zeros(n, bool)
    rattler[30:] = True
    mobilized = np.zeros(c, bool)
    mobilized[:5] = True
    return SimpleNamespace(
        rattler=rattler, vertex_cluster=vc, largest_cluster=4, mobilized=mobilized
    )


def test_packing_picture_colours_and_geometry(tmp_path):
    net = lattice_network()
    n, c = net.n_particles, net.n_contacts
    assert c == 3 * n  # every lattice site has six neighbours
    res = fake_result(n, c)
    fig = F.packing_picture(net, res, tmp_path / "pack")
    assert_outputs(tmp_path / "pack")
    ax = fig.axes[0]
    colls = {col.get_gid(): col for col in ax.collections}
    disks = colls["particles"]
    assert_images_cover_cell(net, disks)
    face = disks.get_facecolors()[:n]
    grey, red, white = to_rgba("0.72"), to_rgba("tab:red"), to_rgba("white")
    assert np.allclose(face[30:], grey)
    assert np.allclose(face[:12], red)
    assert np.allclose(face[21:30], white)
    # Two other clusters, with two different colours, neither red nor grey nor white.
    c7, c1 = face[12], face[18]
    assert np.allclose(face[12:18], c7) and np.allclose(face[18:21], c1)
    assert not np.allclose(c7, c1)
    for col in (c7, c1):
        assert not any(np.allclose(col, x) for x in (grey, red, white))
    # Primary offsets are the positions folded into the cell (here by hand: +Lx or +Ly).
    pos = net.positions.copy()
    pos[pos[:, 0] < 0, 0] += net.box.Lx
    pos[pos[:, 1] < 0, 1] += net.box.Ly
    np.testing.assert_allclose(disks.get_offsets()[:n], pos, atol=1e-12)
    # Contact segments: every contact at least once (from i to the touching image of j), the
    # mobilized ones drawn apart, and no more than 9 images of each.
    segs = {g: colls[g].get_segments() for g in colls if g.startswith(("contacts", "mob"))}
    start = frame_mod.wrap_positions(net)[net.i]
    as_keys = lambda a, b: {tuple(np.round(np.r_[p, q], 9)) for p, q in zip(a, b, strict=True)}  # noqa: E731
    primary = as_keys(start, start + net.branch)
    drawn_segs = {tuple(np.round(sg.ravel(), 9)) for g in segs for sg in segs[g]}
    assert primary <= drawn_segs
    mob_drawn = {tuple(np.round(sg.ravel(), 9)) for sg in segs["mobilized"]}
    assert as_keys(start[:5], start[:5] + net.branch[:5]) <= mob_drawn
    assert c < sum(len(v) for v in segs.values()) < 9 * c
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert legend[0] == "largest rigid cluster (12)" and legend[3] == "rattlers (6)"
    assert legend[1] == "other rigid clusters (2)" and legend[2] == "in no rigid cluster (9)"
    # the contacts' styles are in the legend too, the mobilized ones counted (5 by hand)
    assert legend[-1] == "mobilized contact (5)"


def test_packing_images_cover_a_sheared_cell(tmp_path):
    net = lattice_network(xy=1.7)
    res = fake_result(net.n_particles, net.n_contacts)
    fig = F.packing_picture(net, res, tmp_path / "sheared", draw_contacts=False)
    colls = {c.get_gid(): c for c in fig.axes[0].collections}
    assert set(colls) == {"particles"}
    assert_images_cover_cell(net, colls["particles"])
    frac = np.linalg.solve(net.box.vectors.T, colls["particles"].get_offsets()[:36].T).T
    assert np.all((frac >= 0) & (frac < 1))  # primary images inside the sheared cell


def test_wrap_positions_in_sheared_cell():
    net = ContactNetwork.from_arrays(
        [[1.0, -1.0], [11.5, 3.0], [0.5, 0.5]], 0.4, Box(10.0, 10.0, 3.0), [], [], [], []
    )
    w = frame_mod.wrap_positions(net)
    # (1, -1) + b = (1 + 3, 9); (11.5, 3) - a = (1.5, 3); (0.5, 0.5) stays.
    np.testing.assert_allclose(w, [[4.0, 9.0], [1.5, 3.0], [0.5, 0.5]], atol=1e-12)


def test_packing_picture_rejects_mismatched_result(tmp_path):
    net = lattice_network()
    res = fake_result(net.n_particles - 1, net.n_contacts)
    with pytest.raises(ValueError, match="network has 36 particles"):
        F.packing_picture(net, res, tmp_path / "p")


def test_packing_picture_with_the_real_analysis(tmp_path):
    analysis = pytest.importorskip("jamflow.analysis.frame")
    net = lattice_network()
    params = analysis.AnalysisParams(mu=1.0, epsilon=1e-12, weak_as_sliding=False, k=3, l=2)
    res = analysis.analyze_frame(net, params)
    fig = F.packing_picture(net, res, tmp_path / "real")
    assert_outputs(tmp_path / "real")
    face = {c.get_gid(): c for c in fig.axes[0].collections}["particles"].get_facecolors()
    # A fully bonded triangular lattice with sticking contacts is one rigid cluster.
    assert np.allclose(face[: net.n_particles], to_rgba("tab:red"))


# -- files and the command line ----------------------------------------------------------


def test_network_npz_round_trip(tmp_path):
    net = hand_network()
    net.meta.update({"set": "IV", "seed": 3, "strain": 0.125})
    res = fake_result(net.n_particles, net.n_contacts)
    F.save_network_npz(tmp_path / "n.npz", net, res)
    back, labels = F.load_network_npz(tmp_path / "n.npz")
    for k in ("positions", "radii", "i", "j", "fn", "ft", "branch", "shift"):
        np.testing.assert_array_equal(getattr(back, k), getattr(net, k))
    assert back.box == net.box
    np.testing.assert_array_equal(labels.rattler, res.rattler)
    assert labels.largest_cluster == 4
    assert back.meta == {"set": "IV", "seed": 3, "strain": 0.125}
    np.savez(tmp_path / "bad.npz", positions=net.positions, radii=net.radii)
    with pytest.raises(ValueError, match="missing array.*box"):
        F.load_network_npz(tmp_path / "bad.npz")


def run_cli(argv):
    parser = argparse.ArgumentParser()
    figures_cmd.add_arguments(parser)
    return figures_cmd.run(parser.parse_args(argv))


def test_cli_draws_from_csv_files(agg, frames, tmp_path):
    agg.to_csv(tmp_path / "agg.csv", index=False)
    frames.to_csv(tmp_path / "frames.csv", index=False)
    out = tmp_path / "figs"
    assert (
        run_cli(["fig2", "--aggregate", str(tmp_path / "agg.csv"), "--out", str(out / "f2")]) == 0
    )
    assert_outputs(out / "f2")
    argv = [
        "all",
        "--aggregate",
        str(tmp_path / "agg.csv"),
        "--frames",
        str(tmp_path / "frames.csv"),
    ]
    assert run_cli([*argv, "--outdir", str(out / "all")]) == 0
    for name in ("fig2", "fig3", "fig4", "fig5", "fig6"):
        assert_outputs(out / "all" / name)
    argv = ["diagnostics", "--frames", str(tmp_path / "frames.csv"), "--each"]
    assert run_cli([*argv, "--out", str(out / "diag")]) == 0
    assert sorted(p.name for p in (out / "diag").glob("*.png")) == [
        "II_quasistatic_rate0_seed1.png",
        "IV_quasistatic_rate0_seed1.png",
        "IV_quasistatic_rate0_seed2.png",
    ]
    argv = ["diagnostics", "--frames", str(tmp_path / "frames.csv"), "--set", "II"]
    assert run_cli([*argv, "--out", str(out / "d2")]) == 0
    assert_outputs(out / "d2")


def test_cli_frame_figures_from_npz(tmp_path):
    net = lattice_network()
    F.save_network_npz(tmp_path / "lat.npz", net, fake_result(net.n_particles, net.n_contacts))
    assert (
        run_cli(["packing", "--network", str(tmp_path / "lat.npz"), "--out", str(tmp_path / "p")])
        == 0
    )
    assert_outputs(tmp_path / "p")
    F.save_network_npz(tmp_path / "hand.npz", hand_network())
    argv = ["fig1b", "--network", str(tmp_path / "hand.npz"), "--mu", "0.1"]
    assert run_cli([*argv, "--out", str(tmp_path / "f1")]) == 0
    assert_outputs(tmp_path / "f1")


def test_cli_errors_name_the_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.csv"):
        run_cli(["fig2", "--aggregate", str(tmp_path / "nope.csv"), "--out", str(tmp_path / "x")])
    pd.DataFrame({"set": ["I"], "mean": [1.0]}).to_csv(tmp_path / "short.csv", index=False)
    with pytest.raises(ValueError, match=r"short.csv: missing column\(s\) 'protocol'"):
        run_cli(["fig6", "--aggregate", str(tmp_path / "short.csv"), "--out", str(tmp_path / "x")])
    assert read_tables([tmp_path / "short.csv"]).attrs["source"].endswith("short.csv")


def test_jamflow_figures_through_the_cli(agg, tmp_path, monkeypatch, capsys):
    import importlib.util
    import types

    from jamflow import cli

    # The parser imports every registered command; stand in for ones not merged yet.
    for name, (module, _) in cli.COMMANDS.items():
        if name != "figures" and importlib.util.find_spec(module) is None:
            stub = types.ModuleType(module)
            stub.add_arguments = lambda parser: None
            stub.run = lambda args: 0
            monkeypatch.setitem(sys.modules, module, stub)
    agg.to_csv(tmp_path / "agg.csv", index=False)
    argv = ["figures", "fig4", "--aggregate", str(tmp_path / "agg.csv")]
    assert cli.main([*argv, "--out", str(tmp_path / "f4")]) == 0
    assert_outputs(tmp_path / "f4")
    assert cli.main(["figures", "fig2", "--aggregate", "nope.csv", "--out", "x"]) == 1
    assert "jamflow figures: error: table not found: nope.csv" in capsys.readouterr().err


def test_numeric_set_names_stay_labels(agg, tmp_path):
    one = agg[agg["set"] == "I"].assign(set="1")
    one.to_csv(tmp_path / "a.csv", index=False)
    back = read_tables([tmp_path / "a.csv"])
    assert back["set"].map(type).eq(str).all()
    fig = F.fig2(back, tmp_path / "f")
    assert "set 1 |" in fig.axes[0].get_title(loc="left")


def test_empty_epsilon_is_still_drawn(agg, frames, tmp_path):
    # A table may leave epsilon empty (NaN) where it does not apply, as for mu = 0.
    nan_eps = agg.copy()
    nan_eps.loc[nan_eps["mu"] == 0.0, "epsilon"] = np.nan
    fig = F.fig6(nan_eps, tmp_path / "f6")
    curves = errorbars(fig.axes[0])
    assert_curve(
        curves["redundant_fraction|quasi-static"],
        expected(agg, "redundant_fraction", "Z_NR", mu=0.0),
    )
    one = frames[(frames["set"] == "II") & (frames["epsilon"] == 1e-3)].assign(epsilon=np.nan)
    fig = F.run_diagnostics(one, tmp_path / "d")
    np.testing.assert_allclose(
        lines_by_gid(fig.axes[0])["shear_stress"][1], one.sort_values("strain")["shear_stress"]
    )


def write_run(path, network, attrs, strains=(0.25,)):
    """A run file holding ``network`` once per strain (the fields the format needs)."""
    from jamflow.io.runfile import FrameData, RunWriter

    n, c = network.n_particles, network.n_contacts
    arrays = {
        "id": np.arange(1, n + 1), "type": np.ones(n), "radius": network.radii,
        "mass": np.ones(n), "pos": network.positions, "image": np.zeros((n, 2)),
        "vel": np.zeros((n, 2)), "omega": np.zeros(n), "force": np.zeros((n, 2)),
        "torque": np.zeros(n), "ci": network.i, "cj": network.j, "fn": network.fn,
        "ft": network.ft, "branch": network.branch, "shift": network.shift,
    }  # fmt: skip
    assert c == len(arrays["ci"])
    with RunWriter.create(path, attrs) as w:
        for k, strain in enumerate(strains):
            w.append(FrameData(index=k, strain=strain, step=100 * (k + 1), box=network.box,
                               arrays=arrays))  # fmt: skip


def test_cli_frame_figures_from_a_run_file(tmp_path, monkeypatch):
    pytest.importorskip("jamflow.io.runfile")
    seen = {}
    real_fig1b, real_packing = F.fig1b, F.packing_picture

    def spy_fig1b(network, stem, **kw):
        seen["fig1b"] = (network[0] if isinstance(network, list) else network, kw)
        return real_fig1b(network, stem, **kw)

    def spy_packing(network, result, stem, **kw):
        seen["packing"] = (network, result)
        return real_packing(network, result, stem, **kw)

    monkeypatch.setattr(F, "fig1b", spy_fig1b)
    monkeypatch.setattr(F, "packing_picture", spy_packing)
    attrs = {"params": {"mu": 1.0, "N": 36}, "protocol": "quasistatic", "rate": 0.0,
             "seed": 3, "set": "II"}  # fmt: skip
    write_run(tmp_path / "lat.h5", lattice_network(), attrs)
    argv = ["packing", "--run", str(tmp_path / "lat.h5"), "--frame", "-1", "--epsilon", "1e-12"]
    assert run_cli([*argv, "--out", str(tmp_path / "p")]) == 0
    assert_outputs(tmp_path / "p")
    network, result = seen["packing"]
    assert {k: network.meta[k] for k in ("set", "seed", "protocol", "mu")} == {
        "set": "II", "seed": 3, "protocol": "quasistatic", "mu": 1.0,
    }  # fmt: skip
    # The frame was analysed with the run's mu = 1: the sticking lattice is one rigid cluster.
    assert result.percolating and np.all(result.vertex_cluster == result.largest_cluster)
    write_run(tmp_path / "hand.h5", hand_network(), {**attrs, "params": {"mu": 0.1}})
    argv = ["fig1b", "--run", str(tmp_path / "hand.h5"), "--contacts", "geometric"]
    assert run_cli([*argv, "--out", str(tmp_path / "f1")]) == 0
    assert_outputs(tmp_path / "f1")
    network, kw = seen["fig1b"]
    assert kw["mu"] == 0.1 and network.meta["strain"] == 0.25
    assert kw["counted"] == "geometric"
    assert kw["pooled"] == "pooled over 1 frame of set II (quasi-static; seed 3), strain 0.25-0.25"
    with pytest.raises(ValueError, match="frame 5 out of range"):
        run_cli(["fig1b", "--run", str(tmp_path / "hand.h5"), "--frame", "5", "--out", "x"])
    attrs.pop("params")
    write_run(tmp_path / "nomu.h5", hand_network(), attrs)
    with pytest.raises(KeyError, match="records no friction coefficient 'mu'"):
        run_cli(["fig1b", "--run", str(tmp_path / "nomu.h5"), "--out", str(tmp_path / "x")])


def test_figures_show_the_si_epsilon_when_several_were_analysed(agg, tmp_path):
    # The quasi-static mu = 0.1 runs also analysed at epsilon = 1e-3 (as for Fig. 5).
    extra = agg[agg["set"] == "IV"].assign(epsilon=1e-3, mean=lambda d: d["mean"] + 5.0)
    both = pd.concat([agg, extra], ignore_index=True)
    fig = F.fig4(both, tmp_path / "f4")
    curves = errorbars(fig.axes[0])
    assert set(curves) == {"mean_contact_force|quasi-static", "mean_total_force|quasi-static"}
    assert_curve(
        curves["mean_contact_force|quasi-static"],
        expected(agg, "mean_contact_force", "Z_mu", mu=0.1, protocol="quasistatic"),
    )
    assert "eps: 1e-08" in fig.axes[0].get_title(loc="left")
    # An explicit epsilon wins.
    fig = F.fig4(both, tmp_path / "f4b", epsilon=1e-3)
    x, y, _ = errorbars(fig.axes[0])["mean_contact_force|quasi-static"]
    assert np.all(y > 5.0)
    # Without the SI's epsilon among them, every epsilon is drawn, told apart in the legend.
    only = pd.concat([extra, extra.assign(epsilon=1e-6)], ignore_index=True)
    fig = F.fig4(only, tmp_path / "f4c")
    assert len(errorbars(fig.axes[0])) == 4


# -- from per-frame tables through the aggregation to the artists ---------------------------


def campaign_frames(seed=5):
    """Per-frame rows of finite-rate mu = 1 runs (2 rates x 4 seeds) and quasi-static mu = 0.1
    runs (3 seeds): Z_mu avoids [2.6, 2.8) (a missing bin), some frames have Z_mu = NaN (no
    non-rattler), and some quasi-static frames are flagged not force balanced."""
    rng = np.random.default_rng(seed)
    rows = []
    runs = [("I", "finite_rate", r, s, 1.0) for r in (1e-3, 1e-4) for s in (1, 2, 3, 4)]
    runs += [("IV", "quasistatic", 0.0, s, 0.1) for s in (1, 2, 3)]
    for set_name, protocol, rate, s, mu in runs:
        for q in range(40):
            z = 2.2 + 1.2 * rng.random()
            if 2.6 <= z < 2.8:
                z += 0.2
            rows.append(dict(
                set=set_name, protocol=protocol, rate=rate, seed=s, mu=mu, N=64,
                epsilon=1e-12 if mu == 1 else 1e-8, frame=q, strain=0.01 * q,
                Z=z + 0.3, Z_NR=np.nan if q % 13 == 5 else z + 0.1,
                Z_mu=np.nan if q % 13 == 5 else z, n_m=0.1,
                P_inf=float(z > 3.0) * (0.8 + 0.1 * rng.random()),
                shear_stress=0.01 * q * (1 + 0.1 * s), pressure=1e-3 * rng.random(),
                mean_contact_force=rng.random(), mean_total_force=1e-3 * rng.random(),
                largest_cluster_fraction=rng.random(), redundant_fraction=rng.random(),
                floppy_per_particle=rng.random(),
                force_balanced=protocol == "finite_rate" or q % 7 != 3,
            ))  # fmt: skip
    return pd.DataFrame(rows)


def groupby_expectation(frames, quantity, by, width, **cond):
    """Bin centres, means and standard errors over seeds, straight from the per-frame rows
    (NaN x dropped, unbalanced quasi-static frames dropped), with NaN rows at missing bins."""
    m = np.ones(len(frames), bool)
    for k, v in cond.items():
        m &= np.isclose(frames[k], v) if isinstance(v, float) else (frames[k] == v).to_numpy()
    m &= ~((frames["protocol"] == "quasistatic") & ~frames["force_balanced"]).to_numpy()
    if by != "strain":  # a finite-rate frame 0 is no strained sample (SI section IV)
        m &= ~((frames["protocol"] == "finite_rate") & (frames["strain"] == 0)).to_numpy()
    sub = frames[m & frames[by].notna().to_numpy()].copy()
    sub["b"] = np.floor(sub[by] / width + 1e-9).astype(int)
    xs, ys, es = [], [], []
    prev = None
    for b, g in sub.groupby("b"):
        if prev is not None and b > prev + 1:
            xs.append(np.nan), ys.append(np.nan), es.append(np.nan)
        seed_means = g.groupby("seed")[quantity].mean()
        xs.append((b + 0.5) * width)
        ys.append(g[quantity].mean())
        es.append(seed_means.std(ddof=1) / np.sqrt(len(seed_means))
                  if len(seed_means) > 1 else np.nan)  # fmt: skip
        prev = b
    return np.array(xs), np.array(ys), np.array(es)


def assert_no_line_across_missing_bins(x, width):
    """Consecutive finite points of a drawn line are neighbouring bins (a gap is a NaN)."""
    for a, b in zip(x[:-1], x[1:], strict=True):
        if np.isfinite(a) and np.isfinite(b):
            assert b - a == pytest.approx(width), (a, b)


@pytest.fixture(scope="module")
def campaign():
    from jamflow.campaign.aggregate import aggregate

    fr = campaign_frames()
    return fr, aggregate(fr, {"Z_mu": 0.1, "Z_NR": 0.1, "strain": 0.05})


def test_figure_points_equal_a_groupby_of_the_frames(campaign, tmp_path):
    fr, agg = campaign
    fig = F.fig2(agg, tmp_path / "fig2")
    curves = errorbars(fig.axes[0])
    assert len(curves) == 2
    for r in (1e-3, 1e-4):
        x, y, e = curves[f"P_inf|$\\dot\\gamma = {sci(r)}$"]
        want = groupby_expectation(fr, "P_inf", "Z_mu", 0.1, rate=r, protocol="finite_rate")
        assert_curve((x, y, e), want)
        assert np.isnan(x).sum() == 1  # the missing bin [2.6, 2.8) breaks the line once
        gap = np.flatnonzero(np.isnan(x))[0]
        assert x[gap - 1] == pytest.approx(2.55) and x[gap + 1] == pytest.approx(2.85)
        assert_no_line_across_missing_bins(x, 0.1)
    # Frames with Z_mu = NaN lie in no bin and the caption says how many.
    n_nan = int(fr.loc[fr["set"] == "I", "Z_mu"].isna().sum())
    assert f"{n_nan} frames with Z_mu = NaN in no bin" in fig.axes[0].get_title(loc="left")
    # Fig. 4: quasi-static mu = 0.1, the unbalanced frames left out and counted.
    fig = F.fig4(agg, tmp_path / "fig4")
    left, right, twin_l, twin_r = fig.axes
    for ax, twin, by in ((left, twin_l, "Z_mu"), (right, twin_r, "Z_NR")):
        got = errorbars(ax)["mean_contact_force|quasi-static"]
        assert_curve(got, groupby_expectation(fr, "mean_contact_force", by, 0.1, set="IV"))
        assert_no_line_across_missing_bins(got[0], 0.1)
        got = errorbars(twin)["largest_cluster_fraction|quasi-static"]
        assert_curve(got, groupby_expectation(fr, "largest_cluster_fraction", by, 0.1, set="IV"))
    n_bad = int((~fr["force_balanced"]).sum())
    assert n_bad > 0
    assert f"{n_bad} unbalanced frames left out" in left.get_title(loc="left")
    # Fig. 3a by strain: a finite-rate curve (mu = 1 here), never filtered by force balance.
    fig = F.fig3(agg, tmp_path / "fig3", mu=1.0)
    x, y, e = errorbars(fig.axes[0])[f"shear_stress|$\\dot\\gamma = {sci(1e-3)}$"]
    assert_curve((x, y, e), groupby_expectation(fr, "shear_stress", "strain", 0.05, rate=1e-3))


def test_unbalanced_frames_leave_fig5_exactly(tmp_path):
    fr = campaign_frames()
    fr = pd.concat([fr.assign(epsilon=e) for e in (1e-3, 1e-8)], ignore_index=True)
    fr.loc[fr["protocol"] == "quasistatic", "mu"] = 0.1
    fig = F.fig5(fr, tmp_path / "fig5", mu_c=1.0)
    lines = lines_by_gid(fig.axes[0])
    s1 = fr[(fr["set"] == "IV") & (fr["seed"] == 1) & np.isclose(fr["epsilon"], 1e-3)]
    s1 = s1.sort_values("strain")
    bad = ~s1["force_balanced"].to_numpy()
    assert 0 < bad.sum() < len(s1)
    # every frame keeps its strain; the left-out ones are NaN (the line breaks there)
    np.testing.assert_allclose(lines["pressure"][0], s1["strain"])
    np.testing.assert_allclose(lines["pressure"][1], np.where(bad, np.nan, s1["pressure"]))
    twin = lines_by_gid(fig.axes[3])["P_inf|0.001"][1]
    np.testing.assert_allclose(twin, np.where(bad, np.nan, s1["P_inf"]))
    n_bad = int(bad.sum())
    assert f"{n_bad} unbalanced frames left out" in fig.axes[0].get_title(loc="left")
    fig = F.fig5(fr, tmp_path / "fig5b", mu_c=1.0, include_unbalanced=True)
    np.testing.assert_allclose(lines_by_gid(fig.axes[0])["pressure"][1], s1["pressure"])


def test_fig5_pressure_axis_reaches_below_the_finite_force_line(frames, tmp_path):
    fr = frames.copy()
    # before the transition P is 1e-9 (non-finite forces), one frame has no force at all
    fr.loc[(fr["frame"] == 1), "pressure"] = 0.0
    fig = F.fig5(fr, tmp_path / "fig5")
    ax = fig.axes[0]
    assert ax.get_yscale() == "log"
    lo, hi = ax.get_ylim()
    assert lo < 1e-9 < 1e-7 < hi  # the P = 1e-9 frames sit visibly below the 1e-7 line
    lines = lines_by_gid(ax)
    s1 = fr[(fr["set"] == "IV") & (fr["seed"] == 1) & (fr["epsilon"] == 1e-3)]
    s1 = s1.sort_values("strain")
    want = np.where(s1["pressure"] > 0, s1["pressure"], np.nan)
    np.testing.assert_allclose(lines["pressure"][1], want)
    np.testing.assert_allclose(lines["pressure-zero"][0], s1.loc[s1["frame"] == 1, "strain"])
    assert lines["pressure-zero"][1][0] > lo  # the P = 0 marker is inside the axis


def two_population_network():
    """Two two-contact particles: P (0) with contacts at 90 degrees, below theta_min(0.1), and
    weak forces; Q (3) with contacts at 170 degrees (above theta_min(0.1) = 168.6 degrees) and
    finite forces. Particle 6 has three contacts and is not drawn."""
    a = np.deg2rad(170.0)
    q = np.array([6.0, 5.0])
    pos = np.array([
        [2.0, 2.0], [3.0, 2.0], [2.0, 3.0],
        q, q + [1.0, 0.0], q + [np.cos(a), np.sin(a)],
        [8.0, 8.0], [9.0, 8.0], [8.0, 9.0], [7.0, 8.0],
    ])  # fmt: skip
    i = [0, 0, 3, 3, 6, 6, 6]
    j = [1, 2, 4, 5, 7, 8, 9]
    fn = [2e-9, 5e-10, 0.2, 0.3, 1.0, 1.0, 1.0]
    return ContactNetwork.from_arrays(pos, 0.51, Box(20.0, 20.0, 0.0), i, j, fn, np.zeros(7))


def test_fig1b_holds_both_populations_pooled_over_frames(tmp_path):
    net = two_population_network()
    fig = F.fig1b([net, net], tmp_path / "f1b", mu=0.1, pooled="pooled over 2 frames")
    ax = fig.axes[0]
    coll = {c.get_gid(): c.get_offsets() for c in ax.collections}
    below = np.array([[np.pi / 2, 2e-9], [np.pi / 2, 5e-10]] * 2)
    above = np.array([[np.deg2rad(170.0), 0.2], [np.deg2rad(170.0), 0.3]] * 2)
    np.testing.assert_allclose(coll["fn-below"][np.lexsort(coll["fn-below"].T)],
                               below[np.lexsort(below.T)])  # fmt: skip
    np.testing.assert_allclose(coll["fn-above"][np.lexsort(coll["fn-above"].T)],
                               above[np.lexsort(above.T)])  # fmt: skip
    title = ax.get_title(loc="left")
    assert "pooled over 2 frames" in title
    assert r"$\theta < \theta_{min}$: 2 particles (0 with a finite force)" in title
    assert r"$\theta \geq \theta_{min}$: 2 particles (2 with a finite force)" in title
    # the 1e-7 line separates them
    assert coll["fn-below"][:, 1].max() < 1e-7 < coll["fn-above"][:, 1].min()
    np.testing.assert_allclose(lines_by_gid(ax)["finite-force"][1], [1e-7, 1e-7])


def test_fig1b_cli_pools_balanced_frames_only(tmp_path):
    net = two_population_network()
    attrs = {"params": {"mu": 0.1, "N": net.n_particles}, "protocol": "quasistatic",
             "rate": 0.0, "seed": 2, "set": "IV"}  # fmt: skip
    write_run(tmp_path / "run.h5", net, attrs, strains=(0.0, 0.1, 0.2))
    table = pd.DataFrame({"set": "IV", "protocol": "quasistatic", "rate": 0.0, "seed": 2,
                          "frame": [0, 1, 2], "force_balanced": [True, False, True]})
    table.to_csv(tmp_path / "frames.csv", index=False)
    argv = ["fig1b", "--run", str(tmp_path / "run.h5"), "--all-frames",
            "--tables", str(tmp_path / "frames.csv"), "--out", str(tmp_path / "f1b")]
    assert run_cli(argv) == 0
    assert_outputs(tmp_path / "f1b")
    seen = {}
    real = F.fig1b

    def spy(networks, stem, **kw):
        seen["n"], seen["kw"] = len(networks), kw
        return real(networks, stem, **kw)

    F.fig1b = spy
    try:
        run_cli(argv)
    finally:
        F.fig1b = real
    assert seen["n"] == 2  # frame 1 is flagged unbalanced
    assert seen["kw"]["pooled"] == ("pooled over 2 frames of set IV (quasi-static; seed 2), "
                                    "strain 0-0.2, force-balanced only (1 unbalanced left out)")


def test_relaxation_figure_one_curve_per_run(tmp_path):
    fr = campaign_frames()
    qs = fr["protocol"] == "quasistatic"
    fr["relax_steps"] = np.where(qs, 1000 + 100 * fr["frame"] * fr["seed"], 0)
    fr["relax_time"] = fr["relax_steps"] * 0.02
    twice = pd.concat([fr, fr.assign(epsilon=1e-3)], ignore_index=True)  # two epsilon
    fig = F.relaxation(twice, tmp_path / "relax")
    assert_outputs(tmp_path / "relax")
    ax_s, ax_t = fig.axes
    for ax, col in ((ax_s, "relax_steps"), (ax_t, "relax_time")):
        lines = lines_by_gid(ax)
        runs = {k for k in lines if not k.endswith("unbalanced")}
        assert runs == {f"{col}|IV seed {s}" for s in (1, 2, 3)}  # quasi-static runs only
        for s in (1, 2, 3):
            g = fr[qs & (fr["seed"] == s) & (fr["frame"] > 0)].sort_values("strain")
            np.testing.assert_allclose(lines[f"{col}|IV seed {s}"][0], g["strain"])
            np.testing.assert_allclose(lines[f"{col}|IV seed {s}"][1], g[col])
        bad = fr[qs & ~fr["force_balanced"] & (fr["frame"] > 0)]
        assert len(lines[f"{col}|unbalanced"][0]) == len(bad) > 0
        assert ax.get_yscale() == "log"
    assert "Timescale divergence at the shear jamming transition" in fig.get_suptitle()
    # old tables without the columns: the panels say so
    fig = F.relaxation(campaign_frames(), tmp_path / "relax0")
    assert all(has_no_data_text(ax) for ax in fig.axes)
    # two sets: a row of panels each, every run in its own set's row and colour
    from jamflow.figures._common import set_color

    two = pd.concat([fr, fr.assign(set="II")], ignore_index=True)
    fig = F.relaxation(two, tmp_path / "relax2")
    assert len(fig.axes) == 4
    for ax, name in ((fig.axes[0], "II"), (fig.axes[2], "IV")):
        runs = [ln for ln in ax.lines if str(ln.get_gid()).startswith("relax_steps|")
                and not str(ln.get_gid()).endswith("unbalanced")]
        assert {ln.get_gid() for ln in runs} == {f"relax_steps|{name} seed {s}"
                                                 for s in (1, 2, 3)}
        assert {ln.get_color() for ln in runs} == {set_color(name)}


def test_fig1b_pooled_caption_names_the_frames():
    ids = [dict(set="III", protocol="finite_rate", rate=r, seed=s)
           for r in (5e-3, 5e-4) for s in (1, 2)]  # fmt: skip
    text = figures_cmd._pooled_text(ids, [0.0, 0.1, 0.5, 0.2], 0, True, True)
    assert text == ("pooled over 4 frames of set III (finite rate 0.005, 0.0005; seeds 1, 2), "
                    "strain 0-0.5 (finite rate: no force-balance filter)")
    ids = [dict(set="IV", protocol="quasistatic", rate=0.0, seed=1)] * 2
    assert figures_cmd._pooled_text(ids, [0.1, 0.2], 0, False, True).endswith(
        "(tables record no force balance: no frame filtered)")


# -- Fig. 6 from per-frame rows -------------------------------------------------------------


def fig6_frames(seed=3):
    """Per-frame rows of the four Fig. 6 panels: frictionless (mu = 0, standard) and frictional
    (II, mu = 1) runs, and pseudo-frictional rows of two frictionless sets at two contact gaps;
    every fifth frame has redundant bonds and floppy modes at once."""
    rng = np.random.default_rng(seed)
    rows = []
    base = dict(protocol="quasistatic", rate=0.0, N=64, force_balanced=True)
    kinds = [("F0", 0.0, "standard", np.nan, np.nan, 4.0, 0.84),
             ("II", 1.0, "standard", np.nan, np.nan, 3.0, np.nan)]
    kinds += [(s, 0.0, "pseudo_frictional", pm, gap, 3.0, phi)
              for s, phi in (("F0_80", 0.80), ("F0_82", 0.82))
              for pm in (np.inf, 1.0) for gap in (1e-4, 1e-3)]
    for set_name, mu, mode, pm, gap, z_iso, phi in kinds:
        for s in (1, 2):
            for q in range(30):
                z = z_iso - 0.45 + 0.03 * q + 0.01 * s
                both = q % 5 == 0
                red = (3 if z > z_iso else 0) + (2 if both else 0)
                flop = (4 if z < z_iso else 0) + (1 if both else 0)
                rows.append(dict(base, set=set_name, mu=mu, seed=s, frame=q, strain=0.01 * q,
                                 epsilon=1e-12, analysis_mode=mode, pseudo_mu=pm,
                                 contact_gap=gap, phi=phi,
                                 pseudo_rule="least_friction" if mode != "standard" else "",
                                 Z_mu=z, Z_NR=z + (0.1 if np.isnan(pm) or pm == 1 else 0.0),
                                 Z=z - 0.2, n_redundant=red, n_floppy=flop,
                                 redundant_fraction=red / 100, floppy_per_particle=flop / 64,
                                 n_m=0.1 * (pm == 1.0) * (q % 2), P_inf=float(z > z_iso),
                                 pressure=1e-9 * rng.random(), pseudo_force_free=True,
                                 pseudo_balanced=bool(q % 3)))
    return pd.DataFrame(rows)


def test_fig6_draws_every_frame_and_counts_the_maxwell_breaks(tmp_path):
    from jamflow.campaign.aggregate import aggregate

    fr = fig6_frames()
    # a frictionless set whose frames all lack non-rattlers (force-free below jamming)
    empty = fr[fr.set == "F0"].assign(set="F0_78", Z_NR=np.nan, Z_mu=np.nan)
    fr = pd.concat([fr, empty], ignore_index=True)
    agg = aggregate(fr, {"Z_mu": 0.1, "Z_NR": 0.1})
    fig = F.fig6(agg, tmp_path / "fig6", frames=fr)
    assert_outputs(tmp_path / "fig6")
    ax_a, ax_b, ax_c, ax_d = fig.axes[:4]
    for ax, sel, by, z_iso in (
        (ax_a, dict(set="F0", analysis_mode="standard"), "Z_NR", 4.0),
        (ax_c, dict(analysis_mode="pseudo_frictional", pseudo_mu=np.inf, contact_gap=1e-4),
         "Z_mu", 3.0),
        (ax_d, dict(analysis_mode="pseudo_frictional", pseudo_mu=1.0, contact_gap=1e-4),
         "Z_mu", 3.0),
    ):
        rows = fr
        for k, v in sel.items():
            rows = rows[np.isclose(rows[k], v) if isinstance(v, float) else rows[k] == v]
        pts = [c for c in ax.collections if str(c.get_gid()).startswith("frames|redundant")]
        got = np.concatenate([c.get_offsets() for c in pts])
        # every frame of the default gap (1e-4) and no other drawn, at its own (x, y)
        want = np.column_stack([rows[by], rows["redundant_fraction"]])
        np.testing.assert_allclose(np.sort(got, axis=0), np.sort(want, axis=0))
        ringed = [c for c in ax.collections if str(c.get_gid()).startswith("both|redundant")]
        n_both = int(((rows.n_redundant > 0) & (rows.n_floppy > 0)).sum())
        assert sum(len(c.get_offsets()) for c in ringed) == n_both
        # the zoom on the isostatic window shows the same frames
        zoom = next(child for child in ax.child_axes if child.get_gid() == "zoom")
        assert zoom.get_xlim() == pytest.approx((z_iso - 0.2, z_iso + 0.2))
        zoomed = [c for c in zoom.collections
                  if str(c.get_gid()).startswith("zoom|frames|redundant")]
        np.testing.assert_allclose(np.sort(np.concatenate([c.get_offsets() for c in zoomed]),
                                           axis=0), np.sort(want, axis=0))
        win = rows[(rows[by] - z_iso).abs() < 0.2]
        k = int(((win.n_redundant > 0) & (win.n_floppy > 0)).sum())
        assert f"{k} of {len(win)} frames have redundant bonds" in ax.get_title(loc="left")
    assert "in no bin (no frame with $Z_{NR}$): set F0_78 (60 frames)" in ax_a.get_title(
        loc="left")
    d_rows = fr[(fr.pseudo_mu == 1.0) & (fr.contact_gap == 1e-4)]
    assert (f"n_m > 0 in {int((d_rows.n_m > 0).sum())} of {len(d_rows)} frames"
            in ax_d.get_title(loc="left"))
    assert f"balanced at mu = 1: {int(d_rows.pseudo_balanced.sum())}" in ax_d.get_title(loc="left")
    # another gap on request; the binned curves follow it too
    fig = F.fig6(agg, tmp_path / "fig6b", frames=fr, contact_gap=1e-3)
    assert "gap < 0.001 sigma" in fig.axes[2].get_title(loc="left")
    curves = errorbars(fig.axes[2])
    assert set(curves) == {f"{q}|quasi-static, set {s}" for q in ("redundant_fraction",
                           "floppy_per_particle") for s in ("F0_80", "F0_82")}


def test_fig6_strain_draws_each_run_of_each_frictionless_set(tmp_path):
    fr = fig6_frames()
    std = fr[(fr.set == "F0_80") & (fr.contact_gap == 1e-4) & np.isinf(fr.pseudo_mu)].assign(
        analysis_mode="standard", pseudo_mu=np.nan, contact_gap=np.nan, pseudo_rule="",
        pressure=lambda d: 1e-3 * (d.frame % 2))
    fr = pd.concat([fr, std], ignore_index=True)
    fig = F.fig6_strain(fr, tmp_path / "fig6s")
    assert_outputs(tmp_path / "fig6s")
    # columns: F0_84 has no row (F0 is the standard mu = 0 set at 0.84), F0_82, F0_80
    titles = [ax.get_title(loc="left") for ax in fig.axes[:3]]
    assert titles[0].startswith("set F0, phi = 0.84")
    assert [t.split("\n")[0] for t in titles[1:]] == ["set F0_82, phi = 0.82",
                                                      "set F0_80, phi = 0.8"]
    lines = {ln.get_gid(): ln.get_data() for ax in fig.axes for ln in ax.get_lines()}
    for seed in (1, 2):
        g = fr[(fr.set == "F0_80") & (fr.seed == seed) & np.isinf(fr.pseudo_mu)
               & (fr.contact_gap == 1e-4)].sort_values("strain")
        np.testing.assert_allclose(lines[f"Z_mu|F0_80|inf|{seed}"][1], g["Z_mu"])
        p = std[std.seed == seed].sort_values("strain")["pressure"]
        np.testing.assert_allclose(lines[f"pressure|F0_80|{seed}"][1], np.maximum(p, 1e-12))
    assert "30 of 60 frames force-free" in titles[2]  # P = 0 or 1e-3 on alternate frames


def test_single_seed_markers_take_no_colour_from_the_next_curve():
    # two curves whose first bin has one seed (drawn as an open marker): each curve keeps its
    # own colour of the axes' cycle, C0 then C1, and its open markers are drawn in it
    from matplotlib import rcParams
    from matplotlib.figure import Figure

    from jamflow.figures._common import plot_binned

    ax = Figure().add_subplot()
    sub = pd.DataFrame({"bin_lo": [0.5, 1.5], "bin_hi": [1.5, 2.5], "bin_center": [1.0, 2.0],
                        "mean": [0.1, 0.2], "sem": [np.nan, 0.01], "n_seeds": [1, 2]})
    first = plot_binned(ax, sub, "a", gid="a")
    second = plot_binned(ax, sub, "b", gid="b")
    cycle = rcParams["axes.prop_cycle"].by_key()["color"]
    assert to_rgba(first.lines[0].get_color()) == to_rgba(cycle[0])
    assert to_rgba(second.lines[0].get_color()) == to_rgba(cycle[1])
    open_a = [ln for ln in ax.lines if ln.get_gid() == "a|single-seed"]
    assert len(open_a) == 1 and to_rgba(open_a[0].get_markeredgecolor()) == to_rgba(cycle[0])


# -- issue 28: what each panel must show -------------------------------------------------


QS_STRAINS = np.arange(0, 0.2001, 0.01)


def qs_run(seed, jam_at, strains=QS_STRAINS, eps=(1e-3, 1e-8)):
    """A quasi-static set IV run (mu = 0.1) whose pressure turns finite at strain ``jam_at``;
    n_m is undefined (no non-rattler) before it, and equal at every epsilon."""
    rows = []
    for e in eps:
        for q, g in enumerate(strains):
            jammed = g >= jam_at - 1e-12
            rows.append(dict(set="IV", protocol="quasistatic", rate=0.0, seed=seed, mu=0.1,
                             N=64, epsilon=e, frame=q, strain=g, force_balanced=True,
                             pressure=1e-3 if jammed else 1e-10,
                             P_inf=0.9 if jammed else 0.0,
                             n_m=0.2 if jammed else np.nan, Z_mu=3.2 if jammed else np.nan))
    return pd.DataFrame(rows)


def test_fig5_sample_has_an_unjammed_window():
    from jamflow.figures.fig2to5 import pick_sample

    runs = pd.concat([qs_run(1, 0.01), qs_run(2, 0.12), qs_run(3, 0.08)], ignore_index=True)
    # seed 1 jams at 0.01, inside the SI's window; seed 2 is the first unjammed past 0.05
    set_name, seed, rule = pick_sample(runs)
    assert (set_name, seed) == ("IV", 2) and "0.12" in rule
    # no seed unjammed to 0.05: the one that jams last
    early = pd.concat([qs_run(1, 0.01), qs_run(2, 0.03)], ignore_index=True)
    assert pick_sample(early)[:2] == ("IV", 2)
    # a seed that never jams shows no transition: the latest jam is taken instead
    never = pd.concat([qs_run(1, 0.04), qs_run(2, 9.0), qs_run(3, 0.045)], ignore_index=True)
    assert pick_sample(never)[:2] == ("IV", 3)


def test_fig5_identical_epsilon_curves_drawn_once_and_panels_share_strain(tmp_path):
    runs = pd.concat([qs_run(1, 0.01), qs_run(2, 0.12)], ignore_index=True)
    fig = F.fig5(runs, tmp_path / "fig5", mu_c=0.1)
    ax_a, ax_b = fig.axes[0], fig.axes[1]
    twin_a = next(ax for ax in fig.axes[3:] if ax.bbox.bounds == ax_a.bbox.bounds)
    # P_inf and n_m are the same at both epsilon here: one curve each, labelled as identical
    p_lines = [ln for ln in twin_a.lines if str(ln.get_gid()).startswith("P_inf|")]
    assert len(p_lines) == 1 and "identical" in p_lines[0].get_label()
    n_lines = [ln for ln in ax_b.lines if str(ln.get_gid()).startswith("n_m|")]
    assert len(n_lines) == 1
    # the sample is seed 2, and the caption says why
    assert "seed 2" in ax_a.get_title(loc="left") and "unjammed to 0.05" in ax_a.get_title(
        loc="left")
    # (b) spans (a)'s strain range and marks the 12 frames whose n_m is undefined
    assert ax_b.get_xlim() == ax_a.get_xlim()
    undefined = lines_by_gid(ax_b)["n_m-undefined"][0]
    np.testing.assert_allclose(undefined, np.arange(0, 0.12, 0.01), atol=1e-12)
    assert "non-rattler" in ax_b.get_ylabel()


def test_fig4_axes_share_their_zero_and_count_frames_in_no_bin(agg, tmp_path):
    counted = agg.assign(n_by_nan=np.where(agg["protocol"] == "quasistatic", 5, 0))
    fig = F.fig4(counted, tmp_path / "fig4")
    left = fig.axes[0]
    twin = next(ax for ax in fig.axes[2:] if ax.bbox.bounds == left.bbox.bounds)
    (a0, a1), (b0, b1) = left.get_ylim(), twin.get_ylim()
    assert (0 - a0) / (a1 - a0) == pytest.approx((0 - b0) / (b1 - b0))
    note = next(t for t in left.texts if t.get_gid() == "frames-in-no-bin")
    sub = counted[(counted["quantity"] == "largest_cluster_fraction") & (counted["by"] == "Z_mu")
                  & (counted["protocol"] == "quasistatic") & np.isclose(counted["mu"], 0.1)]
    assert note.get_text().startswith(f"5 of {int(sub['count'].sum()) + 5} balanced frames")


def test_set_colours_are_one_per_set_everywhere():
    from jamflow.figures._common import SET_COLORS, set_color

    assert set_color("F0_82") == SET_COLORS["F0_82"]
    # a user's set: the same colour from its name alone, in any figure or session
    assert set_color("mine") == set_color("mine")
    assert len({set_color(s) for s in ("F0", "F0_82", "F0_80")}) == 3


def test_inset_goes_to_the_emptiest_corner():
    from matplotlib.figure import Figure

    from jamflow.figures._common import emptiest_corner

    ax = Figure().add_subplot()
    ax.set_xlim(0, 1), ax.set_ylim(0, 1)
    # points crowd the upper right and the lower left: the inset goes to the lower right
    rng = np.random.default_rng(1)
    x = np.r_[rng.uniform(0.6, 1.0, 50), rng.uniform(0, 0.4, 50), [0.2]]
    y = np.r_[rng.uniform(0.6, 1.0, 50), rng.uniform(0, 0.4, 50), [0.7]]
    x0, y0, w, h = emptiest_corner(ax, x, y)
    assert x0 > 0.5 and y0 < 0.1


def test_running_mean_of_the_seeds_by_hand():
    from jamflow.figures.fig6 import RUNNING_FRAMES, running_mean

    assert RUNNING_FRAMES == 5
    rows = pd.DataFrame({"strain": np.repeat(np.arange(7) * 0.01, 2),
                         "seed": np.tile([1, 2], 7),
                         "Z_mu": np.r_[[[k, k + 2] for k in range(7)]].ravel().astype(float)})
    x, y = running_mean(rows, "Z_mu")
    # the seeds' mean is k + 1 at strain 0.01 k; a centred window of 5 keeps a line a line
    np.testing.assert_allclose(x, np.arange(7) * 0.01)
    np.testing.assert_allclose(y[2:5], [3.0, 4.0, 5.0])
    assert y[0] == pytest.approx((1 + 2 + 3) / 3)  # three frames at the start
