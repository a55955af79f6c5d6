"""The laws of issue 17, each what it claims: a reduction to an existing law bit for bit where
its parameters make it one, and the compiled rule against the NumPy reference of
tests/reference_laws.py replayed on the record (every plant step a sample)."""

import numpy as np
import pytest

from fsmrac_cli.running import simulate

from conftest import make
from reference_laws import (CompositeReference, HistoryStack, WindowEstimate, e_modification_step, shl_features,
                            shl_hidden_step, sigma_min, crm_discretisation, crm_replay, leakage_step, ocm_coefficient,
                            ocm_step)
from test_laws import STATE, _every_sample, _replay, _state_basis, _traces_equal


@pytest.fixture(scope="module")
def plain():
    return simulate(make(duration=3.0, controller={"kind": "mrac"}))


@pytest.mark.parametrize("controller", [
    {**STATE, "update": {"kind": "optimal_modification", "nu": 0.0}},
], ids=["ocm-nu0"])
def test_reductions_give_the_plain_trace_exactly(plain, controller):
    _traces_equal(simulate(make(duration=3.0, controller=controller)), plain)


def test_ocm_coefficient_is_negative_and_from_the_design():
    result, *_ = _every_sample({**STATE, "update": {"kind": "optimal_modification", "nu": 0.5}}, duration=0.01)
    c = result.design["ocm_coefficient_BPAinvB"]
    assert c == pytest.approx(ocm_coefficient(result.design["Ar"], result.design["P"]), rel=1e-12)
    assert c < 0


@pytest.mark.parametrize("nominal", [{"kind": "ackermann"}, {"kind": "pd_inversion", "Kp": 1.5, "Kd": 1.3}])
def test_ocm_against_reference(nominal):
    nu, gamma = 2.0, 200.0
    result, sig, s, _ = _every_sample({**STATE, "gamma": gamma, "nominal": nominal,
                                       "update": {"kind": "optimal_modification", "nu": nu}})
    a = result.design.get("error_dynamics_A", result.design["Ar"])
    c = ocm_coefficient(a, result.design["P"])
    worst = _replay(result, _state_basis(sig), lambda k, w, b: ocm_step(w, b, s[k], gamma, nu, c, 1e-3))
    assert worst < 1e-9 * max(1.0, np.max(np.abs(result.weights)))
    assert np.max(np.abs(result.weights)) > 1e-3


#: the composite law's set-up: a basis the command excites well ([phi, p], a 0.5 Hz sine)
PHI_P = {"kind": "adaptive", "gamma": 50.0, "basis": [{"kind": "state", "terms": ["phi", "p"]}]}
SINE = {"duration": 3.0, "noise": {"kind": "none"}, "command": {"kind": "sine", "amplitude_deg": 20.0, "frequency_hz": 0.5}}


@pytest.mark.parametrize("memory", ["instant", "finite_excitation"])
def test_composite_with_zero_gain_is_the_plain_law(memory):
    """On the reference test's set-up (its structures: gains are data, so no new kernel)."""
    composite, *_ = _every_sample({**PHI_P, "update": {"kind": "composite", "gamma_c": 0.0, "tau": 0.01,
                                                       "memory": memory}}, **SINE)
    _traces_equal(composite, _every_sample(PHI_P, **SINE)[0])


@pytest.mark.parametrize("memory", ["instant", "finite_excitation"])
def test_composite_against_reference(memory):
    """On a basis the command excites well: the memory's smallest eigenvalue is far above
    rounding, so its save/keep decisions are the reference's."""
    gamma, gamma_c, tau = PHI_P["gamma"], 20.0, 0.01
    update = {"kind": "composite", "gamma_c": gamma_c, "tau": tau, "memory": memory}
    result, sig, s, _ = _every_sample({**PHI_P, "update": update}, **SINE)
    ref = CompositeReference(2, gamma, gamma_c, tau, 1e-3, 1.0, memory)
    errors = []

    def step(k, w, b):
        w = ref.sample(w, b, s[k], sig["measured_roll_rate"][k], sig["aileron"][k])
        errors.append(ref.eps)
        return w

    betas = np.column_stack([sig["measured_roll_angle"], sig["measured_roll_rate"]])
    worst = _replay(result, betas, step)
    assert worst < 1e-9 * max(1.0, np.max(np.abs(result.weights)))
    np.testing.assert_allclose(sig["composite_error"], errors, rtol=1e-9, atol=1e-12)
    assert np.max(np.abs(errors)) > 1e-4   # the composite term acted
    if memory == "finite_excitation":
        low = sig["composite_min_eig"]
        assert low[-1] > 1e-3 and np.all(np.diff(low) >= 0)


