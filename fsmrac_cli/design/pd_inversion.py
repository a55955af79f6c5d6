"""PD + approximate-inversion nominal law of Chowdhary's set-ups (LITERATURE.md section 2).

With the reference model ``phi_rm'' = nu_rm = omega^2 (r - phi_rm) - 2 zeta omega p_rm``
(the 2-state model (3.5), ``Kr = [2 zeta omega, omega^2]``) and the control
effectiveness ``L_delta``::

    nu = nu_rm + Kp (phi_rm - phi) + Kd (p_rm - p) - nu_ad,     delta_cmd = nu / L_delta

so the tracking error ``e = x - x_rm`` (states ``[p, phi]``, our order) obeys
``e' = A e + B (Delta - nu_ad)`` with::

    A = [[-Kd, -Kp], [1, 0]],   B = [1, 0]^T,   A' P + P A + Q = 0

(Chowdhary writes ``[phi, p]`` and ``A = [[0, 1], [-Kp, -Kd]]``: the same matrix,
states swapped). The adaptive update uses ``s = e' P B``. With ``Kp = omega^2``
and ``Kd = 2 zeta omega`` the law equals the thesis's nominal law (3.19)
``un = -Kr x + Kr H r``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .lyapunov import lyapunov_p
from .models import B_RIGID


@dataclass(frozen=True)
class PdInversionDesign:
    """``A`` (error dynamics), ``P`` (Lyapunov), ``PB`` and the closed-loop error poles."""

    A: np.ndarray
    P: np.ndarray
    PB: np.ndarray
    poles: np.ndarray


def pd_error_dynamics(kp: float, kd: float) -> np.ndarray:
    """``A`` of ``e' = A e + B (Delta - nu_ad)``, states ``[p, phi]``."""
    return np.array([[-kd, -kp], [1.0, 0.0]])


def design_pd_inversion(kp: float, kd: float, q=(1.0, 1.0)) -> PdInversionDesign:
    """``P`` from ``A' P + P A + Q = 0``, ``Q = diag(q)`` (``q`` in the order ``[p, phi]``)."""
    if not (kp > 0 and kd > 0):
        raise ValueError(f"Kp and Kd must be > 0 for Hurwitz error dynamics, got Kp={kp}, Kd={kd}")
    a = pd_error_dynamics(kp, kd)
    p = lyapunov_p(a, np.diag(np.asarray(q, dtype=float)))
    return PdInversionDesign(a, p, (p @ B_RIGID)[:, 0], np.linalg.eigvals(a))
