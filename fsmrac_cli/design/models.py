"""Plant matrices and reference models.

``(Ap, Bp, Bd)`` of (2.7)-(2.8) with states ``[p, phi, u, u']``; the 4-state MFC
reference model (2.13) by Ackermann on ``(Ap, Bp)`` with the rigid-body poles of
(2.10) and the actuator poles kept in place; the 2-state adaptive reference
model (3.5) ``Ar = A - B Kr``, ``Br = B Kr H``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: Rigid-body model (2.2): x = [p, phi].
A_RIGID = np.array([[0.0, 0.0], [1.0, 0.0]])
B_RIGID = np.array([[1.0], [0.0]])
#: Roll-angle selector H of (3.20).
H_ANGLE = np.array([[0.0], [1.0]])


def second_order_poles(omega: float, zeta: float) -> np.ndarray:
    """Roots of ``s^2 + 2 zeta omega s + omega^2`` (2.10)."""
    return np.roots([1.0, 2.0 * zeta * omega, omega * omega])


def plant_matrices(actuator_omega: float, actuator_zeta: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(Ap, Bp, Bd)`` of (2.7): plant with the second-order actuator."""
    w, z = actuator_omega, actuator_zeta
    ap = np.array(
        [[0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, -w * w, -2.0 * z * w]]
    )
    bp = np.array([[0.0], [0.0], [0.0], [w * w]])
    bd = np.array([[1.0], [0.0], [0.0], [0.0]])
    return ap, bp, bd


def controllability_rank(a: np.ndarray, b: np.ndarray) -> int:
    """Rank of ``[B, AB, A^2 B, ...]`` (2.9)."""
    blocks = [b]
    for _ in range(a.shape[0] - 1):
        blocks.append(a @ blocks[-1])
    return int(np.linalg.matrix_rank(np.hstack(blocks)))


def ackermann(a: np.ndarray, b: np.ndarray, poles: np.ndarray) -> np.ndarray:
    """State-feedback gain row placing ``eig(A - B K)`` at ``poles``, Ackermann's formula (2.12):

    ``K = [0 ... 0 1] C^-1 phi(A)``, ``phi(s) = prod (s - lambda_i)``, ``C`` of (2.9).
    (The thesis prints ``C`` for ``C^-1``.) Tests check it against ``control.acker``.
    """
    n = a.shape[0]
    blocks = [b]
    for _ in range(n - 1):
        blocks.append(a @ blocks[-1])
    controllability = np.hstack(blocks)
    coefficients = np.real(np.poly(poles))
    phi = np.zeros_like(a)
    for c in coefficients:
        phi = phi @ a + c * np.eye(n)
    last = np.zeros((1, n))
    last[0, -1] = 1.0
    return last @ np.linalg.solve(controllability.T, np.eye(n)).T @ phi


@dataclass(frozen=True)
class ReferenceModel:
    """``xr' = Ar xr + Br r`` with the gain that produced it (``Ar = A - B Kr``)."""

    Kr: np.ndarray
    Ar: np.ndarray
    Br: np.ndarray


def mfc_reference_model(actuator_omega, actuator_zeta, omega, zeta) -> ReferenceModel:
    """4-state reference model (2.13): rigid-body poles moved, actuator poles kept."""
    ap, bp, _ = plant_matrices(actuator_omega, actuator_zeta)
    poles = np.concatenate([second_order_poles(omega, zeta), second_order_poles(actuator_omega, actuator_zeta)])
    kr = ackermann(ap, bp, poles)
    selector = np.array([[0.0], [1.0], [0.0], [0.0]])
    return ReferenceModel(kr, ap - bp @ kr, bp @ kr @ selector)


def adaptive_reference_model(omega, zeta) -> ReferenceModel:
    """2-state reference model (3.5): ``Kr = [2 zeta omega, omega^2]``, ``Br = B Kr H``."""
    kr = ackermann(A_RIGID, B_RIGID, second_order_poles(omega, zeta))
    return ReferenceModel(kr, A_RIGID - B_RIGID @ kr, B_RIGID @ kr @ H_ANGLE)


def zoh_discretise(a: np.ndarray, b: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation ``x+ = Ad x + Bd u`` over ``step``."""
    from .linalg import expm

    n, m = a.shape[0], b.shape[1]
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = a, b
    phi = expm(block * step)
    return phi[:n, :n], phi[:n, n:]


def with_angle_integral(ar: np.ndarray, br: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Append the state ``∫ phi_r dt`` (index 1 of ``xr`` is the roll angle)."""
    n = ar.shape[0]
    a = np.zeros((n + 1, n + 1))
    a[:n, :n] = ar
    a[n, 1] = 1.0
    b = np.vstack([br, [[0.0]]])
    return a, b
