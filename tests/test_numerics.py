"""The SciPy-free numerics agree with SciPy and python-control."""

import numpy as np
import pytest
import scipy.linalg
import scipy.signal
from numpy.testing import assert_allclose

from fsmrac_cli.design.linalg import expm, solve_lyapunov
from fsmrac_cli.design.models import ackermann, plant_matrices, second_order_poles
from fsmrac_cli.signals.filters import butterworth_sos, sosfilt


def test_expm_matches_scipy():
    rng = np.random.default_rng(0)
    ap, _, _ = plant_matrices(50.0, 0.7)
    for a in (ap * 1e-4, ap * 1e-2, ap, rng.standard_normal((6, 6))):
        assert_allclose(expm(a), scipy.linalg.expm(a), rtol=1e-12, atol=1e-13)


def test_lyapunov_matches_scipy():
    a = np.array([[-0.5656, -0.16], [1.0, 0.0]])
    q = -np.diag([1000.0, 0.01])
    assert_allclose(solve_lyapunov(a.T, q), scipy.linalg.solve_continuous_lyapunov(a.T, q), rtol=1e-10, atol=1e-12)


def test_ackermann_matches_python_control():
    import control

    ap, bp, _ = plant_matrices(50.0, 0.7)
    poles = np.concatenate([second_order_poles(0.4, 0.707), second_order_poles(50.0, 0.7)])
    assert_allclose(ackermann(ap, bp, poles), np.atleast_2d(control.acker(ap, bp, poles)), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("order", [1, 2, 3, 4])
@pytest.mark.parametrize("shape", ["lowpass", "bandpass"])
def test_butterworth_and_sosfilt_match_scipy(order, shape):
    fs = 100.0
    band = 1.0 / (2 * np.pi) if shape == "lowpass" else (0.5 / (2 * np.pi), 2.0 / (2 * np.pi))
    ours = butterworth_sos(order, band, fs, shape)
    theirs = scipy.signal.butter(order, band, btype=shape, fs=fs, output="sos")
    x = np.random.default_rng(1).standard_normal(4000)
    assert_allclose(sosfilt(ours, x), scipy.signal.sosfilt(theirs, x), rtol=1e-6, atol=1e-10)
    w, h_ours = scipy.signal.sosfreqz(ours, worN=512, fs=fs)
    _, h_theirs = scipy.signal.sosfreqz(theirs, worN=512, fs=fs)
    assert_allclose(np.abs(h_ours), np.abs(h_theirs), atol=1e-10)