# ---------------------------------------------------------------------------
# closed-loop reference model (Gibson, Annaswamy & Lavretsky 2013)
# ---------------------------------------------------------------------------
def test_closed_loop_reference_with_zero_gain_is_the_plain_law(plain):
    controller = {**STATE, "closed_loop_reference": {"gain": 0.0}}
    result = simulate(make(duration=3.0, controller=controller))
    for name in plain.signals:
        np.testing.assert_array_equal(result.signals[name], plain.signals[name], err_msg=name)
    np.testing.assert_array_equal(result.weights, plain.weights)
    np.testing.assert_array_equal(result.signals["crm_reference_roll_angle"], plain.signals["reference_roll_angle"])


@pytest.mark.parametrize("nominal", [{"kind": "ackermann"}, {"kind": "pd_inversion", "Kp": 1.5, "Kd": 1.3}])
def test_closed_loop_reference_against_reference(nominal):
    ell, gamma = 3.0, 50.0
    controller = {**STATE, "gamma": gamma, "nominal": nominal, "closed_loop_reference": {"gain": ell}}
    result, sig, _, _ = _every_sample(controller, duration=2.0, plant={"initial_roll_angle_deg": 5.0})
    ar = np.asarray(result.design["Ar"])
    ad, bd = crm_discretisation(ar, 1e-3)
    x_m = np.column_stack([sig["measured_roll_rate"], sig["measured_roll_angle"]])
    x_r = np.column_stack([sig["reference_roll_rate"], sig["reference_roll_angle"]])
    x_c = crm_replay(x_m, x_r, ell, ad, bd)
    got = np.column_stack([sig["crm_reference_roll_rate"], sig["crm_reference_roll_angle"]])
    np.testing.assert_allclose(got, x_c, rtol=0, atol=1e-12)
    assert np.max(np.abs(x_c - x_r)) > 1e-3           # the feedback moved the reference
    pb = np.asarray(result.design["PB"])
    s = (x_m - x_c) @ pb
    worst = _replay(result, _state_basis(sig), lambda k, w, b: leakage_step(w, b, s[k], gamma, 0.0, 1e-3))
    assert worst < 1e-9 * max(1.0, np.max(np.abs(result.weights)))
    # the closed loop tracks its own reference better than the open-loop law tracks x_r
    open_loop, osig, *_ = _every_sample({**STATE, "gamma": gamma, "nominal": nominal}, duration=2.0,
                                        plant={"initial_roll_angle_deg": 5.0})
    e_open = np.column_stack([osig["measured_roll_rate"] - osig["reference_roll_rate"],
                              osig["measured_roll_angle"] - osig["reference_roll_angle"]])
    assert np.max(np.abs(x_m - x_c)) < np.max(np.abs(e_open))


def test_closed_loop_reference_and_hedging_together_are_refused():
    from fsmrac_cli.errors import ConfigError

    with pytest.raises(ConfigError, match=r"both rewrite the law's reference model"):
        make(controller={**STATE, "hedging": {}, "closed_loop_reference": {"gain": 1.0}})


# ---------------------------------------------------------------------------
# concurrent learning's recording strategies (Chowdhary & Johnson, ACC 2011)
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("recording", ["static", "cyclic", "sv_max"])
def test_concurrent_learning_recordings_against_reference(recording):
    update = {"kind": "concurrent_learning", "gamma_cl": 5.0, "max_size": 4, "threshold": 0.05, "window": 0.02,
              "recording": recording}
    result, sig, s, _ = _every_sample({**STATE, "gamma": 10.0, "update": update}, duration=3.0)
    stack = HistoryStack(5, 4, 0.05, recording)
    window = WindowEstimate(20, 1e-3, 1.0)
    lows = []

    def step(k, w, beta):
        w = w + 10.0 * 1e-3 * (beta * s[k]) + 1e-3 * 5.0 * stack.gradient(w)
        got = window.sample(sig["measured_roll_rate"][k], sig["aileron"][k], beta)
        if got is not None:
            stack.offer(*got)
        lows.append(sigma_min(stack.beta))
        return w

    worst = _replay(result, _state_basis(sig), step)
    assert worst < 1e-9 * max(1.0, np.max(np.abs(result.weights)))
    np.testing.assert_allclose(sig["stack_sigma_min"], lows, rtol=1e-6, atol=1e-12)  # Gram eigenvalues vs SVD
    assert stack.size == 4
    if recording == "static":
        assert np.all(np.diff(lows[np.argmax(np.asarray(sig["stack_size"]) == 4):]) == 0)


def test_concurrent_learning_forward_pairing_against_reference():
    update = {"kind": "concurrent_learning", "gamma_cl": 5.0, "max_size": 5, "threshold": 0.05, "window": 0.01,
              "pairing": "forward"}
    result, sig, s, _ = _every_sample({**STATE, "gamma": 10.0, "update": update}, duration=2.0)
    stack = HistoryStack(5, 5, 0.05)
    window = WindowEstimate(10, 1e-3, 1.0, "forward")

    def step(k, w, beta):
        w = w + 10.0 * 1e-3 * (beta * s[k]) + 1e-3 * 5.0 * stack.gradient(w)
        got = window.sample(sig["measured_roll_rate"][k], sig["aileron"][k], beta)
        if got is not None:
            stack.offer(*got)
        return w

    worst = _replay(result, _state_basis(sig), step)
    assert worst < 1e-9 * max(1.0, np.max(np.abs(result.weights)))
    assert stack.size == 5


