"""Design numbers of SPEC §3, computed from the config."""

import numpy as np
import pytest
from numpy.testing import assert_allclose

from fsmrac_cli.controllers import CONTROLLERS, DesignContext
from fsmrac_cli.design.lyapunov import lyapunov_p
from fsmrac_cli.design.mfc import design_mfc
from fsmrac_cli.design.models import (
    adaptive_reference_model, controllability_rank, mfc_reference_model, plant_matrices,
)
from fsmrac_cli.design.transfer import disturbance_to_roll_angle, noise_to_roll_angle
from fsmrac_cli.plant import ActuatorModel


DENOMINATOR = [1.0, 2506.591, 16549.448, 52176.969, 94206.705, 79056.942]


@pytest.fixture(scope="module")
def mfc():
    return design_mfc(50.0, 0.7, 0.4, 0.707, [0.1, 100, 1, 1, 1000, 1])


def test_plant_is_controllable():
    ap, bp, _ = plant_matrices(50.0, 0.7)
    assert controllability_rank(ap, bp) == 4


def test_mfc_reference_gains():
    ref = mfc_reference_model(50.0, 0.7, 0.4, 0.707)
    assert_allclose(ref.Kr[0], [0.5701, 0.16, 0.0159, 0.000226], rtol=2e-3, atol=1e-6)
    poles = np.sort_complex(np.linalg.eigvals(ref.Ar))
    expected = np.sort_complex(np.concatenate([np.roots([1, 2 * 0.707 * 0.4, 0.16]), np.roots([1, 70, 2500])]))
    assert_allclose(poles, expected, atol=1e-8)


def test_mfc_lqr_gain_matches_spec(mfc):
    assert_allclose(
        mfc.K[0], [20.87, 37.68, 5.62, 0.97, -20.30, -37.52, -5.60, -0.97, -31.62], atol=0.006
    )
    fast = np.min(np.real(mfc.closed_loop_poles))
    assert fast == pytest.approx(-2.49998e3, rel=1e-4)


def test_adaptive_reference_and_lyapunov():
    ref = adaptive_reference_model(0.4, 0.707)
    assert_allclose(ref.Kr[0], [0.5656, 0.16], rtol=1e-12)
    assert_allclose(ref.Br[:, 0], [0.16, 0.0], atol=1e-12)
    p = lyapunov_p(ref.Ar, np.diag([1000.0, 0.01]))
    assert_allclose(p, [[884.072224, 0.03125], [0.03125, 141.469231]], rtol=1e-6)
    assert_allclose(ref.Ar.T @ p + p @ ref.Ar, -np.diag([1000.0, 0.01]), atol=1e-9)


def test_disturbance_transfer_function_2_39(mfc):
    tf = disturbance_to_roll_angle(mfc, 50.0, 0.7)
    assert_allclose(tf.num, [1.0, 2506.591, 16549.448, 0.0], rtol=1e-6, atol=1e-6)
    assert_allclose(tf.den, DENOMINATOR, rtol=1e-6)
    # the thesis prints 3 significant figures (1.66e4 for 1.655e4)
    assert_allclose(tf.den, [1.0, 2507.0, 1.66e4, 5.22e4, 9.42e4, 7.91e4], rtol=4e-3)
    omega, peak = tf.peak()
    assert omega == pytest.approx(2.03, abs=0.03)
    assert peak == pytest.approx(-9.70, abs=0.05)
    # +20 dB/decade well below the peak (numerator ~ s), -40 dB/decade above it
    low = tf.magnitude_db([1e-3, 1e-2])
    high = tf.magnitude_db([30.0, 300.0])
    assert low[1] - low[0] == pytest.approx(20.0, abs=0.2)
    assert high[1] - high[0] == pytest.approx(-40.0, abs=1.5)


def test_noise_transfer_function_2_47(mfc):
    tf = noise_to_roll_angle(mfc, 50.0, 0.7)
    assert_allclose(tf.num, [-52176.969, -94206.705], rtol=1e-6)
    assert_allclose(tf.den, DENOMINATOR, rtol=1e-6)
    omega, peak = tf.peak()
    assert omega == pytest.approx(1.66, abs=0.03)
    assert peak == pytest.approx(2.80, abs=0.05)
    assert tf.magnitude_db([1e-3])[0] == pytest.approx(1.52, abs=0.02)
    high = tf.magnitude_db([20.0, 200.0])
    assert high[1] - high[0] == pytest.approx(-60.0, abs=1.5)


def test_controller_laws_from_registry():
    context = DesignContext(ActuatorModel(50.0, 0.7), 0.4, 0.707, 1e-3, 1e-4)
    fs = CONTROLLERS.get("fsmrac")
    law = fs.build(fs.config_model(leakage="gamma_sigma"), context)
    assert law.n_basis == 21
    assert law.report["leakage_rate"] == pytest.approx(20.0)
    assert law.leak_a == pytest.approx(np.exp(-20.0 * 1e-3), rel=1e-15)
    assert law.leak_c == pytest.approx(0.2 * (1 - np.exp(-0.02)) / 20.0, rel=1e-15)
    law = fs.build(fs.config_model(leakage="sigma"), context)
    assert law.report["leakage_rate"] == pytest.approx(100.0)
    mrac = CONTROLLERS.get("mrac")
    law = mrac.build(mrac.config_model(), context)
    assert law.n_basis == 5 and law.k_cmd == pytest.approx(0.16)
    assert (law.leak_a, law.leak_c) == (1.0, pytest.approx(10.0 * 1e-3))  # no leakage: forward Euler
