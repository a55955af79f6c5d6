"""Sweep plots: metric against each numeric axis (one line per group of the other
axes, mean and 95 % interval over seeds), a 2-D map for two numeric axes with
diverged cells marked, and mean +- 95 % interval per group for seed-only sweeps."""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path

import numpy as np

from ..plotting import _pyplot, _save


def _numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def interval(values: list[float]) -> tuple[float, float]:
    """Mean and half-width of the 95 % t-interval (0 for a single value)."""
    data = np.asarray(values, dtype=float)
    if data.size == 0:
        return math.nan, math.nan
    if data.size == 1:
        return float(data[0]), 0.0
    from scipy.stats import t

    half = t.ppf(0.975, data.size - 1) * data.std(ddof=1) / math.sqrt(data.size)
    return float(data.mean()), float(half)


def plot_sweep(rows: list[dict], axes: list, out_dir: Path, metric: str = "rms_error_deg") -> list[Path]:
    """All sweep plots for ``rows`` (each row has ``point`` and ``labels``)."""
    numeric = [a for a in axes if _numeric(a.values)]
    groups_of = [a for a in axes if not _numeric(a.values)]
    paths: list[Path] = []
    for axis in numeric:
        paths.append(_metric_vs_axis(rows, axis, [a for a in numeric if a is not axis] + groups_of, out_dir, metric))
    if len(numeric) == 2:
        paths.append(_map(rows, numeric[0], numeric[1], groups_of, out_dir, metric))
    if not numeric:
        paths.append(_groups(rows, groups_of, out_dir, metric))
    return paths


def _group_label(row, others) -> str:
    return ", ".join(f"{a.key}={row['labels'][a.key]}" for a in others) or "all runs"


def _metric_vs_axis(rows, axis, others, out_dir, metric) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.5), layout="constrained")
    groups = defaultdict(lambda: defaultdict(list))
    bad = defaultdict(list)
    for row in rows:
        x = float(row["point"][axis.key])
        label = _group_label(row, others)
        if row["status"] == "ok":
            groups[label][x].append(row[metric])
        else:
            bad[label].append((x, row["status"]))
    for i, label in enumerate(sorted(set(groups) | set(bad))):
        xs = sorted(groups[label])
        stats = [interval(groups[label][x]) for x in xs]
        color = f"C{i % 10}"
        if xs:
            mean = np.array([m for m, _ in stats])
            half = np.array([h for _, h in stats])
            ax.plot(xs, mean, "o-", color=color, label=label, ms=4)
            if np.any(half > 0):
                ax.fill_between(xs, mean - half, mean + half, color=color, alpha=0.2)
        if bad[label]:
            ax.plot([x for x, _ in bad[label]], [0.96] * len(bad[label]), "x", color=color, ms=9, mew=2,
                    transform=ax.get_xaxis_transform(), label=f"{label}: diverged or failed")
    values = [float(v) for v in axis.values]
    if min(values) > 0 and max(values) / min(values) > 50:
        ax.set_xscale("log")
    if ax.get_lines() and all(np.all(np.asarray(line.get_ydata()) > 0) for line in ax.get_lines() if line.get_marker() != "x"):
        ax.set_yscale("log")
    ax.set_xlabel(axis.key)
    ax.set_ylabel(metric + (" (mean, 95 % interval over seeds)" if any(len(v) > 1 for g in groups.values() for v in g.values()) else ""))
    ax.set_title(f"{metric} against {axis.key} (x near the top: diverged or failed)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7, loc="best")
    path = out_dir / f"{metric}_vs_{axis.key.replace('.', '_')}.png"
    _save(fig, path)
    plt.close(fig)
    return path


def _map(rows, ax_x, ax_y, others, out_dir, metric) -> Path:
    plt = _pyplot()
    labels = sorted({_group_label(r, others) for r in rows})
    fig, axes = plt.subplots(1, len(labels), figsize=(4.2 * len(labels) + 1, 4), layout="constrained", squeeze=False)
    xs = sorted({float(v) for v in ax_x.values})
    ys = sorted({float(v) for v in ax_y.values})
    image = None
    ok = [r[metric] for r in rows if r["status"] == "ok" and r[metric] > 0]
    low, high = (np.log10(min(ok)), np.log10(max(ok))) if ok else (0.0, 1.0)
    if high - low < 1e-9:
        low, high = low - 0.5, high + 0.5
    for panel, label in zip(axes[0], labels):
        grid = np.full((len(ys), len(xs)), np.nan)
        broken = np.zeros_like(grid, dtype=bool)
        cells = defaultdict(list)
        for row in rows:
            if _group_label(row, others) != label:
                continue
            i, j = ys.index(float(row["point"][ax_y.key])), xs.index(float(row["point"][ax_x.key]))
            if row["status"] == "ok":
                cells[(i, j)].append(row[metric])
            else:
                broken[i, j] = True
        for (i, j), values in cells.items():
            grid[i, j] = np.mean(values)
        with np.errstate(divide="ignore"):
            image = panel.imshow(np.log10(grid), origin="lower", aspect="auto", cmap="viridis", vmin=low, vmax=high)
        for i in range(len(ys)):
            for j in range(len(xs)):
                text = "diverged" if broken[i, j] else (f"{grid[i, j]:.3g}" if np.isfinite(grid[i, j]) else "")
                panel.text(j, i, text, ha="center", va="center", fontsize=7,
                           color="red" if broken[i, j] else "white", fontweight="bold" if broken[i, j] else None)
        panel.set_xticks(range(len(xs)), [f"{x:g}" for x in xs], fontsize=7, rotation=45)
        panel.set_yticks(range(len(ys)), [f"{y:g}" for y in ys], fontsize=7)
        panel.set_xlabel(ax_x.key)
        panel.set_ylabel(ax_y.key)
        panel.set_title(label, fontsize=8)
    if image is not None:
        fig.colorbar(image, ax=axes[0].tolist(), label=f"log10 {metric}")
    path = out_dir / f"map_{ax_x.key.replace('.', '_')}_{ax_y.key.replace('.', '_')}.png"
    _save(fig, path)
    plt.close(fig)
    return path


def _groups(rows, others, out_dir, metric) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8, 4.2), layout="constrained")
    labels = sorted({_group_label(r, others) for r in rows})
    for i, label in enumerate(labels):
        values = [r[metric] for r in rows if _group_label(r, others) == label and r["status"] == "ok"]
        failed = sum(1 for r in rows if _group_label(r, others) == label and r["status"] != "ok")
        mean, half = interval(values)
        ax.errorbar([i], [mean], yerr=[half], fmt="o", capsize=6, color=f"C{i % 10}")
        ax.plot(np.full(len(values), i) + np.linspace(-0.15, 0.15, len(values)), values, ".", color=f"C{i % 10}", alpha=0.4)
        if failed:
            ax.annotate(f"{failed} diverged/failed", (i, mean), textcoords="offset points", xytext=(8, 8), fontsize=7, color="red")
    ax.set_xticks(range(len(labels)), labels, fontsize=7, rotation=15)
    ax.set_ylabel(f"{metric} (mean, 95 % interval; dots = runs)")
    ax.grid(alpha=0.3)
    path = out_dir / f"{metric}_by_group.png"
    _save(fig, path)
    plt.close(fig)
    return path
