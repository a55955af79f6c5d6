"""The kernel agrees with two independent implementations of the same algorithm
(fsmrac_cli/peers.py: a plain NumPy loop with exact trigonometry, and a
python-control nlsys closed loop), to rounding; and so does the bench's C loop of equal work."""

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from fsmrac_cli.running import prepare, simulate

from fsmrac_cli import peers

from conftest import CONTROLLERS, make

ROOT = Path(__file__).resolve().parents[1]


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


@pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler")
@pytest.mark.parametrize("extra, stop", [([], -1), (["controller.leakage=gamma_sigma"], 4522)])
def test_the_c_loop_of_equal_work_computes_what_the_kernel_computes(extra, stop):
    """benchmarks/c_loop.c's fsmrac_loop_full, the bench's reference of equal work (issue 18): the
    kernel's record, weights and metrics from the same inputs, and its stop at the same step (the
    as-printed leakage passes the aileron bound at 0.4522 s)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import bench

    scenario, prepared, once = bench.c_full_loop(bench.c_library(), ["duration=5", *extra])
    _, c_stop, sums, record, weights = once()
    result = simulate(scenario, prepared=prepared)
    assert c_stop == stop and (result.diverged_at is None if stop < 0 else
                               result.diverged_at == pytest.approx(stop * scenario.plant_step, abs=1e-12))
    rows = result.signals["time"].size
    for column, name in enumerate(result.signals):
        np.testing.assert_allclose(record[:rows, column], result.signals[name], rtol=0, atol=1e-15, err_msg=name)
    np.testing.assert_allclose(weights[:rows], result.weights, rtol=0, atol=1e-15)
    degrees = 180.0 / np.pi
    assert result.metrics["rms_error_deg"] == pytest.approx(np.sqrt(sums[0] / sums[4]) * degrees, rel=1e-12)
    assert result.metrics["max_error_deg"] == pytest.approx(sums[1] * degrees, rel=1e-12)
    assert result.metrics["max_weight_norm"] == pytest.approx(np.sqrt(sums[6]), rel=1e-12)
    assert result.metrics["max_aileron_deg"] == pytest.approx(sums[5] * degrees, rel=1e-12)
