"""MFC frequency-domain analysis: (2.38) disturbance and (2.46) noise to roll angle."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .mfc import MfcDesign
from .models import plant_matrices


@dataclass(frozen=True)
class TransferFunction:
    """``num(s) / den(s)``, coefficients in descending powers."""

    num: np.ndarray
    den: np.ndarray

    def response(self, omega: np.ndarray) -> np.ndarray:
        """``H(j omega)`` (omega in rad/s)."""
        s = 1j * np.asarray(omega, dtype=float)
        return np.polyval(self.num, s) / np.polyval(self.den, s)

    def magnitude_db(self, omega: np.ndarray) -> np.ndarray:
        return 20.0 * np.log10(np.abs(self.response(omega)))

    def phase_deg(self, omega: np.ndarray) -> np.ndarray:
        """Unwrapped phase of ``H(j omega)`` in degrees (omega ascending)."""
        return np.degrees(np.unwrap(np.angle(self.response(omega))))

    def peak(self, low=1e-3, high=1e3, points=200001) -> tuple[float, float]:
        """``(omega_peak rad/s, magnitude dB)`` on a dense log grid."""
        omega = np.logspace(np.log10(low), np.log10(high), points)
        magnitude = self.magnitude_db(omega)
        i = int(np.argmax(magnitude))
        return float(omega[i]), float(magnitude[i])


def _strip(num, den, tol=1e-9) -> TransferFunction:
    """Trim leading zeros and cancel common roots at s = 0."""
    num = np.trim_zeros(np.where(np.abs(num) < tol * np.max(np.abs(num)), 0.0, num), "f")
    den = np.trim_zeros(den, "f")
    while num.size > 1 and den.size > 1 and abs(num[-1]) < tol * np.max(np.abs(num)) and den[-1] == 0.0:
        num, den = num[:-1], den[:-1]
    return TransferFunction(num, den)


def _loop(design: MfcDesign, actuator_omega, actuator_zeta):
    """States ``[xp (4), xi]`` with ``xr = 0``: (2.34)."""
    ap, bp, bd = plant_matrices(actuator_omega, actuator_zeta)
    k = design.K
    a = np.zeros((5, 5))
    a[:4, :4] = ap - bp @ k[:, :4]
    a[:4, 4:5] = -bp * k[0, 8]
    a[4, 1] = -1.0
    return a, bp, bd, k


def disturbance_to_roll_angle(design: MfcDesign, actuator_omega, actuator_zeta) -> TransferFunction:
    """(2.38): ``x2/delta (s) = C_x2 A_ps^-1 B_d``."""
    from scipy.signal import ss2tf

    a, _, bd, _ = _loop(design, actuator_omega, actuator_zeta)
    num, den = ss2tf(a, np.vstack([bd, [[0.0]]]), np.eye(5)[[1]], np.zeros((1, 1)))
    return _strip(num[0], den)


def noise_to_roll_angle(design: MfcDesign, actuator_omega, actuator_zeta) -> TransferFunction:
    """(2.46): roll-rate noise ``n`` enters as ``-B K [n, ∫n, 0...]`` (2.41)."""
    from scipy.signal import ss2tf

    a5, bp, _, k = _loop(design, actuator_omega, actuator_zeta)
    a = np.zeros((6, 6))
    a[:5, :5] = a5
    a[:4, 5:6] = -bp * k[0, 1]
    b = np.zeros((6, 1))
    b[:4] = -bp * k[0, 0]
    b[5, 0] = 1.0
    num, den = ss2tf(a, b, np.eye(6)[[1]], np.zeros((1, 1)))
    return _strip(num[0], den)
