"""The field's adaptive laws (issue 9): each is what it claims.

- reductions: e-modification with sigma_e = 0, a dead zone of 0, a projection
  bound never reached, concurrent learning with an empty stack and the PD +
  inversion law with the reference model's own gains give the plain law's
  trace exactly;
- the compiled rules against the NumPy references of tests/reference_laws.py,
  replayed on the recorded signals (every plant step a sample, so every row of
  the record is a sample instant);
- projection: |W| never exceeds the radius at any sample, over random runs;
- concurrent learning on Chowdhary's wing-rock set-up: the weights converge.
"""

import copy
import math

import numpy as np
import pytest

from fsmrac_cli.config import load_scenario
from fsmrac_cli.controllers.rbf import RbfBasisConfig, rbf_features
from fsmrac_cli.design.models import adaptive_reference_model
from fsmrac_cli.errors import ConfigError
from fsmrac_cli.running import simulate

from conftest import CONFIGS, make
from reference_laws import (HistoryStack, WindowEstimate, dead_zone_step, e_modification_step, projection_radius,
                            projection_step)

STATE = {"kind": "adaptive", "gamma": 10.0, "basis": ["state"]}
W_STAR = np.array([0.8, 0.2314, 0.6918, -0.6245, 0.0095, 0.0214])


def _traces_equal(a, b):
    assert a.status == b.status
    for name in b.signals:
        np.testing.assert_array_equal(a.signals[name], b.signals[name], err_msg=name)
    np.testing.assert_array_equal(a.weights, b.weights)


@pytest.fixture(scope="module")
def plain():
    return simulate(make(duration=3.0, controller={"kind": "mrac"}))


@pytest.mark.parametrize("update", [
    {"kind": "sigma"},
    {"kind": "e_modification", "sigma_e": 0.0},
    {"kind": "e_modification", "sigma_e": 0.0, "on": "error"},
    {"kind": "dead_zone", "threshold": 0.0},
    {"kind": "projection", "bound": 1.0e6},
    {"kind": "concurrent_learning", "max_size": 0},
], ids=lambda u: "-".join(str(v) for v in u.values()))
def test_reductions_give_the_plain_trace_exactly(plain, update):
    _traces_equal(simulate(make(duration=3.0, controller={**STATE, "update": update})), plain)


def test_pd_inversion_with_the_reference_gains_is_the_thesis_law(plain):
    kr = adaptive_reference_model(0.4, 0.707).Kr[0]
    nominal = {"kind": "pd_inversion", "Kp": float(kr[1]), "Kd": float(kr[0]), "Q": [1000.0, 0.01]}
    _traces_equal(simulate(make(duration=3.0, controller={**STATE, "nominal": nominal})), plain)


def test_pd_inversion_design_numbers():
    scenario = load_scenario(CONFIGS / "laws" / "chowdhary_cl.yaml")
    from fsmrac_cli.api import design_summary

    design = design_summary(scenario)
    # A'P + PA + I = 0 with A = [[0, 1], [-1.5, -1.3]] in Chowdhary's [phi, p] order; ours is [p, phi]
    np.testing.assert_allclose(design["P"], [[0.641025641, 1 / 3], [1 / 3, 1.394871795]], rtol=1e-8)
    np.testing.assert_allclose(design["PB"], [0.641025641, 1 / 3], rtol=1e-8)
    np.testing.assert_allclose(design["error_poles_real"], [-0.65, -0.65], rtol=1e-12)


# ---------------------------------------------------------------------------
# compiled rules against the NumPy references, replayed on the record
# ---------------------------------------------------------------------------
def _every_sample(controller, duration=1.0, **changes):
    """A run whose record holds every sample (sample time = plant step = 1 ms, decimate 1)."""
    scenario = make(duration=duration, plant_step=1e-3, sample_time=1e-3, output={"decimate": 1, "plots": False},
                    controller=controller, **changes)
    result = simulate(scenario)
    assert result.ok
    sig = {k: np.asarray(v) for k, v in result.signals.items()}
    pb = np.asarray(result.design["PB"])
    e_p = sig["measured_roll_rate"] - sig["reference_roll_rate"]
    e_phi = sig["measured_roll_angle"] - sig["reference_roll_angle"]
    return result, sig, e_p * pb[0] + e_phi * pb[1], np.hypot(e_p, e_phi)


