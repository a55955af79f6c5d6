"""Command-activity metrics of every run (issue 16): RMS and peak command rate, RMS(uc - u),
saturated fraction; from the engine through the run file to the sweep rows."""

import math

import numpy as np
import pytest

from fsmrac_cli.running import simulate
from fsmrac_cli.simulation.metrics import METRICS, SUMMARY_METRICS
from fsmrac_cli.storage import read_result, write_result
from fsmrac_cli.sweep.execute import read_row

from conftest import make

NEW = ("rms_command_rate_deg_s", "max_command_rate_deg_s", "rms_command_gap_deg", "saturated_fraction")


def _expected(result, m: int):
    """The metrics recomputed from the every-step record: uc held over a sample, its rate the
    difference quotient over the sample time at the sample instants (uc = 0 before t = 0)."""
    s = result.signals
    uc, u = s["aileron_command"], s["aileron"]
    dt = result.scenario.sample_time
    rate = np.diff(np.concatenate(([0.0], uc))) / dt
    assert np.all(rate[1:][np.arange(1, uc.size) % m != 0] == 0.0)  # held between samples
    count = uc.size
    return {"rms_command_rate_deg_s": math.degrees(math.sqrt(np.sum(rate ** 2) * m / count)),
            "max_command_rate_deg_s": math.degrees(np.max(np.abs(rate))),
            "rms_command_gap_deg": math.degrees(math.sqrt(np.mean((uc - u) ** 2)))}


@pytest.mark.parametrize("sample_time", [1e-4, 1e-3])
def test_activity_metrics_match_the_record(sample_time):
    m = round(sample_time / 1e-4)
    result = simulate(make(duration=2.0, sample_time=sample_time, output={"decimate": 1}))
    assert result.status == "ok"
    expected = _expected(result, m)
    for name, value in expected.items():
        assert result.metrics[name] == pytest.approx(value, rel=1e-9), name
    assert result.metrics["saturated_fraction"] == 0.0  # no limits
    # the noise drives the command: thousands of deg/s at the thesis's 1e-4 s, far less at 1e-3 s
    assert result.metrics["rms_command_rate_deg_s"] > 100.0
    assert result.metrics["max_command_rate_deg_s"] >= result.metrics["rms_command_rate_deg_s"]


def test_the_rate_is_lower_with_a_slower_sample():
    fast = simulate(make(duration=2.0)).metrics["rms_command_rate_deg_s"]
    slow = simulate(make(duration=2.0, sample_time=1e-3)).metrics["rms_command_rate_deg_s"]
    assert slow < 0.5 * fast


def test_saturated_fraction_with_limits_and_the_gap_grows():
    free = simulate(make(duration=5.0, output={"decimate": 1}))
    limited = simulate(make(duration=5.0, output={"decimate": 1},
                            actuator={"limit_deg": 2.0, "rate_limit_deg_s": 20.0}))
    fraction = limited.metrics["saturated_fraction"]
    assert 0.05 < fraction < 1.0
    assert fraction == pytest.approx(np.mean(limited.signals["aileron_saturated"]), abs=2e-4)
    assert limited.metrics["rms_command_gap_deg"] > free.metrics["rms_command_gap_deg"]
    assert limited.metrics["rms_command_gap_deg"] == pytest.approx(_expected(limited, 1)["rms_command_gap_deg"],
                                                                   rel=1e-9)


def test_new_metrics_are_listed_stored_and_in_the_sweep_row(tmp_path):
    assert set(NEW) <= set(METRICS) and set(NEW) <= set(SUMMARY_METRICS)
    assert METRICS["rms_command_rate_deg_s"][0] == "deg/s" and METRICS["saturated_fraction"][0] == "1"
    result = simulate(make(duration=1.0))
    path = tmp_path / "run.h5"
    write_result(result, path)
    stored = read_result(path)["metrics"]
    row = read_row(path)
    for name in NEW:
        assert stored[name] == pytest.approx(result.metrics[name], rel=1e-12), name
        assert row[name] == pytest.approx(result.metrics[name], rel=1e-12), name
