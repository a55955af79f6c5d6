"""Dryden roll-rate turbulence (MIL-F-8785C): tables, spectrum, realisation, entry."""

import math

import numpy as np
import pytest
from numpy.testing import assert_array_equal
from scipy import stats
from scipy.signal import welch

from fsmrac_cli.errors import ConfigError
from fsmrac_cli.signals import DISTURBANCES
from fsmrac_cli.signals.turbulence import (
    FT_S_PER_KNOT, DrydenRollConfig, dryden_roll, gust_roll_rate_table, scale_and_intensity,
)
from fsmrac_cli.running import simulate

from conftest import QUIET, make

# Hand-checked against MIL-F-8785C (W20 = 15/30/45 kt; Figure 7 rows 1e-2/1e-3/1e-5):
# 0.1 * 15 kt = 1.5 kt = 2.53171 ft/s; 10000 ft severe: 23.6 + (2500/7500)(22.1 - 23.6) = 23.1;
# 1500 ft moderate: L = 1000 + 0.5 * 750, sigma = (5.06343 + (9.6 + 250/2000 * 1.0)) / 2;
# 40000 ft moderate: (5.0 + 4.2) / 2.
TABLE_CASES = [
    ("light", 500.0, 500.0, 2.531715),
    ("moderate", 500.0, 500.0, 5.063430),
    ("severe", 1000.0, 1000.0, 7.595144),
    ("moderate", 1500.0, 1375.0, 7.394215),
    ("light", 2000.0, 1750.0, 6.9625),
    ("severe", 10000.0, 1750.0, 23.1),
    ("moderate", 40000.0, 1750.0, 4.6),
    ("severe", 90000.0, 1750.0, 5.1),
]


@pytest.mark.parametrize("severity, altitude, scale, sigma", TABLE_CASES)
def test_scale_lengths_and_intensities_match_hand_checked_values(severity, altitude, scale, sigma):
    got_scale, got_sigma = scale_and_intensity(severity, altitude)
    assert got_scale == pytest.approx(scale, rel=1e-12)
    assert got_sigma == pytest.approx(sigma, abs=5e-6)


def test_knot_conversion_and_continuity_at_the_band_edges():
    assert FT_S_PER_KNOT == pytest.approx(1.687810, rel=1e-6)
    for severity in ("light", "moderate", "severe"):
        below, above = scale_and_intensity(severity, 1000.0), scale_and_intensity(severity, 1000.0 + 1e-9)
        assert above == pytest.approx(below, rel=1e-9)
        below, above = scale_and_intensity(severity, 2000.0 - 1e-9), scale_and_intensity(severity, 2000.0)
        assert above == pytest.approx(below, rel=1e-9)


def test_dryden_parameters_follow_the_milspec_formula():
    config = DrydenRollConfig(severity="moderate", altitude_ft=500.0, airspeed_ft_s=300.0, span_ft=30.0)
    gust = dryden_roll(config)
    sigma_w = 0.1 * 30.0 * FT_S_PER_KNOT
    dc = sigma_w * math.sqrt(0.8 / 300.0) * (math.pi / 120.0) ** (1 / 6) / 500.0 ** (1 / 3)
    assert gust.dc_gain == pytest.approx(dc, rel=1e-12)
    assert gust.time_constant_s == pytest.approx(120.0 / (math.pi * 300.0), rel=1e-12)
    # variance = integral_0^inf |H_p|^2 dw
    w = np.linspace(0.0, 2e4, 2_000_001)
    assert gust.sigma_p_rad_s**2 == pytest.approx(np.trapezoid(gust.psd(w), w), rel=1e-3)
    assert gust.sigma_p_rad_s == pytest.approx(0.0630530, rel=1e-5)


