"""The report's own figures (the rest come from :mod:`fsmrac_cli.plotting`, the sweeps and the analyses).

Each function draws from numbers a chapter computed and saves one PNG; none decides a verdict.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..controllers import CONTROLLERS
from ..design.linalg import expm
from ..design.models import mfc_reference_model
from ..plotting import (DEG, compare_runs, legend_outside, math_label, plain_log_ticks, pyplot,
                        save_figure, thin_signals)


def overlay(runs: list[tuple[str, dict]], path: Path, title: str, zoom=None) -> Path:
    """``(label, run)`` pairs through :func:`fsmrac_cli.plotting.compare_runs`."""
    return compare_runs([run for _, run in runs], [label for label, _ in runs], path, title, zoom=zoom)


def reference_step(path: Path, scenario) -> dict:
    """Figure 2.2: step response of the 4-state MFC reference model (2.13)."""
    ref = mfc_reference_model(scenario.actuator.omega, scenario.actuator.zeta, scenario.reference.omega,
                              scenario.reference.zeta)
    t = np.linspace(0, 40, 2001)
    n = ref.Ar.shape[0]
    block = np.zeros((n + 1, n + 1))
    block[:n, :n], block[:n, n:] = ref.Ar, ref.Br
    step = np.array([(expm(block * ti) @ np.r_[np.zeros(n), 1.0])[1] for ti in t])
    overshoot = float(step.max() - 1.0)
    rise = float(t[np.argmax(step >= 0.9)] - t[np.argmax(step >= 0.1)])
    settle = float(t[np.max(np.nonzero(np.abs(step - 1) > 0.02))]) if np.any(np.abs(step - 1) > 0.02) else 0.0
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.6), layout="constrained")
    ax.plot(t, step, color="tab:blue")
    ax.axhline(1.0, color="black", lw=0.8)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("reference roll angle per unit command")
    ax.set_title(f"reference model step response: overshoot {100 * overshoot:.1f} %, 10-90 % rise {rise:.2f} s",
                 fontsize=10)
    ax.grid(alpha=0.3)
    save_figure(fig, path)
    plt.close(fig)
    return {"overshoot": overshoot, "rise_time": rise, "settling_time_2pc": settle, "final": float(step[-1])}


def controller_label(key: str, name: str) -> str:
    """The controller label (its report colour) of a sweep's controller key, e.g.
    ``fsmrac(leakage=sigma)`` -> ``FS-MRAC (σ leakage)``; ``name`` if it cannot tell."""
    match = re.fullmatch(r"(\w+)(?:\((.*)\))?", key)
    if not match or match.group(1) not in CONTROLLERS:
        return name
    values = dict(part.split("=", 1) for part in (match.group(2) or "").split(",") if "=" in part)
    try:
        return CONTROLLERS.get(match.group(1)).config_model(**values).label()
    except ValueError:
        return name


def signal_plot(runs: list[tuple[str, dict]], name: str, path: Path, title: str, ylabel: str) -> Path:
    """One recorded signal (``name``, in degrees) of several runs on one axes."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 3.8), layout="constrained")
    for i, (label, run) in enumerate(runs):
        sig = thin_signals(run["signals"])[0]
        ax.plot(sig["time"], sig[name] * DEG, lw=1, label=label, color=["black", "tab:blue", "tab:green"][i % 3])
    ax.set_xlabel("time (s)")
    ax.set_ylabel(math_label(ylabel))
    ax.set_title(title, fontsize=10)
    ax.set_xlim(0.0, max(float(run["signals"]["time"][-1]) for _, run in runs))
    ax.grid(alpha=0.3)
    legend_outside(ax)
    save_figure(fig, path)
    plt.close(fig)
    return path


