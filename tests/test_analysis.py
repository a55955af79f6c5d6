"""Analysis numbers: sampled MFC stability, linearised adaptive loops, rejection, Fourier study, bounds."""

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from fsmrac_cli.analysis import fourier, stability
from fsmrac_cli.analysis.frequency import mfc_design_for
from fsmrac_cli.analysis.rejection import fitted_amplitude, run_rejection
from fsmrac_cli.cli import app
from fsmrac_cli.config import load_scenario
from fsmrac_cli.running import simulate

from conftest import CONFIGS, make

runner = CliRunner()


def test_largest_stable_mfc_sample_time():
    design = mfc_design_for(load_scenario(CONFIGS / "mfc_challenge_step.yaml"))
    dt = stability.largest_stable_sample_time(design)
    assert dt == pytest.approx(8.209e-4, rel=2e-3)
    assert stability.spectral_radius(design, 5e-4) < 1.0 < stability.spectral_radius(design, 1e-3)


def test_sampled_mfc_verdict_matches_simulation():
    stable = simulate(make(controller={"kind": "mfc"}, sample_time=5e-4, duration=3.0))
    unstable = simulate(make(controller={"kind": "mfc"}, sample_time=1e-3, duration=3.0))
    assert stable.ok and unstable.status == "diverged"


def test_linearised_fsmrac_loop_both_leakage_forms():
    result = stability.adaptive_loop_analysis(load_scenario(CONFIGS / "challenge.yaml"))
    as_written, sigma = result["gamma_sigma"], result["sigma"]
    assert not as_written["closed_loop_stable"] and sigma["closed_loop_stable"]
    assert as_written["quasi_static_rate_gain"] == pytest.approx(97.25, abs=0.01)
    assert sigma["quasi_static_rate_gain"] == pytest.approx(19.45, abs=0.01)
    assert sigma["phase_margin_deg"] == pytest.approx(46.5, abs=0.2)
    assert sigma["gain_margin_db"] == pytest.approx(7.55, abs=0.05)
    growth = max(p.real for p in as_written["closed_loop_poles"])
    assert growth == pytest.approx(7.57, abs=0.02)


def test_linearised_as_written_loop_predicts_the_simulated_divergence():
    """The linearised unstable pair (+7.6 +- 32.6j) is what the simulation shows."""
    result = simulate(make(controller={"kind": "fsmrac", "leakage": "gamma_sigma"}, output={"decimate": 1}))
    s = result.signals
    p = s["roll_rate"] - s["reference_roll_rate"]
    window = s["time"] > result.diverged_at - 0.6
    crossings = np.count_nonzero(np.diff(np.sign(p[window])) != 0)
    omega = np.pi * crossings / 0.6
    assert omega == pytest.approx(32.6, rel=0.15)


def test_fitted_amplitude_is_exact_on_a_sine():
    t = np.linspace(0, 100, 20001)
    y = 0.3 * np.sin(0.5 * t + 0.7) + 2.0
    assert fitted_amplitude(t, y, 0.5, 3) == pytest.approx(0.3, rel=1e-9)


def test_mfc_rejection_matches_its_analytic_magnitude(tmp_path):
    scenario = load_scenario(CONFIGS / "mfc_challenge_step.yaml")
    rows = run_rejection(scenario, tmp_path, workers=2, frequencies=(0.3, 2.0, 12.0), amplitudes=(1.0,))
    assert [row["status"] for row in rows] == ["ok"] * 3
    # analytic (2.38): -24.0707, -9.7010, -42.0735 dB; measured differences 5e-5, 5e-4, -2e-5 dB
    assert [row["mfc_analytic_db"] for row in rows] == pytest.approx([-24.0707, -9.7010, -42.0735], abs=1e-4)
    assert [row["ratio_db"] for row in rows] == pytest.approx([-24.0707, -9.7005, -42.0735], abs=2e-4)


def test_fsmrac_rejection_is_amplitude_independent(tmp_path):
    """With wing rock off, FS-MRAC is linear time-varying: the ratio cannot depend on the amplitude."""
    rows = run_rejection(load_scenario(CONFIGS / "challenge.yaml"), tmp_path, workers=2, frequencies=(2.0,),
                         amplitudes=(100.0, 0.01))
    assert rows[0]["ratio_db"] == pytest.approx(rows[1]["ratio_db"], abs=1e-6)
    assert rows[0]["ratio_db"] == pytest.approx(-32.07, abs=0.02)  # the MFC: -9.70 dB at 2 rad/s


def test_fourier_study_numbers():
    table = fourier.errors(50.0, [10], [1.0, 3.0])
    assert table["least_squares"][0][0] == pytest.approx(25.0, rel=1e-6)  # T = window: a ramp is not periodic
    assert table["least_squares"][1][0] < 1e-8
    assert table["classical"][1][0] == pytest.approx(3.99, abs=0.01)


def test_analyze_cli_json_and_bounds(tmp_path):
    run = runner.invoke(app, ["run", str(CONFIGS / "challenge.yaml"), "--set", "duration=10", "--out", str(tmp_path),
                              "--no-plots", "--json"])
    assert run.exit_code == 0
    result = runner.invoke(app, ["analyze", str(CONFIGS / "challenge.yaml"), "--run", str(tmp_path / "challenge.h5"),
                                 "--out", str(tmp_path / "a"), "--json"])
    assert result.exit_code == 0, result.output
    report = json.loads(result.stdout)
    assert report["mfc_frequency"]["disturbance_to_roll_angle"]["peak_magnitude_db"] == pytest.approx(-9.70, abs=0.01)
    assert report["mfc_sampled_loop"]["stable"] is True
    bounds = report["lyapunov_bounds"]
    assert bounds["error_within_bound"] is True
    assert bounds["error_bound_4_32"] > 1e4 * bounds["measured_error_norm_max"]  # vacuous by orders of magnitude
    assert (tmp_path / "a" / "fig_2_5.png").exists() and (tmp_path / "a" / "fig_2_7.png").exists()
    bad = runner.invoke(app, ["analyze", str(CONFIGS / "mfc_challenge_step.yaml"), "--run", str(tmp_path / "missing.h5")])
    assert bad.exit_code == 2
