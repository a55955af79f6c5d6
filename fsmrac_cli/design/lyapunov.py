"""Lyapunov matrix of the adaptive laws, (3.9): ``Ar' P + P Ar + R = 0``."""

from __future__ import annotations

import numpy as np


def lyapunov_p(ar: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Symmetric positive-definite ``P`` solving (3.9) for Hurwitz ``Ar``."""
    from .linalg import solve_lyapunov

    p = solve_lyapunov(ar.T, -np.asarray(r, dtype=float))
    return 0.5 * (p + p.T)
