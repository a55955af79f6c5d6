"""Margins: bisection brackets on simulations, and the linear predictions."""

import json
import math

import numpy as np
import pytest
from typer.testing import CliRunner

from fsmrac_cli.analysis.linear_margins import (
    _adaptive_loop, closed_loop_stable, exact_delay_margin, linear_predictions, pade,
)
from fsmrac_cli.analysis.margins import MarginSpec, _Search, measure_margins
from fsmrac_cli.cli import app
from fsmrac_cli.config import load_scenario
from fsmrac_cli.running import simulate

from conftest import CONFIGS


def _drive(spec, acceptable):
    search = _Search(spec, spec.nominal)
    while True:
        values = search.proposals(2)
        if not values:
            return search
        search.update([(v, acceptable(v), {"status": "ok" if acceptable(v) else "diverged",
                                             "diverged_at": 1.0, "rms_error_deg": 0.0}) for v in values])


@pytest.mark.parametrize("switch", [0.37, 3.7, 70.0])
def test_bisection_brackets_the_switch_to_two_percent(switch):
    spec = MarginSpec("x", "x", "-", 0.1, 0.2, 1e3, +1, lambda v: [])
    search = _drive(spec, lambda v: v < switch)
    assert search.good < switch <= search.bad
    assert search.bad / search.good <= 1.02


def test_downward_and_quantised_searches_bracket_the_switch():
    down = _drive(MarginSpec("y", "y", "-", 50.0, 25.0, 0.05, -1, lambda v: []), lambda v: v > 1.234)
    assert down.bad < 1.234 < down.good and down.good / down.bad <= 1.02
    step = 1e-4
    quantised = _drive(MarginSpec("d", "d", "s", 0.0, step, 1.0, +1, lambda v: [], quantum=step), lambda v: v < 0.0123)
    assert quantised.good < 0.0123 <= quantised.bad
    width = quantised.bad - quantised.good
    assert width <= 0.02 * quantised.bad + 1e-15 or width == pytest.approx(step)
    assert round(quantised.good / step) * step == pytest.approx(quantised.good, abs=1e-15)
    never = _drive(MarginSpec("z", "z", "-", 1.0, 2.0, 100.0, +1, lambda v: []), lambda v: True)
    assert never.bad is None and "search limit 100" in never.report(None)["note"]


def test_mfc_sample_time_bracket_contains_the_switch_and_the_linear_prediction():
    scenario = load_scenario(CONFIGS / "mfc_challenge_step.yaml", ["duration=10.0", "output.plots=false"])
    report = measure_margins(scenario, workers=1, only=["sample_time"])
    margin = report["margins"]["sample_time"]
    low, high = margin["bracket"]
    assert high - low == pytest.approx(scenario.plant_step)
    threshold = 2.0 * report["nominal"]["rms_error_deg"]
    at_low = simulate(load_scenario(CONFIGS / "mfc_challenge_step.yaml", ["duration=10.0", f"sample_time={low}"]))
    at_high = simulate(load_scenario(CONFIGS / "mfc_challenge_step.yaml", ["duration=10.0", f"sample_time={high}"]))
    assert at_low.status == "ok" and at_low.metrics["rms_error_deg"] <= threshold
    assert at_high.status == "diverged" or at_high.metrics["rms_error_deg"] > threshold
    # the ZOH-sampled 9-state loop: 0.821 ms, inside the measured bracket
    predicted = margin["linear_prediction"]["value"]
    assert predicted == pytest.approx(8.209e-4, rel=1e-3)
    assert low <= predicted <= high


def test_exact_delay_margin_agrees_with_a_pade_closed_loop():
    from fsmrac_cli.running import design_law

    scenario = load_scenario(CONFIGS / "challenge.yaml")
    a, b, c = _adaptive_loop(scenario, design_law(scenario))
    tau = exact_delay_margin(a, b, c)["delay_margin"]
    assert tau == pytest.approx(0.041673, rel=1e-4)

    def with_delay(delay):
        ad, bd, cd, dd = pade(10, delay)
        n, m = a.shape[0], ad.shape[0]
        cl = np.zeros((n + m, n + m))
        # u = -(Cd z + Dd y), z' = Ad z + Bd y, y = C x
        cl[:n, :n] = a - b @ (dd @ c)
        cl[:n, n:] = -b @ cd
        cl[n:, :n] = bd @ c
        cl[n:, n:] = ad
        return closed_loop_stable(cl)
    assert with_delay(0.99 * tau) and not with_delay(1.01 * tau)


def test_linear_predictions_of_the_three_thesis_laws():
    mfc = linear_predictions(load_scenario(CONFIGS / "mfc_challenge_step.yaml"))
    assert mfc["delay_command"]["value"] == pytest.approx(6.5549e-4, rel=1e-3)
    assert mfc["sample_time"]["value"] == pytest.approx(8.209e-4, rel=1e-3)
    mrac = linear_predictions(load_scenario(CONFIGS / "mrac_challenge_step.yaml"))
    assert mrac["delay_measurement"]["value"] == pytest.approx(1.8123, rel=1e-3)
    assert mrac["effectiveness_down"]["value"] is None  # a PD loop on a double integrator: any gain > 0
    fsmrac = linear_predictions(load_scenario(CONFIGS / "challenge.yaml"))
    assert fsmrac["effectiveness_up"]["value"] == pytest.approx(2.385, rel=1e-3)
    assert fsmrac["actuator_omega"]["value"] == pytest.approx(17.26, rel=1e-3)


def test_margins_cli_json(tmp_path):
    out = CliRunner().invoke(app, ["margins", str(CONFIGS / "mfc_challenge_step.yaml"), "--set", "duration=5.0",
                                   "--markdown", str(tmp_path / "m.md"), "--only", "sample_time", "--workers", "1", "--json"])
    assert out.exit_code == 0, out.output
    report = json.loads(out.output)
    assert list(report["margins"]) == ["sample_time"]
    assert report["criterion"] == "no divergence and RMS error <= 2 x the nominal run's"
    margin = report["margins"]["sample_time"]
    assert margin["bracket"][0] < margin["bracket"][1] and margin["runs"] >= 3
    assert math.isfinite(report["nominal"]["rms_error_deg"])
    text = (tmp_path / "m.md").read_text()
    assert "### mfc_challenge_step (mfc)" in text and "| sample_time | s | 0.0001 | [" in text


def test_margins_over_a_sweep_file(tmp_path):
    sweep = tmp_path / "gamma.yaml"
    sweep.write_text(f"base: {CONFIGS / 'challenge.yaml'}\n"
                     "grid:\n  controller: [{kind: mrac}]\n  controller.gamma: [0.1, 1.0]\n"
                     "set: {duration: 10.0}\n")
    out = CliRunner().invoke(app, ["margins", str(sweep), "--only", "sample_time", "--workers", "1",
                                   "--out", str(tmp_path / "out")])
    assert out.exit_code == 0, out.output
    report = json.loads((tmp_path / "out" / "margins.json").read_text())
    assert [p["point"] for p in report["points"]] == [
        {"controller": "mrac", "controller.gamma": "0.1"}, {"controller": "mrac", "controller.gamma": "1"}]
    assert [p["values"]["controller.gamma"] for p in report["points"]] == [0.1, 1.0]
    for p in report["points"]:
        low, high = p["margins"]["sample_time"]["bracket"]
        assert low < high
    assert (tmp_path / "out" / "sample_time.png").stat().st_size > 10_000
