"""LQR model-following control (MFC), (2.14)-(2.33)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .models import ReferenceModel, mfc_reference_model, plant_matrices


@dataclass(frozen=True)
class MfcDesign:
    """The MFC design of chapter 2.

    Attributes
    ----------
    reference
        4-state reference model (2.13).
    Ao, Bou, Bor
        9-state open loop (2.18)-(2.19): ``[xp, xr, xi]``.
    Cz, Dz, Qz
        Performance vector (2.20), (2.23) and its weight (2.32).
    K
        LQR gain (2.30), ``uc = -K xs``, shape (1, 9).
    closed_loop_poles
        ``eig(Ao - Bou K)`` (2.31), rad/s.
    """

    reference: ReferenceModel
    Ao: np.ndarray
    Bou: np.ndarray
    Bor: np.ndarray
    Cz: np.ndarray
    Dz: np.ndarray
    Qz: np.ndarray
    K: np.ndarray
    closed_loop_poles: np.ndarray


def open_loop(actuator_omega, actuator_zeta, reference: ReferenceModel):
    """``(Ao, Bou, Bor)`` of (2.18): plant, reference model, integral of ``phi_r - phi`` (2.16)."""
    ap, bp, _ = plant_matrices(actuator_omega, actuator_zeta)
    ao = np.zeros((9, 9))
    ao[:4, :4] = ap
    ao[4:8, 4:8] = reference.Ar
    ao[8, 1], ao[8, 5] = -1.0, 1.0
    bou = np.vstack([bp, np.zeros((5, 1))])
    bor = np.vstack([np.zeros((4, 1)), reference.Br, [[0.0]]])
    return ao, bou, bor


def design_mfc(actuator_omega, actuator_zeta, omega, zeta, qz) -> MfcDesign:
    """LQR with cross term: ``Wx = Cz' Qz Cz``, ``Wu = Dz' Qz Dz``, ``Wxu = Cz' Qz Dz`` (2.27)."""
    import control

    reference = mfc_reference_model(actuator_omega, actuator_zeta, omega, zeta)
    ao, bou, bor = open_loop(actuator_omega, actuator_zeta, reference)
    cz = np.zeros((6, 9))
    cz[:4, :4], cz[:4, 4:8], cz[4, 8] = -np.eye(4), np.eye(4), 1.0
    dz = np.zeros((6, 1))
    dz[5, 0] = 1.0
    qz = np.diag(np.asarray(qz, dtype=float))
    gain, _, _ = control.lqr(ao, bou, cz.T @ qz @ cz, dz.T @ qz @ dz, cz.T @ qz @ dz)
    gain = np.atleast_2d(np.asarray(gain, dtype=float))
    return MfcDesign(reference, ao, bou, bor, cz, dz, qz, gain, np.linalg.eigvals(ao - bou @ gain))
