"""Properties of the simulator that must hold whatever the numbers."""

import copy

import numpy as np
import pytest
from numpy.testing import assert_array_equal
from scipy.linalg import expm

from fsmrac_cli.design.models import plant_matrices
from fsmrac_cli.running import runner, simulate

import toy_laws
from conftest import CONTROLLERS, QUIET, make


def _rk4_error(h, duration=0.2, uc=0.3):
    """Largest state error of the engine's RK4 on the linear plant (no wing rock, no
    gust) under a constant aileron command, against expm."""
    ap, bp, _ = plant_matrices(50.0, 0.7)
    x0 = np.array([0.05, -0.02, 0.0, 0.0])
    quiet = {key: value for key, value in copy.deepcopy(QUIET).items() if key != "plant"}
    scenario = make(**quiet, duration=duration, plant_step=h, sample_time=h,
                    plant={"wing_rock": "none", "initial_roll_rate_deg": float(np.degrees(x0[0])),
                           "initial_roll_angle_deg": float(np.degrees(x0[1]))},
                    controller={"kind": "toy_constant", "value": uc}, output={"decimate": 1})
    result = simulate(scenario)
    s = result.signals
    x = np.array([s["roll_rate"][-1], s["roll_angle"][-1], s["aileron"][-1]])
    block = np.zeros((5, 5))
    block[:4, :4] = ap
    block[:4, 4] = (bp * uc)[:, 0]
    exact = (expm(block * duration) @ np.append(x0, 1.0))[:3]
    return np.max(np.abs(x - exact))


def test_rk4_is_fourth_order_against_expm():
    with toy_laws.registered():
        steps = np.array([1e-3, 5e-4, 2.5e-4])
        errors = np.array([_rk4_error(h) for h in steps])
    slope = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert slope == pytest.approx(4.0, abs=0.15)


@pytest.mark.parametrize("controller", sorted(CONTROLLERS))
def test_no_input_means_nothing_moves(controller):
    result = simulate(make(**copy.deepcopy(QUIET), command={"kind": "constant", "value_deg": 0.0},
                           controller=CONTROLLERS[controller]))
    for name in ("roll_rate", "roll_angle", "aileron", "adaptive_input"):
        assert np.all(result.signals[name] == 0.0), name
    if result.weights is not None:
        assert np.all(result.weights == 0.0)


@pytest.mark.parametrize("controller", sorted(CONTROLLERS))
def test_without_disturbance_the_plant_follows_the_reference(controller):
    """Step command, no wing rock, gust or noise.

    The adaptive designs ignore the actuator, so its lag is the only thing they
    can adapt to: FS-MRAC stays within 0.002 deg with weights below 1e-3, while
    the MRAC (no leakage) drifts its state-basis weights to about 3 and its error
    to about 0.12 deg (with gamma = 0 its error is 0.013 deg): measured, not a bug.
    """
    result = simulate(make(**copy.deepcopy(QUIET), duration=20.0, controller=CONTROLLERS[controller]))
    assert result.ok
    bound = {"mfc": 0.025, "mrac": 0.13, "fsmrac": 2e-3}[controller]
    assert result.metrics["max_error_deg"] < bound
    if controller == "fsmrac":
        assert np.max(np.abs(result.weights)) < 1e-3


@pytest.mark.parametrize("controller", sorted(CONTROLLERS))
def test_same_seed_gives_bit_identical_traces(controller):
    first = simulate(make(controller=CONTROLLERS[controller]))
    second = simulate(make(controller=CONTROLLERS[controller]))
    for name in first.signals:
        assert_array_equal(first.signals[name], second.signals[name])
    if first.weights is not None:
        assert_array_equal(first.weights, second.weights)
    np.testing.assert_equal(first.metrics, second.metrics)


def test_chunking_does_not_change_traces(monkeypatch):
    whole = simulate(make(controller=CONTROLLERS["fsmrac"]))
    monkeypatch.setattr(runner, "CHUNK_SAMPLES", 777)
    pieces = simulate(make(controller=CONTROLLERS["fsmrac"]))
    for name in whole.signals:
        assert_array_equal(whole.signals[name], pieces.signals[name])
    assert_array_equal(whole.weights, pieces.weights)


def test_different_seeds_give_different_gust_and_noise():
    a = simulate(make())
    b = simulate(make(disturbance={"seed": 7}))
    c = simulate(make(noise={"seed": 7}))
    assert np.max(np.abs(a.signals["gust"] - b.signals["gust"])) > 1e-2
    assert_array_equal(a.signals["gust"], c.signals["gust"])
    noise_a = a.signals["measured_roll_rate"] - a.signals["roll_rate"]
    noise_c = c.signals["measured_roll_rate"] - c.signals["roll_rate"]
    assert not np.allclose(noise_a, noise_c)


def test_gust_does_not_depend_on_sample_time_or_duration():
    fast = simulate(make(output={"decimate": 100}))
    slow = simulate(make(sample_time=1e-2, output={"decimate": 100}))
    longer = simulate(make(duration=8.0, output={"decimate": 100}))
    assert_array_equal(fast.signals["time"], slow.signals["time"])
    assert_array_equal(fast.signals["gust"], slow.signals["gust"])
    assert_array_equal(fast.signals["gust"], longer.signals["gust"][: fast.signals["gust"].size])


def test_gust_peak_is_scaled_over_its_window():
    result = simulate(make(duration=50.0, controller={"kind": "mfc"}, output={"decimate": 1}))
    assert np.max(np.abs(result.signals["gust"])) == pytest.approx(np.radians(15.0), rel=1e-3)


def test_metrics_are_computed_on_every_step():
    result = simulate(make(output={"decimate": 1}))
    s = result.signals
    error = np.degrees(s["roll_angle"] - s["reference_roll_angle"])
    assert result.metrics["rms_error_deg"] == pytest.approx(np.sqrt(np.mean(error**2)), rel=1e-12)
    assert result.metrics["max_error_deg"] == pytest.approx(np.max(np.abs(error)), rel=1e-12)
    assert result.metrics["rms_aileron_deg"] == pytest.approx(np.degrees(np.sqrt(np.mean(s["aileron"] ** 2))), rel=1e-12)
    estimation = s["adaptive_input"] - s["wing_rock"] - s["gust"]
    assert result.metrics["rms_estimation_error"] == pytest.approx(np.sqrt(np.mean(estimation**2)), rel=1e-12)
    assert result.metrics["final_weight_norm"] == pytest.approx(np.linalg.norm(result.weights[-1]), rel=1e-12)


def test_decimation_keeps_metrics_and_subsamples_traces():
    full = simulate(make(output={"decimate": 1}))
    thin = simulate(make(output={"decimate": 37}))
    np.testing.assert_equal(thin.metrics, full.metrics)
    assert_array_equal(thin.signals["roll_angle"], full.signals["roll_angle"][::37])


def test_as_written_leakage_diverges_and_is_recorded():
    result = simulate(make(controller={"kind": "fsmrac", "leakage": "gamma_sigma"}))
    assert result.status == "diverged"
    assert 0.4 < result.diverged_at < 3.0
    assert result.divergence_reason.startswith("|aileron| > simulation.max_aileron_deg")
    assert result.signals["time"][-1] <= result.diverged_at


def test_divergence_bound_is_configurable():
    result = simulate(make(controller={"kind": "mrac"}, simulation={"max_roll_angle_deg": 1.0}))
    assert result.status == "diverged"
    assert np.all(np.abs(np.degrees(result.signals["roll_angle"])) <= 1.0)
