"""The kernel agrees with two independent implementations of the same algorithm
(fsmrac_cli/peers.py: a plain NumPy loop with exact trigonometry, and a
python-control nlsys closed loop), to rounding."""

import numpy as np
import pytest

from fsmrac_cli.running import prepare, simulate

from fsmrac_cli import peers

from conftest import CONTROLLERS, make


@pytest.mark.parametrize("controller, sample_time", [
    ("mfc", 1e-4), ("mfc", 3e-4),  # the ZOH MFC diverges near 1e-3 s (pole at -2500 rad/s)
    ("mrac", 1e-4), ("mrac", 1e-3), ("fsmrac", 1e-4), ("fsmrac", 1e-3),
])
def test_kernel_matches_numpy_loop(controller, sample_time):
    scenario = make(duration=0.6, sample_time=sample_time, controller=CONTROLLERS[controller],
                    output={"decimate": int(round(sample_time / 1e-4))})
    result = simulate(scenario)
    _, roll_angle = peers.numpy_loop(prepare(scenario))
    assert roll_angle.shape == result.signals["roll_angle"].shape
    np.testing.assert_allclose(result.signals["roll_angle"], roll_angle, rtol=0, atol=1e-12)


def test_kernel_matches_python_control_closed_loop():
    scenario = make(duration=0.3, sample_time=1e-3, output={"decimate": 10})
    result = simulate(scenario)
    _, roll_angle = peers.python_control_loop(prepare(scenario))
    np.testing.assert_allclose(result.signals["roll_angle"], roll_angle, rtol=0, atol=1e-12)


def test_sinusoidal_disturbance_by_rotation_matches_exact_sine():
    """The kernel rotates the sine phasor per half step; the peer calls sin()."""
    scenario = make(duration=1.0, disturbance={"kind": "sine", "amplitude": 0.5, "omega": 30.0, "phase_deg": 20.0},
                    controller=CONTROLLERS["mfc"], output={"decimate": 1})
    result = simulate(scenario)
    exact = prepare(scenario).disturbance.evaluate(result.signals["time"])
    np.testing.assert_allclose(result.signals["gust"], exact, rtol=0, atol=5e-13)  # 8192 rotations between re-anchorings
    _, roll_angle = peers.numpy_loop(prepare(scenario))
    np.testing.assert_allclose(result.signals["roll_angle"], roll_angle, rtol=0, atol=1e-12)