def _state_basis(sig):
    phi, p = sig["measured_roll_angle"], sig["measured_roll_rate"]
    return np.column_stack([phi, p, np.abs(phi) * p, np.abs(p) * p, p * p * p])


def _replay(result, betas, step):
    w = np.zeros(result.weights.shape[1])
    worst = 0.0
    for k in range(len(betas)):
        w = step(k, w, betas[k])
        worst = max(worst, float(np.max(np.abs(w - result.weights[k]))))
    return worst


@pytest.mark.parametrize("on", ["s", "error"])
def test_e_modification_against_reference(on):
    result, sig, s, e = _every_sample({**STATE, "gamma": 50.0, "update": {"kind": "e_modification", "sigma_e": 5.0,
                                                                          "on": on}})
    betas = _state_basis(sig)
    worst = _replay(result, betas, lambda k, w, b: e_modification_step(w, b, s[k], 50.0, 5.0, 1e-3,
                                                                       None if on == "s" else e[k]))
    assert worst < 1e-12 * max(1.0, np.max(np.abs(result.weights)))
    assert np.max(np.abs(result.weights)) > 1e-3  # it adapted


def test_dead_zone_against_reference():
    result, sig, s, _ = _every_sample({**STATE, "gamma": 50.0, "update": {"kind": "dead_zone", "threshold": 7.0}})
    frozen = np.abs(s) < 7.0
    assert 0.05 < frozen.mean() < 0.95  # both regimes occur
    worst = _replay(result, _state_basis(sig), lambda k, w, b: dead_zone_step(w, b, s[k], 50.0, 7.0, 1e-3))
    assert worst < 1e-12 * max(1.0, np.max(np.abs(result.weights)))


@pytest.mark.parametrize("form", ["chowdhary", "lavretsky"])
def test_projection_against_reference(form):
    update = {"kind": "projection", "bound": 0.05, "epsilon": 0.2, "form": form}
    result, sig, s, _ = _every_sample({**STATE, "gamma": 200.0, "update": update})
    radius = projection_radius(0.05, 0.2, form)
    assert np.max(np.linalg.norm(result.weights, axis=1)) > 0.95 * radius  # the bound is active
    worst = _replay(result, _state_basis(sig),
                    lambda k, w, b: projection_step(w, b, s[k], 200.0, 1e-3, 0.05, 0.2, form))
    assert worst < 1e-10


def test_projection_bound_holds_at_every_sample_over_random_runs():
    rng = np.random.default_rng(9)
    for trial in range(6):
        form = ("chowdhary", "lavretsky")[trial % 2]
        bound, eps, gamma = rng.uniform(0.02, 0.3), rng.uniform(0.05, 0.5), rng.uniform(50.0, 500.0)
        seed = int(rng.integers(0, 1000))
        result, *_ = _every_sample({**STATE, "gamma": gamma, "update": {"kind": "projection", "bound": bound,
                                                                       "epsilon": eps, "form": form}},
                                   duration=2.0, disturbance={"kind": "filtered_gust", "seed": seed},
                                   noise={"kind": "gaussian", "variance": 1e-4, "seed": seed + 1})
        norms = np.linalg.norm(result.weights, axis=1)
        radius = bound * math.sqrt(1 + eps) if form == "chowdhary" else bound
        assert norms.max() <= radius * (1 + 1e-12), (trial, norms.max(), radius)
        assert norms.max() > 0.9 * radius, "the bound must be reached for the property to mean anything"


def test_concurrent_learning_against_reference():
    update = {"kind": "concurrent_learning", "gamma_cl": 5.0, "max_size": 6, "threshold": 0.05, "window": 0.02}
    result, sig, s, _ = _every_sample({**STATE, "gamma": 10.0, "update": update}, duration=3.0)
    betas = _state_basis(sig)
    stack = HistoryStack(5, 6, 0.05)
    window = WindowEstimate(20, 1e-3, 1.0)
    sizes = []

    def step(k, w, beta):
        w = w + 10.0 * 1e-3 * (beta * s[k]) + 1e-3 * 5.0 * stack.gradient(w)
        got = window.sample(sig["measured_roll_rate"][k], sig["aileron"][k], beta)
        if got is not None:
            stack.offer(*got)
        sizes.append(stack.size)
        return w

    worst = _replay(result, betas, step)
    assert worst < 1e-9 * max(1.0, np.max(np.abs(result.weights)))
    np.testing.assert_array_equal(sig["stack_size"], sizes)
    assert sizes[-1] == 6  # the stack filled (and then swapped)


