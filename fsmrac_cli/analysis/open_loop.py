"""Open-loop behaviour of the wing-rock plant: limit cycle, finite escape or equilibrium.

With the aileron at zero the plant is ``phi' = p``, ``p' = Delta(phi, p)``
(LITERATURE.md §2; (2.1)-(2.4) for the thesis's form). From a stated initial state
it is integrated by classic RK4 at a fixed step, and classified:

- ``escape``: ``|p|`` or ``|phi|`` passes ``escape_bound`` (the time it does is a
  close upper estimate of the finite escape time: past 1000 the cubic terms take
  the state to infinity within a few 1e-3 time units);
- ``limit_cycle``: the roll rate at successive upward crossings of the section
  ``phi = 0`` (a Poincaré map) stops changing (relative change < ``tolerance``
  over three returns); the period is the time between the last two crossings,
  the amplitudes the largest ``|phi|`` and ``|p|`` over the last cycle;
- ``equilibrium``: the state comes to rest (``|p|`` and ``|Delta|`` below 1e-10);
- ``undetermined``: none of these within ``horizon``.

Times are in the plant's time unit (s for the thesis's plant; nondimensional for
the literature's models). The wing-rock moment is the plant component's own
expression, compiled (:func:`wing_rock_evaluation`): no formula is repeated here.
The aileron is at zero, so ``L_delta`` does not enter.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from ..caches import njit

from .registry import AnalysisContext, register_analysis

#: Default initial state when the scenario starts at the origin (an equilibrium of
#: every bias-free model): phi0 = 0.1 rad, p0 = 0 (LITERATURE.md §1).
DEFAULT_INITIAL_ROLL_ANGLE = 0.1


def wing_rock_evaluation(plant):
    """``(f, params)`` with ``f(p, phi, params)`` the plant's Delta (rad/s^2), compiled.

    The expression is the plant component's own (:func:`fsmrac_cli.plant.delta_wing.term_sum`
    over its terms), compiled once per term list.
    """
    from ..plant.delta_wing import term_sum

    terms = tuple(plant.terms)
    if terms not in _COMPILED:
        text = term_sum(terms, [f"w[{i}]" for i in range(len(terms))], "phi", "p")
        namespace: dict = {}
        exec(f"def delta(p, phi, w):\n    return {text}\n", {"abs": abs}, namespace)  # noqa: S102 (our own text)
        _COMPILED[terms] = njit(namespace["delta"])
    return _COMPILED[terms], np.ascontiguousarray(plant.weights, dtype=float)


_COMPILED: dict = {}


@dataclass(frozen=True)
class OpenLoopResult:
    """Classification and numbers; times in plant time units, angles in rad."""

    behaviour: str
    initial_roll_angle: float
    initial_roll_rate: float
    step: float
    horizon: float
    escape_bound: float
    end_time: float
    escape_time: float = float("nan")
    period: float = float("nan")
    amplitude_roll_angle: float = float("nan")
    amplitude_roll_rate: float = float("nan")
    returns: int = 0
    equilibrium_roll_angle: float = float("nan")

    def to_dict(self) -> dict:
        """The fields that apply to the behaviour found (no NaN placeholders)."""
        out = {k: v for k, v in asdict(self).items() if not (isinstance(v, float) and math.isnan(v))}
        if self.behaviour == "limit_cycle":
            out["amplitude_roll_angle_deg"] = math.degrees(self.amplitude_roll_angle)
            out["amplitude_roll_rate_deg_s"] = math.degrees(self.amplitude_roll_rate)
        return out


@njit(cache=True)
def _rk4(f, params, p, phi, h):
    k1p = f(p, phi, params)
    k1f = p
    k2p = f(p + 0.5 * h * k1p, phi + 0.5 * h * k1f, params)
    k2f = p + 0.5 * h * k1p
    k3p = f(p + 0.5 * h * k2p, phi + 0.5 * h * k2f, params)
    k3f = p + 0.5 * h * k2p
    k4p = f(p + h * k3p, phi + h * k3f, params)
    k4f = p + h * k3p
    s = h / 6.0
    return p + s * (k1p + 2.0 * k2p + 2.0 * k3p + k4p), phi + s * (k1f + 2.0 * k2f + 2.0 * k3f + k4f)


@njit(cache=True)
def _hermite_crossing(phi0, p0, dp0, phi1, p1, dp1, h):
    """Fraction of the step where ``phi = 0`` and the roll rate there, from the cubic
    Hermite interpolants of phi (slopes p) and p (slopes Delta): O(h^4), so the
    Poincaré return values are accurate enough for a 1e-7 settling test."""
    s = -phi0 / (phi1 - phi0)
    for _ in range(8):
        s2 = s * s
        s3 = s2 * s
        value = (2 * s3 - 3 * s2 + 1) * phi0 + (s3 - 2 * s2 + s) * h * p0 + (3 * s2 - 2 * s3) * phi1 + (s3 - s2) * h * p1
        slope = (6 * s2 - 6 * s) * phi0 + (3 * s2 - 4 * s + 1) * h * p0 + (6 * s - 6 * s2) * phi1 + (3 * s2 - 2 * s) * h * p1
        if slope == 0.0:
            break
        s -= value / slope
    s = min(max(s, 0.0), 1.0)
    s2 = s * s
    s3 = s2 * s
    rate = (2 * s3 - 3 * s2 + 1) * p0 + (s3 - 2 * s2 + s) * h * dp0 + (3 * s2 - 2 * s3) * p1 + (s3 - s2) * h * dp1
    return s, rate


@njit(cache=True)
def _integrate(f, params, p, phi, h, n_max, bound, tolerance, out):
    """Returns a status code (0 undetermined, 1 escape, 2 limit cycle, 3 equilibrium)
    and fills ``out = [end time, escape time, period, amp phi, amp p, returns, phi]``."""
    last_cross = -1.0
    last_rate = 0.0
    settled = 0
    returns = 0
    max_phi = 0.0
    max_p = 0.0
    cycle_phi = 0.0
    cycle_p = 0.0
    period = 0.0
    status = 0
    n = 0
    for n in range(1, n_max + 1):
        p_new, phi_new = _rk4(f, params, p, phi, h)
        if not (abs(p_new) <= bound and abs(phi_new) <= bound):
            out[1] = n * h
            status = 1
            p, phi = p_new, phi_new
            break
        max_phi = max(max_phi, abs(phi_new))
        max_p = max(max_p, abs(p_new))
        if phi < 0.0 <= phi_new and p_new > 0.0:
            fraction, rate = _hermite_crossing(phi, p, f(p, phi, params), phi_new, p_new,
                                               f(p_new, phi_new, params), h)
            t_cross = (n - 1 + fraction) * h
            if last_cross >= 0.0:
                returns += 1
                period = t_cross - last_cross
                cycle_phi, cycle_p = max_phi, max_p
                if abs(rate - last_rate) <= tolerance * abs(rate):
                    settled += 1
                else:
                    settled = 0
            last_cross, last_rate = t_cross, rate
            max_phi = 0.0
            max_p = 0.0
        p, phi = p_new, phi_new
        if settled >= 3:
            status = 2
            break
        if abs(p) < 1e-10 and abs(f(p, phi, params)) < 1e-10:
            status = 3
            break
    out[0] = n * h
    out[2] = period
    out[3] = cycle_phi
    out[4] = cycle_p
    out[5] = returns
    out[6] = phi
    return status


BEHAVIOURS = ("undetermined", "escape", "limit_cycle", "equilibrium")


def open_loop(f, params, initial_roll_angle: float, initial_roll_rate: float = 0.0, step: float = 1e-3,
              horizon: float = 5000.0, escape_bound: float = 1000.0, tolerance: float = 1e-7) -> OpenLoopResult:
    """Classify the unforced motion from ``(phi0, p0)`` (rad, rad/s).

    Parameters
    ----------
    f, params
        The plant's wing-rock evaluation, from :func:`wing_rock_evaluation`.
    step, horizon
        RK4 step and longest time integrated (plant time units).
    escape_bound
        ``|p|`` or ``|phi|`` beyond this counts as escape.
    tolerance
        Relative change of the Poincaré return roll rate that counts as settled.
    """
    out = np.zeros(7)
    n_max = int(math.ceil(horizon / step))
    status = _integrate(f, params, float(initial_roll_rate), float(initial_roll_angle), step, n_max,
                        escape_bound, tolerance, out)
    behaviour = BEHAVIOURS[status]
    common = dict(behaviour=behaviour, initial_roll_angle=float(initial_roll_angle),
                  initial_roll_rate=float(initial_roll_rate), step=step, horizon=horizon,
                  escape_bound=escape_bound, end_time=float(out[0]), returns=int(out[5]))
    if behaviour == "escape":
        return OpenLoopResult(**common, escape_time=float(out[1]))
    if behaviour == "limit_cycle":
        return OpenLoopResult(**common, period=float(out[2]), amplitude_roll_angle=float(out[3]),
                              amplitude_roll_rate=float(out[4]))
    if behaviour == "equilibrium":
        return OpenLoopResult(**common, equilibrium_roll_angle=float(out[6]))
    return OpenLoopResult(**common)


def origin_linearisation(f, params, eps: float = 1e-7) -> dict:
    """Jacobian of ``[p, Delta]`` w.r.t. ``[phi, p]`` at the origin (central differences)
    and its eigenvalues: the small-motion frequency and (negative) damping."""
    d_phi = (f(0.0, eps, params) - f(0.0, -eps, params)) / (2 * eps)
    d_p = (f(eps, 0.0, params) - f(-eps, 0.0, params)) / (2 * eps)
    jacobian = np.array([[0.0, 1.0], [d_phi, d_p]])
    eig = np.linalg.eigvals(jacobian)
    return {"stiffness": float(d_phi), "damping": float(d_p), "bias": float(f(0.0, 0.0, params)),
            "eigenvalues": [complex(e) for e in eig[np.argsort(-eig.real)]]}


def open_loop_analysis(scenario, initial_roll_angle=None, initial_roll_rate=None, **options) -> dict:
    """The report section of ``fsmrac analyze``: the scenario plant, aileron at zero."""
    from ..plant import PLANTS

    plant = PLANTS.get(scenario.plant.kind).build(scenario.plant)
    f, params = wing_rock_evaluation(plant)
    p0, phi0 = (float(v) for v in plant.initial_state)
    source = "scenario plant initial state"
    if initial_roll_angle is not None or initial_roll_rate is not None:
        phi0 = phi0 if initial_roll_angle is None else initial_roll_angle
        p0 = p0 if initial_roll_rate is None else initial_roll_rate
        source = "command line"
    elif phi0 == 0.0 and p0 == 0.0 and f(0.0, 0.0, params) == 0.0:
        phi0, source = DEFAULT_INITIAL_ROLL_ANGLE, "default (the scenario starts at the origin, an equilibrium)"
    result = open_loop(f, params, phi0, p0, **options)
    return {"initial_state_from": source, **result.to_dict(), "origin": origin_linearisation(f, params)}


def _section(context: AnalysisContext) -> dict:
    return {"open_loop": open_loop_analysis(context.scenario, context.options.get("open_loop_angle_rad"),
                                            context.options.get("open_loop_rate_rad_s"))}


register_analysis("open_loop", _section, order=20, summary="the plant's open-loop wing rock, aileron at zero")
