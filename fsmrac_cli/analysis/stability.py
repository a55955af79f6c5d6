"""Stability of the sampled MFC loop and of the linearised adaptive loops.

Sampled MFC: the 9-state open loop (2.18) discretised by zero-order hold over
the sample time, ``x+ = Phi x + Gamma uc``, ``uc = -K x``: stable iff the
spectral radius of ``Phi - Gamma K`` is below 1.

Adaptive loops, linearised about zero: for FS-MRAC ``|beta(t)|^2 = N + 1`` at
every t, and the harmonics (at most N w0) are slow against the loop, so the
weights act on ``s = PB' e`` as the filter ``C(s) = Gamma (N + 1) / (s + lambda)``
(lambda the leakage rate). With the nominal gain ``Kr`` and the actuator the
loop broken at ``uc`` is ``L(s) = (Kr + C(s) PB') G(s)``. For the MRAC with the
state basis the adaptive term ``W' beta(x)`` is bilinear in (W, x): its
linearisation at W = 0 vanishes, leaving the nominal loop.
"""

from __future__ import annotations

import math

import numpy as np

from ..design.lyapunov import lyapunov_p
from ..design.linalg import expm
from ..design.models import B_RIGID, adaptive_reference_model, plant_matrices
from ..running import design_law
from .frequency import mfc_design_for
from .registry import AnalysisContext, register_analysis


def sampled_mfc_poles(design, sample_time: float) -> np.ndarray:
    a, b = design.Ao, design.Bou
    n = a.shape[0]
    block = np.zeros((n + 1, n + 1))
    block[:n, :n], block[:n, n:] = a, b
    phi = expm(block * sample_time)
    return np.linalg.eigvals(phi[:n, :n] - phi[:n, n:] @ design.K)


def spectral_radius(design, sample_time: float) -> float:
    return float(np.max(np.abs(sampled_mfc_poles(design, sample_time))))


def largest_stable_sample_time(design, low: float = 1e-6, high: float = 1.0) -> float:
    """First loss of stability scanning up from ``low`` (log grid, then bisection)."""
    grid = np.logspace(np.log10(low), np.log10(high), 241)
    stable = [spectral_radius(design, dt) < 1.0 for dt in grid]
    if all(stable):
        return float(high)
    first = stable.index(False)
    if first == 0:
        return 0.0
    a, b = grid[first - 1], grid[first]
    for _ in range(60):
        mid = math.sqrt(a * b)
        if spectral_radius(design, mid) < 1.0:
            a = mid
        else:
            b = mid
    return float(a)


def mfc_sampled_analysis(scenario) -> dict:
    design = mfc_design_for(scenario)
    poles = sampled_mfc_poles(design, scenario.sample_time)
    radius = float(np.max(np.abs(poles)))
    return {
        "sample_time": scenario.sample_time,
        "continuous_poles": [complex(p) for p in np.sort_complex(design.closed_loop_poles)],
        "discrete_poles": [complex(p) for p in poles[np.argsort(-np.abs(poles))]],
        "spectral_radius": radius,
        "stable": radius < 1.0,
        "largest_stable_sample_time": largest_stable_sample_time(design),
    }


def adaptive_loop(actuator_omega, actuator_zeta, reference_omega, reference_zeta, r_diag, gain, rate):
    """``(A, B, C)`` of the loop broken at ``uc``; states ``[p, phi, u, u', w]``.

    ``gain`` is Gamma (N + 1) (0 = no adaptive term) and ``rate`` the leakage lambda.
    """
    ap, bp, _ = plant_matrices(actuator_omega, actuator_zeta)
    reference = adaptive_reference_model(reference_omega, reference_zeta)
    pb = (lyapunov_p(reference.Ar, np.diag(r_diag)) @ B_RIGID)[:, 0]
    a = np.zeros((5, 5))
    a[:4, :4] = ap
    a[4, :2] = gain * pb
    a[4, 4] = -rate
    b = np.zeros((5, 1))
    b[:4] = bp
    c = np.zeros((1, 5))
    c[0, :2] = reference.Kr[0]
    c[0, 4] = 1.0
    return a, b, c


def margins(a, b, c) -> dict:
    """Gain and phase margins, crossovers (python-control) and closed-loop poles."""
    import control

    loop = control.ss(a, b, c, np.zeros((1, 1)))
    gm, pm, wcg, wcp = control.margin(loop)
    closed = np.linalg.eigvals(a - b @ c)
    return {
        "gain_margin_db": float(20 * np.log10(gm)) if np.isfinite(gm) and gm > 0 else float("inf"),
        "phase_margin_deg": float(pm),
        "phase_crossover_rad_s": float(wcg),
        "gain_crossover_rad_s": float(wcp),
        "closed_loop_poles": [complex(p) for p in closed[np.argsort(-closed.real)]],
        "closed_loop_stable": bool(np.all(closed.real < 0)),
    }


def adaptive_loop_analysis(scenario) -> dict:
    """Both leakage forms of the scenario's adaptive law, linearised, if the law has a
    linearisation at W = 0 (it says so: :meth:`ControllerLaw.linearisation`); else the nominal loop."""
    law = design_law(scenario)
    linear = law.linearisation()
    out = {}
    if linear is not None:
        for form, rate in linear["rates"].items():
            gain = linear["gamma"] * linear["basis_norm2"]
            a, b, c = adaptive_loop(scenario.actuator.omega, scenario.actuator.zeta, scenario.reference.omega,
                                    scenario.reference.zeta, linear["R"], gain, rate)
            result = margins(a, b, c)
            result.update(leakage_rate=rate, adaptive_gain=gain,
                          quasi_static_rate_gain=a[4, 0] / rate if rate > 0 else float("inf"),
                          zoh_phase_loss_at_crossover_deg=math.degrees(result["gain_crossover_rad_s"] * scenario.sample_time / 2))
            out[form] = result
    else:
        a, b, c = adaptive_loop(scenario.actuator.omega, scenario.actuator.zeta, scenario.reference.omega,
                                scenario.reference.zeta, getattr(law, "r_diag", (1000.0, 0.01)), 0.0, 1.0)
        result = margins(a, b, c)
        result["note"] = "W' beta(x) is bilinear: its linearisation at W = 0 vanishes; this is the nominal loop"
        out["nominal"] = result
    return out


def _sampled(context: AnalysisContext) -> dict:
    return {"mfc_sampled_loop": mfc_sampled_analysis(context.scenario)}


def _linearised(context: AnalysisContext) -> dict:
    return {"adaptive_loop_linearised": adaptive_loop_analysis(context.scenario)}


register_analysis("mfc_sampled_loop", _sampled, order=40, servo=True, summary="stability of the sampled MFC loop")
register_analysis("adaptive_loop_linearised", _linearised, needs="adaptive", order=50, servo=True,
                  summary="margins of the adaptive loop linearised about W = 0")
