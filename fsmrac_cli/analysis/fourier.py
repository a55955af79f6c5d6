"""Fourier approximation of f(t) = t on a finite window (Figures 4.2 and 4.3).

Two readings of (4.3)-(4.6): the classical series of the T-periodic function
equal to t on [-T/2, T/2) (coefficients (4.4)-(4.6), in closed form: a_k = 0,
b_k = (T / (k pi)) (-1)^(k+1), a_0 = 0), and the least-squares fit of the same
2N + 1 basis functions on the window [0, t_f] (what adaptation can at best
reach). The error is measured on the window.
"""

from __future__ import annotations

import math

import numpy as np

from .bounds import fourier_matrix


def classical_series(t: np.ndarray, n: int, period: float) -> np.ndarray:
    k = np.arange(1, n + 1)
    b = period / (k * math.pi) * (-1.0) ** (k + 1)
    return np.sin(np.outer(t, k) * (2 * math.pi / period)) @ b


def least_squares_series(t: np.ndarray, n: int, period: float) -> np.ndarray:
    basis = fourier_matrix(t, n, period)
    coefficients, *_ = np.linalg.lstsq(basis, t, rcond=None)
    return basis @ coefficients


def errors(window: float, ns, ratios, points: int = 2001) -> dict:
    """Max |f - F| on [0, window] for each N and T / window, both readings."""
    t = np.linspace(0.0, window, points)
    out = {"window": window, "N": list(ns), "T_over_window": list(ratios), "classical": [], "least_squares": []}
    for ratio in ratios:
        period = ratio * window
        out["classical"].append([float(np.max(np.abs(t - classical_series(t, n, period)))) for n in ns])
        out["least_squares"].append([float(np.max(np.abs(t - least_squares_series(t, n, period)))) for n in ns])
    return out


def _plot_family(window: float, path, curves, title: str):
    """f(t) = t and one series per ``(label, n, period)``, both readings side by side."""
    from ..plotting import _pyplot, _save

    plt = _pyplot()
    t = np.linspace(0.0, window, 1001)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.4), layout="constrained", sharey=True)
    for ax, reading, series in ((axes[0], "classical (4.4)-(4.6)", classical_series),
                                (axes[1], "least squares on the window", least_squares_series)):
        ax.plot(t, t, color="black", lw=2, label="f(t) = t")
        for label, n, period in curves:
            ax.plot(t, series(t, n, period), lw=1, label=label)
        ax.set_title(f"{title}, {reading}", fontsize=9)
        ax.set_xlabel("time t (s)")
        ax.set_xlim(0.0, window)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("f(t) and its series F(t) (s)")
    handles, labels = axes[0].get_legend_handles_labels()  # the thesis's layout, the legend below the data
    fig.legend(handles, labels, loc="outside lower center", ncol=len(labels), fontsize=8, frameon=False)
    _save(fig, path)
    plt.close(fig)
    return path


def plot_periods(window: float, path, n: int = 10, ratios=(1.0, 2.0, 3.0, 4.0)):
    """Figure 4.2: f(t) = t and its series for several periods T, fixed N."""
    return _plot_family(window, path, [(f"T = {r:g} x window", n, r * window) for r in ratios], f"N = {n}")


def plot_lengths(window: float, path, ratio: float = 4.0, ns=(1, 2, 5, 10, 20)):
    """Figure 4.3: the series for several lengths N, fixed T."""
    return _plot_family(window, path, [(f"N = {n}", n, ratio * window) for n in ns], f"T = {ratio:g} x window")
