"""The readings of what the thesis leaves unpublished: gust shapes (realised
spectra, peak scaling) and the sensor-noise modes (scaling with the sample time)."""

import math

import numpy as np
import pytest
import scipy.signal
from numpy.testing import assert_array_equal

from fsmrac_cli.signals.disturbances import FilteredGustConfig, gust_table
from fsmrac_cli.signals.filters import resonant_sos
from fsmrac_cli.signals.noise import GaussianNoiseConfig, build_gaussian
from fsmrac_cli.running import simulate

from conftest import make


def _spectrum(shape, duration=20000.0, **extra):
    """Welch PSD of a long realisation: (omega rad/s, PSD dB re its maximum)."""
    config = FilteredGustConfig(shape=shape, **extra)
    table = gust_table(config, duration)
    freq, psd = scipy.signal.welch(table, fs=1.0 / config.grid, nperseg=1 << 15)
    return 2 * np.pi * freq, 10 * np.log10(psd / psd.max())


def _at(omega, db, w, within=0.3):
    """Mean PSD (dB) within ``within`` (relative) of ``w`` rad/s."""
    return float(np.mean(db[(omega > (1 - within) * w) & (omega < (1 + within) * w)]))


def test_lowpass_gust_spectrum_is_flat_below_its_corner():
    omega, db = _spectrum("lowpass")
    assert abs(_at(omega, db, 0.1) - _at(omega, db, 0.3)) < 1.0
    assert _at(omega, db, 1.0, 0.05) - _at(omega, db, 0.2) == pytest.approx(-3.0, abs=1.0)   # -3 dB corner
    assert _at(omega, db, 10.0) - _at(omega, db, 0.2) == pytest.approx(-40.0, abs=2.0)  # 2nd order: -40 dB/dec


def test_resonant_gust_spectrum_peaks_at_its_centre():
    omega, db = _spectrum("resonant")
    band = (omega > 0.2) & (omega < 5)
    peak = omega[band][np.argmax(db[band])]
    assert peak == pytest.approx(1.0, rel=0.1)
    # height 1 / (2 zeta sqrt(1 - zeta^2)) = 2.55 in magnitude = 8.1 dB over the flat low end (zeta 0.2)
    assert _at(omega, db, 1.0, 0.05) - _at(omega, db, 0.1) == pytest.approx(8.1, abs=1.0)


def test_bandpass_gust_spectrum_peaks_at_its_centre_and_rolls_off_below():
    omega, db = _spectrum("bandpass")
    band = (omega > 0.2) & (omega < 5)
    peak = omega[band][np.argmax(db[band])]
    assert 0.6 < peak < 1.6
    assert _at(omega, db, 0.1) - _at(omega, db, 1.0, 0.05) < -25.0   # +40 dB/decade below the 0.5 rad/s edge


@pytest.mark.parametrize("shape", ["lowpass", "resonant", "bandpass"])
@pytest.mark.parametrize("corner", [0.1, 1.0, 10.0])
def test_every_gust_shape_peaks_at_15_deg_over_the_window(shape, corner):
    config = FilteredGustConfig(shape=shape, corner=corner, seed=3)
    table = gust_table(config, 50.0)
    window = table[: int(round(50.0 / config.grid)) + 1]
    assert np.max(np.abs(window)) == pytest.approx(math.radians(15.0), rel=1e-12)


def test_resonant_filter_peaks_at_the_requested_frequency():
    fs = 100.0
    for damping in (0.1, 0.2, 0.5):
        sos = resonant_sos(1.0 / (2 * np.pi), damping, fs)
        w, h = scipy.signal.sosfreqz(sos, worN=np.linspace(0.01, 3.0, 30000) / (2 * np.pi), fs=fs)
        assert w[np.argmax(np.abs(h))] * 2 * np.pi == pytest.approx(1.0, rel=1e-3)
        assert np.abs(h).max() == pytest.approx(1 / (2 * damping * math.sqrt(1 - damping**2)), rel=1e-3)
        assert abs(h[0]) == pytest.approx(1.0, rel=1e-3)   # unit DC gain
    with pytest.raises(ValueError, match="no resonant peak"):
        resonant_sos(0.1, 0.75, fs)


def _noise(**fields):
    return build_gaussian(GaussianNoiseConfig(**fields))


def test_every_noise_mode_draws_the_same_values_at_its_step():
    base = _noise().stream(1e-4)(1000)
    for mode in ("density", "fixed_rate"):
        assert_array_equal(_noise(mode=mode).stream(1e-4)(1000), base)


def test_density_mode_scales_the_variance_with_the_sample_time():
    # fixed two-sided density 1e-4 (rad/s)^2 x 1e-4 s = 1e-8 (rad/s)^2/Hz: variance 1e-8 / dt per sample
    for dt in (1e-3, 1e-2):
        draws = _noise(mode="density").stream(dt)(200_000)
        assert np.var(draws) == pytest.approx(1e-8 / dt, rel=0.02)
        assert _noise(mode="density").sample_std(dt) == pytest.approx(math.sqrt(1e-8 / dt), rel=1e-12)
    # per_sample keeps 1e-4 whatever dt: its density 1e-4 dt grows with dt
    assert np.var(_noise().stream(1e-2)(200_000)) == pytest.approx(1e-4, rel=0.02)


def test_fixed_rate_noise_is_one_signal_read_at_any_sample_time_and_any_chunking():
    fine = _noise().stream(1e-4)(1000)
    slow = _noise(mode="fixed_rate").stream(1e-3)
    assert_array_equal(np.concatenate([slow(7), slow(0), slow(13)]), fine[::10][:20])
    held = _noise(mode="fixed_rate", step=1e-3).stream(1e-4)
    assert_array_equal(np.concatenate([held(15), held(25)]), np.repeat(fine[:4], 10))


def test_noise_modes_in_a_run_differ_only_off_the_step():
    same = [simulate(make(duration=0.5, noise={"mode": mode})).signals["roll_angle"] for mode in ("per_sample", "density")]
    assert_array_equal(same[0], same[1])
    off = [simulate(make(duration=0.5, sample_time=1e-3, noise={"mode": mode})).signals["roll_angle"]
           for mode in ("per_sample", "density")]
    assert not np.array_equal(off[0], off[1])


def test_a_noise_mode_without_the_sample_time_is_refused():
    with pytest.raises(ValueError, match="needs the controller sample time"):
        _noise(mode="density").stream()


def test_a_wing_rock_preset_survives_the_dump_every_sweep_reloads():
    from fsmrac_cli.config import load_scenario, scenario_from_dict
    from conftest import CONFIGS

    scenario = load_scenario(CONFIGS / "challenge.yaml", ["plant=null", "plant={kind: delta_wing_roll, preset: thesis_cubic_phi}"])
    again = scenario_from_dict(scenario.to_dict())
    assert again.plant.preset == "thesis_cubic_phi" and again.identity() == scenario.identity()
    assert "phi^3" in again.plant.model()[0] and "p^3" not in again.plant.model()[0]
