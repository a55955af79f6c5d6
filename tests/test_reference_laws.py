"""The NumPy reference implementations (tests/reference_laws.py) do what their sources say.

The compiled update rules are tested against these in tests/test_laws.py.
"""

import math

import numpy as np
import pytest

from reference_laws import (HistoryStack, WindowEstimate, dead_zone_step, e_modification_step, leakage_step,
                            projection_chowdhary, projection_lavretsky, projection_radius, projection_step, sigma_min)

RNG = np.random.default_rng(20261214)


@pytest.mark.parametrize("operator, form", [(projection_chowdhary, "chowdhary"), (projection_lavretsky, "lavretsky")])
def test_projection_inside_identity_on_boundary_tangent(operator, form):
    bound, eps = 2.0, 0.2
    y = RNG.normal(size=5)
    inside = 0.5 * RNG.normal(size=5) / 10
    np.testing.assert_array_equal(operator(inside, y, bound, eps), y)
    # on f = 1 an outward y is made tangent: theta' Proj = 0
    theta = RNG.normal(size=5)
    theta *= projection_radius(bound, eps, form) / np.linalg.norm(theta)
    outward = theta + 0.1 * RNG.normal(size=5)
    assert theta @ outward > 0
    assert abs(theta @ operator(theta, outward, bound, eps)) < 1e-12
    # an inward y is left alone anywhere
    np.testing.assert_array_equal(operator(theta, -outward, bound, eps), -outward)


def test_projection_radii():
    assert projection_radius(7.0, 0.1, "chowdhary") == pytest.approx(7.0 * math.sqrt(1.1))
    assert projection_radius(7.0, 0.1, "lavretsky") == 7.0


@pytest.mark.parametrize("form", ["chowdhary", "lavretsky"])
def test_projection_steps_never_leave_the_ball(form):
    bound, eps, w = 1.0, 0.1, np.zeros(4)
    radius = projection_radius(bound, eps, form)
    peak = 0.0
    for _ in range(2000):
        w = projection_step(w, RNG.normal(size=4) + 1.0, 1.0, gamma=50.0, dt=0.01, bound=bound, epsilon=eps, form=form)
        peak = max(peak, np.linalg.norm(w))
    assert radius * 0.99 < peak <= radius * (1 + 1e-12)


def test_e_modification_and_dead_zone_reduce_to_the_plain_step():
    w, beta = RNG.normal(size=3), RNG.normal(size=3)
    plain = leakage_step(w, beta, 0.3, 10.0, 0.0, 1e-3)
    np.testing.assert_array_equal(e_modification_step(w, beta, 0.3, 10.0, 0.0, 1e-3), plain)
    np.testing.assert_array_equal(dead_zone_step(w, beta, 0.3, 10.0, 0.0, 1e-3), plain)
    np.testing.assert_array_equal(dead_zone_step(w, beta, 0.3, 10.0, 0.31, 1e-3), w)
    # the exact leakage step: with beta s = 0 it decays as exp(-gamma sigma_e |s| dt)... of a held |s|
    decayed = leakage_step(w, 0 * beta, 0.0, 10.0, 2.0, 0.5)
    np.testing.assert_allclose(decayed, w * math.exp(-1.0), rtol=1e-15)


def test_history_stack_novelty_fill_and_swap_raise_sigma_min():
    stack = HistoryStack(n_basis=3, max_size=3, threshold=0.1)
    assert stack.offer([1.0, 0.0, 0.0], 1.0)
    assert not stack.offer([1.0, 0.01, 0.0], 1.0)          # not novel: 1 % change
    assert stack.offer([1.0, 1.0, 0.0], 2.0)
    assert not stack.offer([1.0, 1.0, 0.01], 2.0)          # novelty is against the last point only
    assert stack.offer([1.0, 1.0, 0.5], 2.0) and stack.size == 3
    before = sigma_min(stack.beta)
    assert stack.offer([0.0, 0.0, 1.0], 3.0)               # full: swapped in, sigma_min grows
    assert stack.size == 3 and sigma_min(stack.beta) > before
    assert not stack.offer([0.0, 0.0, 0.0], 0.0)           # no information in a zero vector
    # the recorded-data gradient vanishes at the weights that explain every point
    solution = np.linalg.lstsq(stack.beta.T, stack.delta, rcond=None)[0]
    np.testing.assert_allclose(stack.gradient(solution), 0.0, atol=1e-12)


def test_window_estimate_is_exact_for_a_constant_moment():
    """p' = L u + Delta with constant Delta and a ramp in u: the trapezoid window is exact."""
    dt, m, L, delta = 0.01, 5, 2.0, 0.7
    estimate = WindowEstimate(m, dt, L)
    out = []
    for k in range(21):
        t = k * dt
        u = 0.3 * t
        p = L * 0.15 * t * t + delta * t           # integral of L u + Delta
        got = estimate.sample(p, u, [1.0, t])
        if got is not None:
            out.append(got)
    assert len(out) == 4
    for beta_bar, target in out:
        assert target == pytest.approx(delta / L, rel=1e-9)
    np.testing.assert_allclose(out[0][0], [1.0, 0.025], rtol=1e-12)