def test_rbf_basis_compiled_equals_numpy():
    config = {"kind": "rbf", "grid": {"phi": [-0.2, 0.2, 3], "p": [-0.1, 0.1, 3]}, "width": [0.2, 0.1], "bias": True}
    # with rbf_emod.yaml's update: the same structure as that config's (sizes are data), no kernel of its own
    result, sig, *_ = _every_sample({"kind": "adaptive", "gamma": 0.01, "basis": [config],
                                     "update": {"kind": "e_modification", "sigma_e": 1.0}})
    rbf = RbfBasisConfig(**config)
    betas = rbf_features(sig["measured_roll_angle"], sig["measured_roll_rate"], rbf.centre_array(), rbf.width_pair(),
                         True)
    assert result.basis_labels == rbf.labels()
    previous = np.vstack([np.zeros(betas.shape[1]), result.weights[:-1]])
    np.testing.assert_allclose(sig["adaptive_input"], np.sum(previous * betas, axis=1), rtol=1e-12, atol=1e-15)


def test_combined_basis_concatenates_parts():
    result = simulate(make(duration=1.0, controller={"kind": "adaptive", "gamma": 0.05,
                                                     "basis": ["bias", "state", {"kind": "fourier", "N": 2, "T": 200}]}))
    assert result.ok
    assert result.basis_labels == ("1", "phi", "p", "|phi| p", "|p| p", "p^3", "1", "cos1", "cos2", "sin1", "sin2")


# ---------------------------------------------------------------------------
# concurrent learning does what it is for (Chowdhary's set-up)
# ---------------------------------------------------------------------------
def test_concurrent_learning_converges_where_plain_mrac_does_not():
    """Measured: plain MRAC ends with |W - W*| = 1.19 (LITERATURE.md: about 0.8 in Chowdhary's own set-up,
    whose reference model starts at the plant state); concurrent learning ends at 0.007 (0.6 % of |W*|)."""
    path = CONFIGS / "laws" / "chowdhary_cl.yaml"
    cl = simulate(load_scenario(path))
    plain_mrac = simulate(load_scenario(path, ["controller.update={kind: sigma}"]))
    assert cl.ok and plain_mrac.ok
    err_cl = np.linalg.norm(cl.weights[-1] - W_STAR)
    err_plain = np.linalg.norm(plain_mrac.weights[-1] - W_STAR)
    assert err_cl < 0.05 * np.linalg.norm(W_STAR)
    assert err_plain > 0.5
    assert np.asarray(cl.signals["stack_size"])[-1] == 30
    assert np.asarray(cl.signals["stack_sigma_min"])[-1] > 0.1


def test_bad_update_sections_are_named():
    with pytest.raises(ConfigError, match=r"update.bound"):
        make(controller={**STATE, "update": {"kind": "projection"}})
    with pytest.raises(ConfigError, match=r"basis\[1\]: unknown basis kind 'rfb'; did you mean 'rbf'"):
        make(controller={**STATE, "basis": ["state", {"kind": "rfb"}]})
    with pytest.raises(ConfigError, match=r"basis\[0\]: give exactly one of grid and centres. Fix: e.g. grid: "):
        make(controller={**STATE, "basis": [{"kind": "rbf", "width": 1.0}]})
    with pytest.raises(ConfigError, match=r"update.window: must be a positive multiple of sample_time"):
        make(controller={**STATE, "update": {"kind": "concurrent_learning", "window": 1.5e-4}})
    with pytest.raises(ConfigError, match=r"nominal.Kp"):
        make(controller={**STATE, "nominal": {"kind": "pd_inversion", "Kp": -1}})


