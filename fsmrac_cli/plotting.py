"""PNG plots of runs (Agg backend). Degrees at this edge only."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .storage import atomic_path

DEG = 180.0 / np.pi
COLORS = {"command": "black", "reference": "tab:blue", "runs": ["tab:green", "tab:red", "tab:brown", "tab:purple",
                                                               "tab:orange", "tab:cyan", "tab:pink", "tab:olive"]}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path: Path) -> Path:
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    return path


#: Points per line at most: a figure is ~900 px wide, more points only cost time.
MAX_POINTS = 6000


def _thin(signals: dict, weights=None):
    """Every k-th sample so that a line has at most MAX_POINTS points."""
    stride = max(1, len(signals["time"]) // MAX_POINTS)
    thin = {k: v[::stride] for k, v in signals.items()}
    return thin, (None if weights is None else weights[::stride])


def plot_result(result, directory: Path, stem: str) -> list[Path]:
    """The five figures of one run; returns the files written."""
    plt = _pyplot()
    s, weights = _thin(result.signals, result.weights)
    t = s["time"]
    title = f"{result.scenario.name} ({result.scenario.controller.kind})"
    if not result.ok:
        title += f" — DIVERGED at {result.diverged_at:.3f} s"
    paths: list[Path] = []

    def figure(name: str, ylabel: str):
        fig, ax = plt.subplots(figsize=(8, 3.6), layout="constrained")
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("time (s)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        return fig, ax

    fig, ax = figure("roll_angle", "roll angle (deg)")
    ax.plot(t, s["command"] * DEG, color=COLORS["command"], lw=1, label="command")
    ax.plot(t, s["reference_roll_angle"] * DEG, color=COLORS["reference"], lw=1.5, label="reference model")
    ax.plot(t, s["roll_angle"] * DEG, color=COLORS["runs"][0], lw=1, label="plant")
    ax.legend(loc="best", fontsize=8)
    paths.append(_save(fig, directory / f"{stem}_roll_angle.png"))
    plt.close(fig)

    fig, ax = figure("tracking_error", "roll angle - reference (deg)")
    ax.plot(t, (s["roll_angle"] - s["reference_roll_angle"]) * DEG, color="tab:red", lw=1)
    paths.append(_save(fig, directory / f"{stem}_tracking_error.png"))
    plt.close(fig)

    fig, ax = figure("aileron", "aileron (deg)")
    ax.plot(t, s["aileron_command"] * DEG, color="tab:gray", lw=0.8, label="commanded uc")
    ax.plot(t, s["aileron"] * DEG, color="tab:green", lw=1, label="actuated u")
    ax.legend(loc="best", fontsize=8)
    paths.append(_save(fig, directory / f"{stem}_aileron.png"))
    plt.close(fig)

    fig, ax = figure("disturbance", "equivalent aileron (deg)")
    ax.plot(t, (s["wing_rock"] + s["gust"]) * DEG, color="black", lw=1, label="true matched disturbance")
    if weights is not None:
        ax.plot(t, s["adaptive_input"] * DEG, color="tab:orange", lw=1, label="adaptive estimate uad")
    ax.legend(loc="best", fontsize=8)
    paths.append(_save(fig, directory / f"{stem}_disturbance.png"))
    plt.close(fig)

    if weights is not None:
        fig, ax = figure("weights", "adaptive weight")
        ax.plot(t, weights, lw=0.8)
        if len(result.basis_labels) <= 8:
            ax.legend(result.basis_labels, fontsize=7, ncol=4)
        paths.append(_save(fig, directory / f"{stem}_weights.png"))
        plt.close(fig)
    return paths


def compare_runs(runs: Sequence[dict], labels: Sequence[str], out: Path, title: str = "", zoom=None) -> Path:
    """Overlay roll angles of several runs (thesis Figures 4.6, 4.8): command,
    reference of the first run, one labelled line per run. ``zoom =
    ((t0, t1), (y0, y1))`` (s, deg) adds a second panel at full resolution."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2 if zoom else 1, figsize=(13 if zoom else 9, 4.2), layout="constrained",
                             squeeze=False)
    for k, ax in enumerate(axes[0]):
        first = runs[0]["signals"] if k else _thin(runs[0]["signals"])[0]
        ax.plot(first["time"], first["command"] * DEG, color=COLORS["command"], lw=1, label="command")
        ax.plot(first["time"], first["reference_roll_angle"] * DEG, color=COLORS["reference"], lw=1.8,
                label="reference model")
        for i, (run, label) in enumerate(zip(runs, labels)):
            sig = run["signals"] if k else _thin(run["signals"])[0]
            status = run["attrs"].get("status", "ok")
            suffix = "" if status == "ok" else f" (diverged at {float(run['attrs'].get('diverged_at')):.2f} s)"
            ax.plot(sig["time"], sig["roll_angle"] * DEG, color=COLORS["runs"][i % len(COLORS["runs"])], lw=1,
                    label=label + suffix)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("roll angle (deg)")
        ax.grid(alpha=0.3)
        if k:
            ax.set_xlim(*zoom[0])
            ax.set_ylim(*zoom[1])
            ax.set_title("zoom", fontsize=9)
        else:
            ax.set_title(title or "comparison", fontsize=10)
            ax.legend(loc="best", fontsize=8)
            kept = [r["signals"] for r in runs if r["attrs"].get("status", "ok") == "ok"] or [runs[0]["signals"]]
            values = np.concatenate([np.r_[sig["roll_angle"], sig["command"]] * DEG for sig in kept])
            low, high = float(values.min()), float(values.max())
            margin = 0.15 * (high - low or 1.0)
            ax.set_ylim(low - margin, high + margin)  # a diverged run must not flatten the others
    _save(fig, out)
    plt.close(fig)
    return out
