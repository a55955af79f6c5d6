"""Butterworth design and second-order-section filtering without SciPy.

Same conventions as ``scipy.signal.butter(..., output="sos")`` and
``scipy.signal.sosfilt`` (tests compare both to 1e-12): analog prototype,
frequency pre-warping, bilinear transform, poles paired into biquads.
"""

from __future__ import annotations

import math

import numpy as np
from ..caches import njit


def _bilinear(zeros, poles, gain, fs):
    """Bilinear transform of an analog zpk system (zeros at infinity -> z = -1)."""
    fs2 = 2.0 * fs
    z_digital = (fs2 + zeros) / (fs2 - zeros)
    p_digital = (fs2 + poles) / (fs2 - poles)
    z_digital = np.concatenate([z_digital, -np.ones(len(poles) - len(zeros))])
    gain = gain * np.real(np.prod(fs2 - zeros) / np.prod(fs2 - poles))
    return z_digital, p_digital, gain


def butterworth_sos(order: int, band_hz, fs: float, shape: str = "lowpass") -> np.ndarray:
    """SOS rows ``[b0, b1, b2, 1, a1, a2]`` of a digital Butterworth filter.

    Parameters
    ----------
    order
        Prototype order (a bandpass has twice as many poles).
    band_hz
        Corner (lowpass) or ``(low, high)`` edges (bandpass), Hz.
    fs
        Sampling rate, Hz.
    """
    k = np.arange(-order + 1, order, 2)
    prototype = -np.exp(1j * np.pi * k / (2 * order))
    warp = lambda f: 2.0 * fs * math.tan(math.pi * f / fs)  # noqa: E731
    if shape == "lowpass":
        wc = warp(band_hz)
        zeros, poles, gain = np.zeros(0), wc * prototype, wc**order
    else:
        low, high = warp(band_hz[0]), warp(band_hz[1])
        bw, w0 = high - low, math.sqrt(low * high)
        half = prototype * bw / 2.0
        root = np.sqrt(half**2 - w0**2)
        poles = np.concatenate([half + root, half - root])
        zeros, gain = np.zeros(order), bw**order
    z, p, g = _bilinear(zeros.astype(complex), poles.astype(complex), gain, fs)
    return _zpk_to_sos(z, p, g)


def resonant_sos(peak_hz: float, damping: float, fs: float) -> np.ndarray:
    """One SOS row of the digital resonant second-order low-pass
    ``wn^2 / (s^2 + 2 zeta wn s + wn^2)`` whose magnitude peaks at ``peak_hz``.

    The magnitude of a second-order low-pass peaks at ``wn sqrt(1 - 2 zeta^2)``
    (zeta < 1/sqrt 2), with height ``1 / (2 zeta sqrt(1 - zeta^2))``; so
    ``wn = w_peak / sqrt(1 - 2 zeta^2)``. The peak is pre-warped, then bilinear.

    Parameters
    ----------
    peak_hz
        Frequency of the magnitude (and power-spectrum) peak, Hz.
    damping
        zeta, in (0, 1/sqrt 2).
    fs
        Sampling rate, Hz.
    """
    if not 0.0 < damping < math.sqrt(0.5):
        raise ValueError(f"damping {damping} has no resonant peak: it must lie in (0, 0.707)")
    wp = 2.0 * fs * math.tan(math.pi * peak_hz / fs)
    wn = wp / math.sqrt(1.0 - 2.0 * damping**2)
    root = wn * math.sqrt(1.0 - damping**2)
    poles = np.array([-damping * wn + 1j * root, -damping * wn - 1j * root])
    z, p, g = _bilinear(np.zeros(0, complex), poles, wn**2, fs)
    return _zpk_to_sos(z, p, g)


def _zpk_to_sos(z, p, gain) -> np.ndarray:
    """Pair conjugate poles (and zeros) into biquads, nearest the unit circle last."""
    p = p[np.argsort(np.abs(p))]  # ascending |p|: the most resonant section ends up last
    sections = []
    used = np.zeros(len(p), bool)
    zeros = list(z)
    for i in range(len(p)):
        if used[i]:
            continue
        used[i] = True
        if abs(p[i].imag) > 1e-12:
            j = next(j for j in range(len(p)) if not used[j] and abs(p[j] - np.conj(p[i])) < 1e-9)
            used[j] = True
            pair = [p[i], p[j]]
        else:
            j = next((j for j in range(len(p)) if not used[j] and abs(p[j].imag) <= 1e-12), None)
            pair = [p[i]] if j is None else [p[i], p[j]]
            if j is not None:
                used[j] = True
        zs = [zeros.pop(0) for _ in range(min(len(pair), len(zeros)))]
        a = np.real(np.poly(pair)) if len(pair) == 2 else np.r_[np.real(np.poly(pair)), 0.0]
        b = np.real(np.poly(zs)) if len(zs) == 2 else np.r_[np.real(np.poly(zs)), 0.0] if zs else np.array([1.0, 0, 0])
        sections.append(np.r_[b, a])
    sos = np.array(sections)
    sos[0, :3] *= gain
    return sos


@njit(cache=True)
def sosfilt(sos, x):
    """Filter ``x`` through the cascade ``sos`` from zero state (transposed direct form II)."""
    y = x.copy()
    for s in range(sos.shape[0]):
        b0, b1, b2, a1, a2 = sos[s, 0], sos[s, 1], sos[s, 2], sos[s, 4], sos[s, 5]
        w1 = 0.0
        w2 = 0.0
        for i in range(y.shape[0]):
            xi = y[i]
            yi = b0 * xi + w1
            w1 = b1 * xi - a1 * yi + w2
            w2 = b2 * xi - a2 * yi
            y[i] = yi
    return y