def test_realised_psd_is_within_the_welch_confidence_band():
    """Welch (Hann, no overlap: K independent segments, each bin ~ S chi2_2K / 2K) against
    2 pi |H_p(j 2 pi f)|^2, every bin 0.5-20 Hz inside its two-sided band at 1 % family-wise
    (Bonferroni); and the stationary rms within 3 of its standard errors (var of the sample
    variance of an OU process ~ 2 T_p / duration: 2.1 % here, 1 % in the rms)."""
    config = DrydenRollConfig(severity="severe", altitude_ft=1500.0, airspeed_ft_s=250.0, span_ft=25.0,
                              grid=1e-3, seed=7)
    gust = dryden_roll(config)
    samples = gust_roll_rate_table(config, 600.0)
    nperseg = 2048
    f, psd = welch(samples, fs=1.0 / config.grid, window="hann", nperseg=nperseg, noverlap=0)
    segments = samples.size // nperseg
    theory = 2.0 * math.pi * gust.psd(2.0 * math.pi * f)  # one-sided per Hz
    band = (f >= 0.5) & (f <= 20.0)
    ratio = psd[band] / theory[band]
    dof = 2 * segments
    alpha = 0.01 / band.sum()
    low, high = stats.chi2.ppf(alpha / 2, dof) / dof, stats.chi2.ppf(1 - alpha / 2, dof) / dof
    assert band.sum() >= 39 and segments >= 290
    assert np.all((ratio > low) & (ratio < high)), (ratio.min(), ratio.max(), low, high)
    assert samples.std() == pytest.approx(gust.sigma_p_rad_s, rel=0.03)


def test_time_scale_maps_rate_and_time_constant():
    physical = DrydenRollConfig(grid=1e-3, seed=3)
    scaled = DrydenRollConfig(grid=1e-3 / 2.0, time_scale_s=2.0, seed=3)
    a = gust_roll_rate_table(physical, 1.0)
    b = gust_roll_rate_table(scaled, 0.5)
    # same physical process: plant time t' = t / 2, rate p' = 2 p; the same draws
    np.testing.assert_allclose(b, 2.0 * a, rtol=1e-12)
    gust = dryden_roll(scaled)
    w = np.array([0.0, 3.0, 30.0])
    np.testing.assert_allclose(gust.moment_psd(w), 2.0 * gust.psd(w / 2.0), rtol=1e-14)


def test_realisation_is_seeded_prefix_stable_and_enters_as_minus_lp_times_pg():
    config = DrydenRollConfig(seed=5, damping_gain=-2.5)
    short, long_ = gust_roll_rate_table(config, 2.0), gust_roll_rate_table(config, 5.0)
    assert_array_equal(short, long_[: short.size])
    assert_array_equal(short, gust_roll_rate_table(config, 2.0))
    assert np.max(np.abs(short - gust_roll_rate_table(config.model_copy(update={"seed": 6}), 2.0))) > 1e-3
    realised = DISTURBANCES.get("dryden_roll").build(config).realise(2.0)
    assert realised.table_step == config.grid
    assert_array_equal(realised.table, 2.5 * short)


def test_gust_in_a_run_is_the_table_and_independent_of_sample_time():
    dryden = {"kind": "dryden_roll", "severity": "light", "seed": 4}
    fast = simulate(make(duration=1.0, disturbance=dryden, sample_time=1e-4))
    slow = simulate(make(duration=1.0, disturbance=dryden, sample_time=1e-3))
    assert_array_equal(fast.signals["gust"], slow.signals["gust"])
    realised = DISTURBANCES.get("dryden_roll").build(DrydenRollConfig(**dryden)).realise(1.0)
    np.testing.assert_allclose(fast.signals["gust"], realised.evaluate(fast.signals["time"]), rtol=0, atol=1e-15)
    assert fast.status == "ok"


def test_an_unresolved_filter_is_an_error_with_the_fix():
    with pytest.raises(ConfigError) as info:
        make(disturbance={"kind": "dryden_roll", "airspeed_ft_s": 1000.0, "span_ft": 10.0, "grid": 0.01})
    text = str(info.value)
    assert "grid: 0.01 does not resolve the gust filter's time constant 0.01273" in text
    assert "Fix: use grid <= 0.00127" in text


def test_zero_damping_gain_is_no_disturbance():
    quiet_gust = {**QUIET, "disturbance": {"kind": "dryden_roll", "damping_gain": 0.0}}
    result = simulate(make(duration=0.5, **quiet_gust))
    quiet = simulate(make(duration=0.5, **QUIET))
    assert_array_equal(result.signals["roll_angle"], quiet.signals["roll_angle"])
