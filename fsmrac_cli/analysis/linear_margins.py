"""Linear predictions of the margins that ``fsmrac margins`` measures by simulation.

All use the design model of :mod:`fsmrac_cli.analysis.stability` — rigid body +
second-order actuator, the wing rock left out (for MRAC the bilinear adaptive
term vanishes at W = 0, for FS-MRAC the weights act as the filter
``Gamma (N + 1) / (s + lambda)``), and for the MFC its 9-state loop (2.18) with
``uc = -K xs`` (2.30). Loops are broken at ``uc`` with negative feedback
``uc = -C x`` (``A - B C`` closed).

- Time delay, exact: a pure delay ``e^{-s tau}`` in a loop ``L(s)`` broken at one
  point leaves ``|L(j w)|`` alone and subtracts ``w tau`` from its phase, so the
  first crossing of -1 happens at ``tau = min_c ((angle L(j w_c) + pi) mod 2 pi) / w_c``
  over the gain crossovers ``|L(j w_c)| = 1``. That is the command delay of every
  law and the measurement delay of MRAC and FS-MRAC (all their feedback is
  measured). The MFC's measurement delay acts on the roll rate and angle only
  (actuator position and rate are fed back undelayed): there a state-space model
  is needed, with a Padé approximation of order :data:`PADE_ORDER` per channel.
- Gain on the control effectiveness ``L_delta`` (``p' = L_delta u + ...``): the
  range of scale factors around 1 keeping the closed loop's eigenvalues in the
  open left half plane (for MRAC and FS-MRAC ``L_delta`` is the loop gain; the
  MFC feeds back the actuator states, so only the ``u -> p'`` entry scales).
- Actuator frequency: the plant's actuator slower than the design's, gains fixed.
- Sample time: the zero-order-hold-sampled loop, held ``uc`` (the MFC's exact
  result of :func:`~fsmrac_cli.analysis.stability.largest_stable_sample_time`;
  for the adaptive loops the weights' filter is left continuous, an approximation).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ..design.linalg import expm
from ..running import design_law
from .frequency import mfc_design_for
from .stability import adaptive_loop, largest_stable_sample_time

PADE_ORDER = 6


def frequency_response(a, b, c, omega) -> np.ndarray:
    """``L(j w) = C (j w I - A)^-1 B`` for a SISO loop, at each ``omega`` (rad/s)."""
    n = a.shape[0]
    out = np.empty(len(omega), dtype=complex)
    for i, w in enumerate(omega):
        out[i] = (c @ np.linalg.solve(1j * w * np.eye(n) - a, b))[0, 0]
    return out


def closed_loop_stable(a_cl) -> bool:
    return bool(np.all(np.linalg.eigvals(a_cl).real < 0.0))


def exact_delay_margin(a, b, c, low: float = 1e-4, high: float = 1e5, points: int = 4000) -> dict:
    """Smallest loop delay (s) that destabilises ``A - B C``, exactly (see the module text).

    Returns the margin, the crossover it happens at, and every crossover's phase margin.
    """
    from scipy.optimize import brentq

    if not closed_loop_stable(a - b @ c):
        return {"delay_margin": 0.0, "note": "closed loop unstable without delay"}
    omega = np.logspace(math.log10(low), math.log10(high), points)
    magnitude = np.log(np.abs(frequency_response(a, b, c, omega)))
    crossings = []
    for i in np.nonzero(np.sign(magnitude[:-1]) != np.sign(magnitude[1:]))[0]:
        def log_gain(log_w):
            return math.log(abs(frequency_response(a, b, c, [math.exp(log_w)])[0]))
        w_c = math.exp(brentq(log_gain, math.log(omega[i]), math.log(omega[i + 1]), xtol=1e-14))
        phase = float(np.angle(frequency_response(a, b, c, [w_c])[0]))
        margin = (phase + math.pi) % (2.0 * math.pi)
        crossings.append({"crossover_rad_s": w_c, "phase_margin_deg": math.degrees(margin),
                          "delay_s": margin / w_c})
    if not crossings:
        return {"delay_margin": math.inf, "crossovers": [], "note": "|L| never reaches 1"}
    worst = min(crossings, key=lambda item: item["delay_s"])
    return {"delay_margin": worst["delay_s"], "at_crossover_rad_s": worst["crossover_rad_s"], "crossovers": crossings}


def pade(order: int, delay: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """State-space ``(A, B, C, D)`` of the ``[order/order]`` Padé approximant of ``e^{-s delay}``."""
    import control

    num, den = control.pade(delay, order)
    system = control.ss(control.tf(num, den))
    return (np.asarray(system.A), np.asarray(system.B), np.asarray(system.C), np.asarray(system.D))


def bisect_stability(stable: Callable[[float], bool], good: float, bad: float, rel: float = 1e-6,
                     geometric: bool = True) -> tuple[float, float]:
    """Shrink ``[good, bad]`` (stable at ``good``, not at ``bad``) to relative width ``rel``."""
    for _ in range(200):
        if abs(bad - good) <= rel * max(abs(good), abs(bad)):
            break
        mid = math.sqrt(good * bad) if geometric and good > 0 and bad > 0 else 0.5 * (good + bad)
        if stable(mid):
            good = mid
        else:
            bad = mid
    return good, bad


def search_range(stable: Callable[[float], bool], nominal: float, factor: float, limit: float) -> dict:
    """From a stable ``nominal``, step by ``factor`` (> 1 up, < 1 down) until unstable or ``limit``."""
    if not stable(nominal):
        return {"value": None, "note": "unstable at the nominal value"}
    good, value = nominal, nominal * factor
    while (value <= limit) if factor > 1 else (value >= limit):
        if not stable(value):
            good, bad = bisect_stability(stable, good, value)
            return {"value": good, "bracket": [good, bad]}
        good, value = value, value * factor
    return {"value": None, "note": f"stable up to the search limit {limit:g}", "beyond": good}


# ---------------------------------------------------------------------------
# the loops
# ---------------------------------------------------------------------------
def _adaptive_loop(scenario, law, actuator_omega=None):
    """The loop of :func:`~fsmrac_cli.analysis.stability.adaptive_loop` for the scenario's own law
    (its leakage form), asked of the law, never of its kind; the nominal loop if it has no
    linearisation at W = 0."""
    linear = law.linearisation()
    if linear is not None:
        form = getattr(getattr(law, "update", None), "config", None)
        form = getattr(form, "leakage", "sigma")
        gain, rate, r_diag = linear["gamma"] * linear["basis_norm2"], linear["rates"][form], linear["R"]
    else:
        gain, rate, r_diag = 0.0, 1.0, getattr(law, "r_diag", (1000.0, 0.01))
    omega = scenario.actuator.omega if actuator_omega is None else actuator_omega
    return adaptive_loop(omega, scenario.actuator.zeta, scenario.reference.omega, scenario.reference.zeta,
                         r_diag, gain, rate)


def _mfc_open_loop(design, actuator_omega, actuator_zeta, effectiveness=1.0):
    a = design.Ao.copy()
    w, z = actuator_omega, actuator_zeta
    a[3, 2], a[3, 3] = -w * w, -2.0 * z * w
    a[0, 2] = effectiveness
    b = design.Bou.copy()
    b[3, 0] = w * w
    return a, b


def _mfc_measurement_delay_loop(design, actuator_omega, actuator_zeta, delay: float) -> np.ndarray:
    """Closed loop with the roll rate and angle measured through Padé delays (order PADE_ORDER)."""
    a, b = _mfc_open_loop(design, actuator_omega, actuator_zeta)
    k = design.K[0]
    ad, bd, cd, dd = pade(PADE_ORDER, delay)
    m = ad.shape[0]
    n = a.shape[0]
    size = n + 2 * m
    cl = np.zeros((size, size))
    cl[:n, :n] = a
    # measured p_m, phi_m as linear functions of the full state
    meas = []
    for channel, offset in ((0, n), (1, n + m)):
        cl[offset:offset + m, offset:offset + m] = ad
        cl[offset:offset + m, channel] += bd[:, 0]
        row = np.zeros(size)
        row[offset:offset + m] = cd[0]
        row[channel] += dd[0, 0]
        meas.append(row)
    p_m, phi_m = meas
    # the integral xi' = phi_r - phi_m uses the measured angle
    cl[8, :] = 0.0
    cl[8, 5] = 1.0
    cl[8, :] -= phi_m
    feedback = np.zeros(size)
    feedback[:n] = k
    feedback[0] = 0.0
    feedback[1] = 0.0
    feedback += k[0] * p_m + k[1] * phi_m
    cl[:n, :] -= b @ feedback[None, :]
    return cl


def _zoh_stable(a, b, c, sample_time: float) -> bool:
    n = a.shape[0]
    block = np.zeros((n + 1, n + 1))
    block[:n, :n], block[:n, n:] = a, b
    phi = expm(block * sample_time)
    return bool(np.max(np.abs(np.linalg.eigvals(phi[:n, :n] - phi[:n, n:] @ c))) < 1.0)


def linear_predictions(scenario) -> dict:
    """Predicted margins, keyed as :func:`fsmrac_cli.analysis.margins.margin_specs` names them."""
    law = design_law(scenario)
    out: dict = {}
    w0, z0 = scenario.actuator.omega, scenario.actuator.zeta
    if law.uses_mfc_design:
        design = mfc_design_for(scenario)
        a, b = _mfc_open_loop(design, w0, z0)
        c = design.K
        loop = exact_delay_margin(a, b, c)
        out["delay_command"] = {"value": loop["delay_margin"], "method": "exact delay in L(jw) at uc", **loop}

        def measured_stable(tau):
            return closed_loop_stable(_mfc_measurement_delay_loop(design, w0, z0, tau)) if tau > 0 else True
        found = search_range(measured_stable, 1e-4, 2.0, 10.0)
        out["delay_measurement"] = {**found, "method": f"Pade [{PADE_ORDER}/{PADE_ORDER}] on p and phi, eigenvalues"}

        def gain_stable(scale):
            a_s, b_s = _mfc_open_loop(design, w0, z0, scale)
            return closed_loop_stable(a_s - b_s @ c)
        out["effectiveness_down"] = {**search_range(gain_stable, 1.0, 0.5, 1e-4), "method": "eigenvalues, u->p' scaled"}
        out["effectiveness_up"] = {**search_range(gain_stable, 1.0, 2.0, 1e4), "method": "eigenvalues, u->p' scaled"}

        def actuator_stable(omega):
            a_s, b_s = _mfc_open_loop(design, omega, z0)
            return closed_loop_stable(a_s - b_s @ c)
        out["actuator_omega"] = {**search_range(actuator_stable, w0, 0.5, 1e-3),
                                 "method": "eigenvalues, design at the nominal actuator"}
        out["sample_time"] = {"value": largest_stable_sample_time(design), "method": "ZOH-sampled 9-state loop"}
        return out
    if not law.adaptive:
        return out  # a law with neither the MFC design nor an adaptive loop: no linear prediction
    a, b, c = _adaptive_loop(scenario, law)
    loop = exact_delay_margin(a, b, c)
    note = "linearised adaptive loop of analysis/stability.py" + (
        "" if law.linearisation() is not None else " (the nominal loop: W' beta(x) vanishes at W = 0)")
    for name in ("delay_command", "delay_measurement"):
        out[name] = {"value": loop["delay_margin"], "method": f"exact delay in L(jw), {note}", **loop}

    def gain_stable(scale):
        return closed_loop_stable(a - scale * b @ c)
    out["effectiveness_down"] = {**search_range(gain_stable, 1.0, 0.5, 1e-4), "method": f"eigenvalues, {note}"}
    out["effectiveness_up"] = {**search_range(gain_stable, 1.0, 2.0, 1e4), "method": f"eigenvalues, {note}"}

    def actuator_stable(omega):
        a_s, b_s, c_s = _adaptive_loop(scenario, law, omega)
        return closed_loop_stable(a_s - b_s @ c_s)
    out["actuator_omega"] = {**search_range(actuator_stable, w0, 0.5, 1e-3), "method": f"eigenvalues, {note}"}
    out["sample_time"] = {**search_range(lambda dt: _zoh_stable(a, b, c, dt), scenario.sample_time, 2.0, 10.0),
                          "method": f"ZOH-sampled {note}, weight filter continuous"}
    return out
