"""``simulation.integrator``: classic RK4 (default) or explicit Euler at the plant step."""

import copy

import numpy as np
import pytest

from fsmrac_cli.config import load_scenario
from fsmrac_cli.errors import ConfigError
from fsmrac_cli.plant.delta_wing import evaluate_terms
from fsmrac_cli.running import runner, simulate

import toy_laws
from conftest import QUIET, ROOT, make


def _euler_reference(scenario, kp, kd, r):
    """The closed loop of toy_pd (sampled every m plant steps, held) on the wing-rock plant and the
    second-order actuator, integrated by NumPy with x+ = x + h f(x): the trace at every plant step."""
    prepared = runner.prepare(scenario)
    plant, act = prepared.plant, prepared.actuator
    h, m, n_steps = scenario.plant_step, scenario.steps_per_sample, scenario.n_steps
    w2, two_zw = act.omega * act.omega, 2.0 * act.zeta * act.omega
    p, phi = plant.initial_state
    u = du = uc = 0.0
    trace = np.zeros((n_steps + 1, 3))
    for n in range(n_steps + 1):
        if n % m == 0:
            uc = kp * (r - phi) - kd * p
        trace[n] = p, phi, u
        delta = evaluate_terms(plant.terms, plant.weights, p, phi)
        dp, dphi, dd = plant.control_effectiveness * u + delta, p, w2 * (uc - u) - two_zw * du
        p, phi, u, du = p + h * dp, phi + h * dphi, u + h * du, du + h * dd
    return trace


def _scenario(integrator):
    quiet = {key: value for key, value in copy.deepcopy(QUIET).items() if key != "plant"}
    return make(**quiet, duration=0.5, sample_time=2e-4, plant={"initial_roll_angle_deg": 3.0},
                command={"kind": "constant", "value_deg": 5.0}, controller={"kind": "toy_pd", "kp": 4.0, "kd": 3.0},
                simulation={"integrator": integrator}, output={"decimate": 1})


def test_euler_matches_a_numpy_euler_reference():
    with toy_laws.registered():
        scenario = _scenario("euler")
        result = simulate(scenario)
        reference = _euler_reference(scenario, 4.0, 3.0, np.radians(5.0))
    assert result.ok
    got = np.column_stack([result.signals[name] for name in ("roll_rate", "roll_angle", "aileron")])
    assert got.shape == reference.shape == (5001, 3)
    np.testing.assert_allclose(got, reference, rtol=0, atol=1e-12)
    # the aileron really moved and the wing rock really acted: the comparison is not of zeros
    assert np.max(np.abs(reference[:, 2])) > 0.05


def test_euler_is_its_own_kernel_and_differs_from_rk4_at_first_order():
    with toy_laws.registered():
        euler, rk4 = simulate(_scenario("euler")), simulate(_scenario("rk4"))
    assert euler.code_hash != rk4.code_hash
    gap = np.max(np.abs(euler.signals["roll_angle"] - rk4.signals["roll_angle"]))
    # the local error of Euler is O(h^2) per step, ~O(h) over the run: far above rounding, far below the motion
    assert 1e-9 < gap < 1e-3


def test_rk4_is_the_default_and_unchanged():
    base = make(duration=0.5)
    assert base.simulation.integrator == "rk4"
    explicit = simulate(make(duration=0.5, simulation={"integrator": "rk4"}))
    np.testing.assert_array_equal(simulate(base).signals["roll_angle"], explicit.signals["roll_angle"])


def test_unknown_integrator_is_refused_with_the_field_and_the_fix():
    with pytest.raises(ConfigError) as info:
        load_scenario(ROOT / "configs" / "challenge.yaml", ["simulation.integrator=rk45"])
    assert str(info.value) == (f"{ROOT / 'configs' / 'challenge.yaml'}: simulation.integrator: input should be "
                               "'rk4' or 'euler', got 'rk45'. Fix: use one of 'rk4' or 'euler'.")
