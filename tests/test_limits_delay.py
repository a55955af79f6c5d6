"""Actuator position and rate limits and pure transport delays."""

import math

import numpy as np
import pytest
from numpy.testing import assert_array_equal

from fsmrac_cli.errors import ConfigError
from fsmrac_cli.plant.actuator import ActuatorBlock
from fsmrac_cli.plant.limits import LimitedActuatorBlock
from fsmrac_cli.running import prepare, simulate
from fsmrac_cli.running import runner
from fsmrac_cli.simulation.delay import DelayedSensorBlock
from fsmrac_cli.simulation.standard import SensorBlock
from fsmrac_cli.storage import write_result

from conftest import make

QUIET_NOISE = {"noise": {"kind": "none"}}


def _blocks(scenario):
    return dict(prepare(scenario).blocks())


def test_zero_delay_and_no_limits_are_the_plain_blocks_and_bit_identical():
    plain = make(duration=2.0)
    zero = make(duration=2.0, delay={"measurement": 0.0, "command": 0.0},
                actuator={"limit_deg": None, "rate_limit_deg_s": None})
    blocks = _blocks(zero)
    assert type(blocks["act"]) is ActuatorBlock and type(blocks["sens"]) is SensorBlock
    a, b = simulate(plain), simulate(zero)
    assert set(a.signals) == set(b.signals)
    for name in a.signals:
        assert_array_equal(a.signals[name], b.signals[name])
    assert a.metrics == b.metrics


def test_limits_far_outside_the_motion_change_nothing():
    plain = simulate(make(duration=2.0))
    wide = simulate(make(duration=2.0, actuator={"limit_deg": 1e6, "rate_limit_deg_s": 1e9}))
    for name in plain.signals:
        np.testing.assert_allclose(wide.signals[name], plain.signals[name], rtol=0, atol=1e-13, err_msg=name)
    assert wide.metrics["saturated_fraction"] == 0.0


def test_position_and_rate_limits_hold_and_are_reported():
    result = simulate(make(duration=5.0, output={"decimate": 1},
                           actuator={"limit_deg": 2.0, "rate_limit_deg_s": 20.0}))
    s = result.signals
    assert np.max(np.abs(s["aileron"])) <= math.radians(2.0) * (1 + 1e-15)
    assert np.max(np.abs(s["aileron_rate"])) <= math.radians(20.0) * (1 + 1e-15)
    assert result.metrics["peak_aileron_rate_deg_s"] == pytest.approx(20.0, rel=1e-12)
    assert 0.05 < result.metrics["saturated_fraction"] < 1.0
    # the flag recorded every step and the metric count the same steps (the metric from the step before)
    assert result.metrics["saturated_fraction"] == pytest.approx(np.mean(s["aileron_saturated"]), abs=2e-4)
    commanded_beyond = np.abs(s["aileron_command"]) > math.radians(2.0)
    assert np.all(s["aileron_saturated"][1:][commanded_beyond[:-1]] == 1.0)
    # the servo sees the command clipped to the travel
    np.testing.assert_allclose(s["aileron_servo_command"], np.clip(s["aileron_command"], -math.radians(2.0),
                                                                   math.radians(2.0)), rtol=0, atol=0)


def test_a_stop_kills_the_rate_towards_it():
    result = simulate(make(duration=3.0, output={"decimate": 1}, actuator={"limit_deg": 1.0}))
    s = result.signals
    lim = math.radians(1.0)
    on_stop = np.abs(s["aileron"]) >= lim
    assert on_stop.any()
    assert np.all(s["aileron_rate"][on_stop] * np.sign(s["aileron"][on_stop]) <= 0.0)


def test_measurement_delay_is_exact_at_plant_step_resolution():
    d = 37
    h = 1e-4
    scenario = make(duration=1.0, output={"decimate": 1}, delay={"measurement": d * h}, **QUIET_NOISE)
    assert type(_blocks(scenario)["sens"]) is DelayedSensorBlock
    s = simulate(scenario).signals
    assert_array_equal(s["measured_roll_rate"][d:], s["roll_rate"][:-d])
    assert_array_equal(s["measured_roll_angle"][d:], s["roll_angle"][:-d])
    assert_array_equal(s["measured_roll_rate"][:d], np.full(d, s["roll_rate"][0]))


def test_command_delay_is_exact_and_zero_before_it():
    d = 25
    s = simulate(make(duration=1.0, output={"decimate": 1}, delay={"command": d * 1e-4})).signals
    assert_array_equal(s["aileron_servo_command"][d:], s["aileron_command"][:-d])
    assert_array_equal(s["aileron_servo_command"][:d], np.zeros(d))


@pytest.mark.parametrize("delay", [{"measurement": 0.0123}, {"command": 0.0123}])
def test_delays_carry_across_chunks_and_batches(monkeypatch, delay):
    scenario = make(duration=1.0, sample_time=1e-3, delay=delay)
    alone = simulate(scenario)
    monkeypatch.setattr(runner, "CHUNK_SAMPLES", 7)
    chunked = simulate(scenario)
    for name in alone.signals:
        assert_array_equal(chunked.signals[name], alone.signals[name])
    monkeypatch.undo()
    others = [make(duration=1.0, sample_time=1e-3, delay=delay, noise={"seed": seed}) for seed in (5, 6, 7)]
    batch = runner.simulate_batch([prepare(s) for s in [scenario, *others]])
    for name in alone.signals:
        assert_array_equal(batch[0].signals[name], alone.signals[name])


def test_a_delay_that_is_not_a_whole_number_of_plant_steps_is_an_error_with_the_fix():
    with pytest.raises(ConfigError) as info:
        make(delay={"measurement": 0.00015})
    assert ("delay.measurement: must be a whole number of plant steps (0.0001 s), got 0.00015 s. "
            "Fix: use 0.0001 or 0.0002, or a plant_step that divides it.") in str(info.value)
    with pytest.raises(ConfigError, match=r"delay.command: input should be greater than or equal to 0"):
        make(delay={"command": -1.0})


def test_limits_and_delay_recorded_in_the_run_file(tmp_path):
    from fsmrac_cli.storage import read_result

    result = simulate(make(duration=0.5, actuator={"limit_deg": 3.0}, delay={"command": 0.001}))
    data = read_result(write_result(result, tmp_path / "run.h5"))
    assert {"aileron_servo_command", "aileron_saturated", "aileron_rate"} <= set(data["signals"])
    assert data["metrics"]["saturated_fraction"] == pytest.approx(result.metrics["saturated_fraction"])
    assert data["metrics"]["peak_aileron_rate_deg_s"] > 0.0