# ---------------------------------------------------------------------------
# single-hidden-layer network (Lewis et al. 1996; Calise & Rysdyk 1998)
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("activation, v_modification, on", [
    ("sigmoid", "e_modification", "error"), ("tanh", "sigma", "s"), ("sigmoid", "e_modification", "s")])
def test_neural_network_against_reference(activation, v_modification, on):
    from fsmrac_cli.controllers.neural import NeuralConfig, initial_hidden_weights

    part = {"kind": "neural", "hidden": 4, "inputs": ["phi", "p"], "activation": activation, "gamma_v": 20.0,
            "v_modification": v_modification, "kappa": 0.5, "on": on, "v_init": 0.5, "seed": 3}
    gamma, sigma_e = 0.01, 1.0
    controller = {"kind": "adaptive", "gamma": gamma, "basis": [part],
                  "update": {"kind": "e_modification", "sigma_e": sigma_e, "on": on}}
    result, sig, s, e = _every_sample(controller, duration=2.0)
    v = initial_hidden_weights(NeuralConfig(**part))
    x_all = np.column_stack([np.ones(len(s)), sig["measured_roll_angle"], sig["measured_roll_rate"]])
    norms = []

    def step(k, w, _):
        nonlocal v
        sg, slope, z = shl_features(v, x_all[k], activation)
        beta = np.concatenate([[1.0], sg - slope * z])
        size = 1.0 if v_modification == "sigma" else (abs(s[k]) if on == "s" else e[k])
        v = shl_hidden_step(v, x_all[k], w[1:], s[k], 20.0, 0.5, size, 1e-3, activation)
        norms.append(np.linalg.norm(v))
        return e_modification_step(w, beta, s[k], gamma, sigma_e, 1e-3, None if on == "s" else e[k])

    worst = _replay(result, np.zeros((len(s), 5)), step)   # the basis is recomputed from V in step
    assert worst < 1e-9 * max(1.0, np.max(np.abs(result.weights)))
    np.testing.assert_allclose(sig["hidden_weight_norm"], norms, rtol=1e-9)
    assert abs(norms[-1] - np.linalg.norm(initial_hidden_weights(NeuralConfig(**part)))) > 1e-4   # V adapted


# ---------------------------------------------------------------------------
# L1 with projection-based adaptation (Hovakimyan & Cao 2010, chapter 2)
# ---------------------------------------------------------------------------
def test_l1_projection_against_reference():
    from reference_laws import L1ProjectionReference

    config = {"kind": "l1", "adaptation": "projection", "gamma": 50.0, "theta_max": 0.05, "sigma_max": 0.05,
              "epsilon": 0.2, "bandwidth": 30.0}
    scenario = make(duration=2.0, plant_step=1e-3, sample_time=1e-3, output={"decimate": 1, "plots": False},
                    controller=config, plant={"initial_roll_angle_deg": 3.0}, reference={"initial": "plant"})
    result = simulate(scenario)
    assert result.ok
    sig = {k: np.asarray(v) for k, v in result.signals.items()}
    d = result.design
    ref = L1ProjectionReference(d["Am"], d["PB"], np.asarray(d["Kr"])[0], 1e-3, 30.0, 50.0, 0.05, 0.05, 0.2,
                                x0=(0.0, np.radians(3.0)))
    x_m = np.column_stack([sig["measured_roll_rate"], sig["measured_roll_angle"]])
    uc, theta, xh = [], [], []
    for k in range(len(x_m)):
        uc.append(ref.sample(x_m[k], sig["command"][k]))
        theta.append(ref.theta.copy())
        xh.append(ref.xh.copy())
    scale = 1e-9 * np.max(np.abs(uc))   # to 1e-9 of the signal's size (the sums round differently)
    np.testing.assert_allclose(sig["aileron_command"], uc, rtol=0, atol=scale)
    np.testing.assert_allclose(result.weights, theta, rtol=0, atol=1e-9 * np.max(np.abs(theta)))
    np.testing.assert_allclose(sig["predicted_roll_rate"], np.asarray(xh)[:, 0], rtol=0,
                               atol=1e-9 * np.max(np.abs(xh)))
    norms = np.linalg.norm(result.weights, axis=1)
    assert 0.045 < norms.max() < 0.05 * 1.01   # the bound acts (Euler steps may overshoot it by O(dt))


def test_l1_projection_runs_the_challenge_like_the_piecewise_constant_form():
    pc = simulate(make(duration=5.0, controller={"kind": "l1"}))
    pj = simulate(make(duration=5.0, controller={"kind": "l1", "adaptation": "projection"}))
    assert pc.ok and pj.ok
    assert pj.metrics["rms_error_deg"] == pytest.approx(pc.metrics["rms_error_deg"], rel=0.05)
