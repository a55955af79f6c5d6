"""Time-delay-margin lower bound of the L1 adaptive controller (Cao & Hovakimyan;
LITERATURE.md section 3), derived for this plant.

Plant (rigid body, states ``[p, phi]``) with the nominal feedback folded in and
the matched uncertainty linearised at the origin::

    x' = Am x + b (u_ad + theta' x),    Am = A - b Kr (3.5),  b = [1, 0]',
    theta = [a2, a1]  (the p and phi coefficients of the wing-rock term; the
                       other terms of (2.4) have zero slope at the origin)

With fast adaptation the estimate absorbs everything the predictor does not
explain, ``eta = theta' x + (u_applied - u_cmd)``, and ``u_cmd = -C(s) eta``
(plus the filtered command). Breaking the loop at the plant input
(``u_applied = v``, ``x = (sI - Am - b theta')^-1 b v``)::

    L(s) = C(s) / ((1 - C(s)) (1 - theta' H(s))),    H(s) = (sI - Am)^-1 b

(the identity ``1 + theta'(sI - Am - b theta')^-1 b = 1 / (1 - theta' H)``).
For ``C(s) = wc / (s + wc)``, ``C / (1 - C) = wc / s``. The lower bound of the
delay margin is the phase margin over the gain-crossover frequency of ``L``
(the LTI reference system's loop; L1 book, ch. 2): ``tau = PM / w_gc``, the
smallest over all crossovers. ``with_actuator`` multiplies ``L`` by the
actuator's transfer function (not part of the book's bound: the design ignores
the actuator, the simulation does not).
"""

from __future__ import annotations

import math

import numpy as np


def l1_loop(s: np.ndarray, am: np.ndarray, theta, bandwidth: float, actuator=None) -> np.ndarray:
    """``L(s)`` above at complex frequencies ``s``; ``actuator = (omega, zeta)`` multiplies it in."""
    theta = np.asarray(theta, dtype=float)
    b = np.array([1.0, 0.0])
    out = np.empty(s.shape, dtype=complex)
    for i, si in enumerate(s):
        h = np.linalg.solve(si * np.eye(2) - am, b)
        out[i] = (bandwidth / si) / (1.0 - theta @ h)
    if actuator is not None:
        w, z = actuator
        out *= w * w / (s * s + 2 * z * w * s + w * w)
    return out


def delay_margin_bound(am: np.ndarray, theta, bandwidth: float, actuator=None,
                       omega_min: float = 1e-4, omega_max: float = 1e5, points: int = 20001) -> dict:
    """Phase margin (rad), crossover (rad/s) and ``tau = PM / w_gc`` (s), the smallest over the crossovers."""
    omega = np.logspace(math.log10(omega_min), math.log10(omega_max), points)
    loop = l1_loop(1j * omega, am, theta, bandwidth, actuator)
    magnitude = np.abs(loop)
    crossings = np.nonzero(np.diff(np.sign(magnitude - 1.0)) != 0)[0]
    best = None
    for i in crossings:
        # refine the crossing by bisection on log omega
        lo, hi = math.log(omega[i]), math.log(omega[i + 1])
        f_lo = abs(l1_loop(np.array([1j * math.exp(lo)]), am, theta, bandwidth, actuator)[0]) - 1.0
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            f_mid = abs(l1_loop(np.array([1j * math.exp(mid)]), am, theta, bandwidth, actuator)[0]) - 1.0
            if (f_mid > 0) == (f_lo > 0):
                lo, f_lo = mid, f_mid
            else:
                hi = mid
        w = math.exp(0.5 * (lo + hi))
        value = l1_loop(np.array([1j * w]), am, theta, bandwidth, actuator)[0]
        margin = math.pi + math.atan2(value.imag, value.real)  # phase of -L measured from -180 deg
        margin = (margin + math.pi) % (2 * math.pi) - math.pi
        tau = margin / w if margin > 0 else 0.0
        if best is None or tau < best["delay_margin_lower_bound_s"]:
            best = {"crossover_rad_s": w, "phase_margin_deg": math.degrees(margin), "delay_margin_lower_bound_s": tau}
    return best or {"crossover_rad_s": math.nan, "phase_margin_deg": math.nan, "delay_margin_lower_bound_s": math.inf}
