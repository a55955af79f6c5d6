"""Small dense linear algebra without importing SciPy (keeps a run's start-up short).

The matrices here are at most 6 x 6; tests check both functions against
``scipy.linalg`` to 1e-13.
"""

from __future__ import annotations

import numpy as np


def expm(a: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring with a degree-18 Taylor polynomial.

    For ``||A / 2^s|| <= 0.5`` the truncation error is below 1e-19 relative, so
    the result is accurate to rounding for the small, well-scaled matrices of
    this tool (ZOH discretisation over a plant step).
    """
    a = np.asarray(a, dtype=float)
    norm = np.linalg.norm(a, 1)
    squarings = max(0, int(np.ceil(np.log2(norm / 0.5)))) if norm > 0.5 else 0
    scaled = a / (2.0**squarings)
    result = np.eye(a.shape[0])
    term = np.eye(a.shape[0])
    for k in range(1, 19):
        term = term @ scaled / k
        result = result + term
    for _ in range(squarings):
        result = result @ result
    return result


def solve_lyapunov(a: np.ndarray, q: np.ndarray) -> np.ndarray:
    """``X`` with ``A X + X A' = Q`` by the Kronecker form (for small ``A``)."""
    a = np.asarray(a, dtype=float)
    n = a.shape[0]
    eye = np.eye(n)
    system = np.kron(eye, a) + np.kron(a, eye)
    x = np.linalg.solve(system, np.asarray(q, dtype=float).reshape(-1, order="F"))
    return x.reshape((n, n), order="F")
