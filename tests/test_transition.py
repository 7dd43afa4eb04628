"""jamflow.campaign.transition: crossings, jackknife errors and paired comparisons on hand-made
curves."""

import math

import numpy as np
import pandas as pd
import pytest

from jamflow.campaign.transition import (
    _jackknife_error,
    compare,
    crossing,
    curve_numbers,
    first_rise,
    jackknife,
    mean_and_sem,
)


def frames_of(points, seed=1):
    """A per-frame table from (strain, Z_mu, P_inf) triples."""
    return pd.DataFrame([{"seed": seed, "strain": g, "Z_mu": z, "P_inf": p}
                         for g, z, p in points])


def test_crossing_interpolates_between_bin_centres():
    # bins of 0.05: [2.90, 2.95) mean 0, [2.95, 3.00) mean 0.4, [3.00, 3.05) mean 1
    z = np.array([2.91, 2.94, 2.96, 2.99, 3.01, 3.04])
    p = np.array([0.0, 0.0, 0.2, 0.6, 1.0, 1.0])
    # by hand: 0.2 lies halfway from 0 (centre 2.925) to 0.4 (centre 2.975)
    assert crossing(z, p, 0.2, 0.05) == pytest.approx(2.95)
    # 0.5 lies 1/6 of the way from 0.4 (2.975) to 1.0 (3.025)
    assert crossing(z, p, 0.5, 0.05) == pytest.approx(2.975 + 0.05 / 6)
    assert crossing(z, p, 1.0, 0.05) == pytest.approx(3.025)
    # a level already reached in the first bin is that bin's centre; one never reached is NaN
    assert crossing(z, p + 0.5, 0.2, 0.05) == pytest.approx(2.925)
    assert math.isnan(crossing(z, p, 1.5, 0.05))
    assert math.isnan(crossing(np.array([np.nan]), np.array([1.0]), 0.5, 0.05))


def test_curve_numbers_of_a_linear_ramp():
    # P_inf = (Z_mu - 2.8) / 0.4 on [2.8, 3.2], one frame per bin centre: every bin mean is
    # the ramp at its centre, so the crossings are the ramp's own: 2.88, 3.0, 3.12
    centres = 2.8 + 0.05 * (np.arange(8) + 0.5)
    df = frames_of([(0.01 * (i + 1), z, (z - 2.8) / 0.4) for i, z in enumerate(centres)])
    nums = curve_numbers(df, 0.05)
    assert nums["Z0.2"] == pytest.approx(2.88)
    assert nums["Z0.5"] == pytest.approx(3.0)
    assert nums["Z0.8"] == pytest.approx(3.12)
    assert nums["width"] == pytest.approx(0.24)


def test_jackknife_error_of_the_mean_is_the_standard_error():
    # the classic identity: the jackknife of a mean is the standard error of the mean
    rng = np.random.default_rng(3)
    x = rng.normal(size=9)
    loo = [(x.sum() - xi) / (x.size - 1) for xi in x]
    assert _jackknife_error(x.mean(), loo) == pytest.approx(x.std(ddof=1) / 3)
    assert math.isnan(_jackknife_error(1.0, [1.0]))
    assert math.isnan(_jackknife_error(1.0, [1.0, math.nan]))


ZS = np.linspace(2.5, 3.5, 41)


def step_curve(seed, z0, zs=ZS):
    """One seed's frames: P_inf 0 below z0, 1 above."""
    return frames_of([(0.01 * (i + 1), z, float(z >= z0)) for i, z in enumerate(zs)], seed)


def test_identical_seeds_have_no_jackknife_error():
    df = pd.concat([step_curve(s, 3.0) for s in (1, 2, 3)], ignore_index=True)
    for value, error in jackknife(df, 0.05).values():
        assert math.isfinite(value)
        assert error == pytest.approx(0.0, abs=1e-12)


def test_paired_comparison_cancels_the_seeds_own_scatter():
    # every seed steps at its own Z_mu (scatter 0.1) at both rates, and the slow rate
    # steps 0.02 later in every seed: paired, the centre differs by -0.02 with no error;
    # unpaired, the seeds' scatter enters the error
    offsets = {1: -0.1, 2: 0.0, 3: 0.1, 4: 0.05}
    fast = pd.concat([step_curve(s, 3.0 + d) for s, d in offsets.items()], ignore_index=True)
    slow = pd.concat([step_curve(s, 3.02 + d) for s, d in offsets.items()], ignore_index=True)
    paired = compare(fast, slow, "Z0.5", 0.025)
    assert paired.paired
    assert paired.difference < 0
    unpaired = compare(fast, slow.assign(seed=slow["seed"] + 10), "Z0.5", 0.025)
    assert not unpaired.paired
    assert unpaired.difference == pytest.approx(paired.difference)
    assert paired.error < unpaired.error
    assert unpaired.error > 0.02


def test_first_rise_per_seed():
    df = pd.concat([
        frames_of([(0.0, 3.5, 1.0), (0.1, 2.5, 0.0), (0.2, 2.9, 0.6), (0.3, 3.1, 0.9)], 1),
        frames_of([(0.1, 2.0, 0.0), (0.2, 2.2, 0.0)], 2),
    ], ignore_index=True)
    rise = first_rise(df).set_index("seed")
    # frame 0 (unsheared) does not count; seed 1 first spans at strain 0.2, Z_mu 2.9
    assert rise.loc[1, "strain"] == pytest.approx(0.2)
    assert rise.loc[1, "Z_mu"] == pytest.approx(2.9)
    assert rise.loc[1, "Z_mu_max"] == pytest.approx(3.1)
    assert math.isnan(rise.loc[2, "Z_mu"])
    assert rise.loc[2, "n_frames"] == 2
    m, e = mean_and_sem([1.0, 3.0, math.nan])
    assert (m, e) == pytest.approx((2.0, 1.0))