# ---------------------------------------------------------------------------
# pseudo-control hedging
# ---------------------------------------------------------------------------
def test_hedged_reference_against_numpy_replay():
    """x_h+ = Ad x_h + Bd_r r - Bd_h L (uc - u) at every plant step, replayed on the record."""
    from fsmrac_cli.design.models import B_RIGID, zoh_discretise

    scenario = make(duration=2.0, output={"decimate": 1, "plots": False},
                    controller={**STATE, "hedging": {"control_effectiveness": 1.0}})
    result = simulate(scenario)
    sig = {k: np.asarray(v) for k, v in result.signals.items()}
    ref = adaptive_reference_model(0.4, 0.707)
    ad, bd = zoh_discretise(ref.Ar, np.hstack([ref.Br, B_RIGID]), 1e-4)
    zh = np.zeros(2)
    worst = 0.0
    for n in range(len(sig["time"]) - 1):
        zh = ad @ zh + bd[:, 0] * sig["command"][n] - bd[:, 1] * (sig["aileron_command"][n] - sig["aileron"][n])
        worst = max(worst, abs(zh[0] - sig["hedged_reference_roll_rate"][n + 1]),
                    abs(zh[1] - sig["hedged_reference_roll_angle"][n + 1]))
    assert worst < 1e-13
    # the actuator lags the command, so the hedged model differs from the reference model
    assert np.max(np.abs(sig["hedged_reference_roll_angle"] - sig["reference_roll_angle"])) > 1e-5


def test_hedging_uses_the_hedged_reference_in_s():
    result, sig, _, _ = _every_sample({**STATE, "hedging": {}})
    pb = np.asarray(result.design["PB"])
    s = ((sig["measured_roll_rate"] - sig["hedged_reference_roll_rate"]) * pb[0]
         + (sig["measured_roll_angle"] - sig["hedged_reference_roll_angle"]) * pb[1])
    w = np.zeros(5)
    for k, beta in enumerate(_state_basis(sig)):
        w = w + 10.0 * 1e-3 * (beta * s[k])
    np.testing.assert_allclose(result.weights[-1], w, rtol=1e-9, atol=1e-15)


# ---------------------------------------------------------------------------
# L1 adaptive control
# ---------------------------------------------------------------------------
def test_l1_wide_filter_approaches_ideal_cancellation():
    """Fast actuator, no noise: the RMS of uad - (Delta + delta_ex) falls as 1/wc (measured: 8.7e-3 at 10 rad/s,
    2.6e-4 at 300 rad/s, against an RMS of Delta + delta_ex of 0.10 rad/s^2)."""
    errors = []
    for wc in (10.0, 300.0):
        result = simulate(make(duration=20.0, controller={"kind": "l1", "bandwidth": wc}, noise={"kind": "none"},
                               actuator={"kind": "second_order", "omega": 3000.0, "zeta": 0.7}))
        assert result.ok
        errors.append(result.metrics["rms_estimation_error"])
    assert errors[1] < errors[0] / 20
    assert errors[1] < 0.005 * 0.10


def test_l1_delay_margin_bound():
    """L = (wc / s) / (1 - theta' H): PM close to 90 deg at wc, tau = PM / wc; with the 50 rad/s actuator
    the loop has no margin left once wc is large (and the runs diverge there)."""
    from fsmrac_cli.running.runner import prepare

    law = prepare(make(controller={"kind": "l1", "bandwidth": 20.0})).law
    bound = law.delay_margin([0.5504, 0.1414])
    assert bound["crossover_rad_s"] == pytest.approx(20.0, rel=1e-3)
    assert bound["delay_margin_lower_bound_s"] == pytest.approx(math.radians(88.42) / 20.0, rel=1e-3)
    with_actuator = law.delay_margin([0.5504, 0.1414], (50.0, 0.7))
    assert with_actuator["delay_margin_lower_bound_s"] < bound["delay_margin_lower_bound_s"]
    wide = prepare(make(controller={"kind": "l1", "bandwidth": 200.0})).law
    assert wide.delay_margin([0.5504, 0.1414], (50.0, 0.7))["phase_margin_deg"] < 0
    assert not simulate(make(duration=5.0, controller={"kind": "l1", "bandwidth": 200.0})).ok


@pytest.mark.parametrize("path", sorted((CONFIGS / "laws").glob("*.yaml")), ids=lambda p: p.stem)
def test_every_law_config_runs_twice_identically(path):
    scenario = load_scenario(path, ["duration=2.0", "output.plots=false"])
    first, second = simulate(scenario), simulate(scenario)
    assert first.ok
    _traces_equal(first, second)
    assert first.metrics == second.metrics or all(
        (a == b) or (math.isnan(a) and math.isnan(b)) for a, b in zip(first.metrics.values(), second.metrics.values()))