def gust_readings(panels: list[tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray]], path: Path) -> Path:
    """Figure 2.18: per gust shape ``(shape, t s, first 50 s deg, frequency rad/s, Welch PSD)`` a time
    series (left) and its spectrum and power per decade, each over its peak (right)."""
    plt = pyplot()
    fig, axes = plt.subplots(len(panels), 2, figsize=(12, 8.5), layout="constrained", sharex="col")
    for i, (shape, t, first, w, psd) in enumerate(panels):
        ax = axes[i, 0]
        ax.plot(t, first, lw=0.9, color="tab:blue")
        for level in (10.0, -15.0):
            ax.axhline(level, color="gray", ls="--", lw=0.8)
        ax.set_ylabel(f"{shape}\ngust (deg)")
        ax.grid(alpha=0.3)
        ax.set_title("seed 1, 50 s; dashed: thesis's peaks near +10 / -15 deg" if i == 0 else "", fontsize=9)
        ax = axes[i, 1]
        shown = w <= 30.0  # what the axes show; below 1e-5 of the peak is cut too
        floor = lambda y: np.where(y >= 1e-5, y, np.nan)  # noqa: E731
        ax.loglog(w[shown], floor(psd / psd.max())[shown], lw=0.9, color="tab:blue", label="power spectrum")
        ax.loglog(w[shown], floor(w * psd / np.max(w * psd))[shown], lw=0.9, color="tab:orange", ls="--",
                  label="power per decade")
        ax.axvline(1.0, color="gray", ls="--", lw=0.8)
        ax.set_xlim(0.01, 30)
        ax.set_ylim(1e-5, 2)
        ax.set_ylabel("power / its peak (1)")
        plain_log_ticks(ax.xaxis)
        plain_log_ticks(ax.yaxis)
        ax.grid(alpha=0.3, which="both")
        if i == 0:
            ax.set_title("Welch estimate of a 20000 s draw; dashed: thesis's 'peak frequencies around 1 rad/s'",
                         fontsize=9)
            legend_outside(ax)
    axes[-1, 0].set_xlabel("time (s)")
    axes[-1, 1].set_xlabel("frequency (rad/s)")
    save_figure(fig, path)
    plt.close(fig)
    return path


def gust_spectrum(curves: dict, centres: list[float], crossings: dict, seeds: int, path: Path) -> Path:
    """The gust-spectrum study: per gust shape (one axes each) and controller ``(name, colour)`` the mean RMS
    error ± its 95 % half-width against the gust centre, with the count of diverged seeds and the
    FS-MRAC/MFC crossovers. ``curves[shape]`` = ``[(name, colour, means, halves, diverged), ...]``."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(curves), figsize=(14, 4.2), layout="constrained", sharey=True)
    for ax, (shape, lines) in zip(axes, curves.items()):
        for name, colour, m, h, lost in lines:
            ax.errorbar(centres, m, yerr=h, color=colour, marker="o", ms=3, lw=1.2, capsize=2, label=name)
            for c, mean, n in zip(centres, m, lost):
                if n:
                    ax.annotate(f"{n} div", (c, mean), fontsize=7, color=colour)
        for c, kind in crossings[shape][0]:
            ax.axvline(c, color="gray", ls=":", lw=1)
        ax.set_xscale("log")
        plain_log_ticks(ax.xaxis)
        ax.set_xlabel(f"{shape} gust centre frequency (rad/s)")
        ax.set_title(f"{shape}: mean ± 95 % interval, {seeds} seeds", fontsize=9)
        ax.grid(alpha=0.3, which="both")
    axes[0].set_ylabel("RMS roll-angle error (deg)")
    legend_outside(axes[-1])
    save_figure(fig, path)
    plt.close(fig)
    return path


def monte_carlo(bars: list[tuple[int, float, float, str, str]], ticks: list[tuple[float, str]], seeds: int,
                path: Path) -> Path:
    """Bars ``(x, mean, half-width, colour, legend label or None)`` of the RMS error over seeds."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 3.8), layout="constrained")
    for x, mean, half, colour, label in bars:
        ax.bar(x, mean, yerr=half, color=colour, capsize=3, label=label)
    ax.set_xticks([x for x, _ in ticks], [text for _, text in ticks])
    ax.set_xlabel("gust shape")
    ax.set_ylabel("RMS roll-angle error (deg)")
    ax.set_title(f"challenging case, step: mean ± 95 % interval over {seeds} seeds", fontsize=10)
    legend_outside(ax)
    ax.grid(alpha=0.3, axis="y")
    save_figure(fig, path)
    plt.close(fig)
    return path
