"""Figures of the laws study: the two trade-off curves and the scenario matrix.

Trade-offs (the field's way of arguing a gain: Nguyen's and Stepanyan's metrics, "high gain
shrinks the delay margin"): for each law its first tuning axis swept at the chosen values of
the others, the mean RMS roll error on the tuning seeds against (a) the measurement-path
delay margin (``fsmrac margins``' bisection, first tuning seed) and (b) the command activity
RMS(uc − u); one curve per law, the tuned point a star, points that break a constraint
hollow, the constraint drawn as a line.
"""

from __future__ import annotations

import math
from pathlib import Path

from ...plotting import DIVERGED_COLOR, _pyplot, _save, controller_color, legend_outside, plain_log_ticks

STYLES = ("-", "--", ":", "-.")


def _style(label: str, used: dict) -> tuple:
    """The law's report colour and a line style that tells apart laws whose colours coincide."""
    color = controller_color(label)
    style = STYLES[used.get(color, 0) % len(STYLES)]
    used[color] = used.get(color, 0) + 1
    return color, style


def plot_tradeoffs(curves: dict, labels: dict, constraints, directory: Path) -> list[Path]:
    """``curves``: :func:`.runs.tradeoffs`; ``labels``: law -> legend label."""
    plt = _pyplot()
    figures = []
    for name, key, xlabel, scale, line in (
            ("laws_tradeoff_delay.png", "margin_s", "measurement-path delay margin (ms)", 1e3,
             constraints.delay_margin_s * 1e3),
            ("laws_tradeoff_activity.png", "command_gap_deg", "command activity RMS(uc − u) (deg)", 1.0,
             constraints.max_command_gap_deg)):
        fig, ax = plt.subplots(figsize=(10, 4.6), layout="constrained")
        used: dict = {}
        drawn = False
        for law, rows in curves.items():
            xy = [(r[key] * scale if r[key] is not None else math.nan, r["rms_error_deg"], r) for r in rows]
            xy = [(x, y, r) for x, y, r in xy if math.isfinite(x) and math.isfinite(y)]
            if not xy:
                continue
            drawn = True
            color, style = _style(labels[law], used)
            ax.plot([x for x, _, _ in xy], [y for _, y, _ in xy], ls=style, color=color, lw=1.2, label=labels[law])
            for x, y, r in xy:
                if r["chosen"]:
                    ax.plot([x], [y], "*", color=color, ms=13, mec="black", mew=0.6)
                else:
                    ax.plot([x], [y], "o", color=color, ms=4, mfc=color if r["feasible"] else "white")
                if key == "margin_s" and r["open"]:
                    ax.annotate("", (x * 1.15, y), (x, y), arrowprops={"arrowstyle": "->", "color": color})
        ax.axvline(line, color=DIVERGED_COLOR, ls=":", lw=1.2,
                   label=f"constraint: {'≥' if key == 'margin_s' else '≤'} {line:g}")
        ax.plot([], [], "*", color="grey", ms=11, mec="black", ls="", label="tuned point")
        ax.plot([], [], "o", color="grey", mfc="white", ms=5, ls="", label="breaks a constraint")
        if drawn:
            ax.set_xscale("log")
            ax.set_yscale("log")
            plain_log_ticks(ax.xaxis)
            plain_log_ticks(ax.yaxis)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("RMS roll error, tuning seeds (deg)")
        ax.set_title(f"gain swept along each law's first tuning axis: tracking against {xlabel.split(' (')[0]}",
                     fontsize=10)
        ax.grid(alpha=0.3, which="both")
        legend_outside(ax)
        figures.append(_save(fig, directory / name))
        plt.close(fig)
    return figures


def plot_matrix(rankings: dict, labels: dict, texts: dict, directory: Path) -> Path:
    """Median RMS error (diverged = worst) of every entry on every scenario; ✕ at the top:
    the median run diverged."""
    plt = _pyplot()
    scenarios = list(rankings)
    entries = list(labels)
    fig, ax = plt.subplots(figsize=(11, 4.8), layout="constrained")
    used: dict = {}
    finite = [r["summary"].median for ranks in rankings.values() for r in ranks if math.isfinite(r["summary"].median)]
    top = max(finite) * 2 if finite else 10.0
    width = 0.8 / max(1, len(entries))
    for j, entry in enumerate(entries):
        color, _ = _style(labels[entry], used)
        xs, ys, bad = [], [], []
        for i, scenario in enumerate(scenarios):
            row = next((r for r in rankings[scenario] if r["entry"] == entry), None)
            if row is None:
                continue
            x = i - 0.4 + (j + 0.5) * width
            if math.isfinite(row["summary"].median):
                xs.append(x)
                ys.append(row["summary"].median)
            else:
                bad.append(x)
        ax.plot(xs, ys, "o", color=color, ms=5, label=labels[entry])
        if bad:
            ax.plot(bad, [top] * len(bad), "x", color=color, ms=7, mew=2)
    ax.plot([], [], "x", color=DIVERGED_COLOR, ms=7, mew=2, ls="", label="median run diverged")
    ax.set_xticks(range(len(scenarios)), [texts[s].split(" (")[0].split(":")[0] for s in scenarios], rotation=20,
                  ha="right", fontsize=8)
    ax.set_xlabel("scenario")
    ax.set_ylabel("median RMS roll error (deg)")
    ax.set_yscale("log")
    plain_log_ticks(ax.yaxis)
    ax.set_title("every entry on every scenario: median over the evaluation seeds, a diverged run counted worst",
                 fontsize=10)
    ax.grid(alpha=0.3, axis="y", which="both")
    legend_outside(ax)
    path = _save(fig, directory / "laws_scenarios.png")
    plt.close(fig)
    return path
