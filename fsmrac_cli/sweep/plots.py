"""Sweep plots: a metric against each numeric axis (one line per group of the
other axes), a 2-D map for two numeric axes, and the spread per group for
sweeps without a numeric axis.

Labels come from the schema (:func:`fsmrac_cli.quantities.key_quantity`: names
and units, seconds below 0.1 s shown in ms), legends in words (a controller by
its label, in its report colour), outside the data. Lines are the mean over
seeds of the runs that stayed bounded; the band is the 95 % t-interval, drawn
only with at least :data:`MIN_BAND` seeds, and the figure says n. Diverged or
failed runs are marked (✕ at the top of the axes, or a hatched map cell) and
the legend explains the mark.
"""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path

import numpy as np

from ..plotting import (DIVERGED_COLOR, _pyplot, _save, controller_color, legend_outside, math_label,
                        plain_log_ticks)
from ..quantities import key_quantity, metric_quantity

#: fewest seeds for which a 95 % interval is drawn (the t-interval's half-width is
#: 12.7 σ/√n for n = 2, 4.3 σ/√n for 3, 2.8 σ/√n for 5): fewer would swamp the lines
MIN_BAND = 5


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


def plot_sweep(rows: list[dict], axes: list, out_dir: Path, metric: str = "rms_error_deg", scenario=None) -> list[Path]:
    """All sweep plots for ``rows`` (each row has ``point``, ``labels`` and, from
    :func:`~.run.run_sweep`, ``words``); ``scenario`` (the base) names the keys."""
    numeric = [a for a in axes if _numeric(a.values)]
    groups_of = [a for a in axes if not _numeric(a.values)]
    paths: list[Path] = []
    for axis in numeric:
        paths.append(_metric_vs_axis(rows, axis, [a for a in numeric if a is not axis] + groups_of, out_dir, metric,
                                     scenario))
    if len(numeric) == 2:
        paths.append(_map(rows, numeric[0], numeric[1], groups_of, out_dir, metric, scenario))
    if not numeric:
        paths.append(_groups(rows, groups_of, out_dir, metric, scenario))
    return paths


def _words(row, axis, scenario) -> str:
    words = (row.get("words") or {}).get(axis.key)
    if words:
        return words
    value = row["point"][axis.key]
    return key_quantity(axis.key, scenario).text(value, axis.values if _numeric(axis.values) else ())


def _group(row, others, scenario) -> tuple[str, str]:
    """``(label, colour key)`` of a row's group: the other axes' values in words; the
    colour follows the controller when a component section is among them."""
    parts = [_words(row, a, scenario) for a in others]
    label = ", ".join(parts) or "all runs"
    section = [_words(row, a, scenario) for a in others if not _numeric(a.values)]
    return label, (section[0] if section else label)


def _seed_count(rows) -> int:
    per_point = defaultdict(int)
    for row in rows:
        per_point[tuple(sorted((k, str(v)) for k, v in row["point"].items()))] += 1
    return max(per_point.values()) if per_point else 0


def _metric_vs_axis(rows, axis, others, out_dir, metric, scenario) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 4.5), layout="constrained")
    xq, mq = key_quantity(axis.key, scenario), metric_quantity(metric)
    units, factor = xq.scale(axis.values)
    groups = defaultdict(lambda: defaultdict(list))
    bad = defaultdict(lambda: defaultdict(int))
    colour_of, order = {}, []
    for row in rows:
        x = float(row["point"][axis.key])
        label, colour_key = _group(row, others, scenario)
        if label not in colour_of:
            order.append(label)
        colour_of[label] = colour_key
        if row["status"] == "ok" and np.isfinite(row[metric]):
            groups[label][x].append(row[metric])
        else:
            bad[label][x] += 1
    n = _seed_count(rows)
    stats = {}
    for label in order:
        xs = sorted(groups[label])
        pairs = [interval(groups[label][x]) for x in xs]
        stats[label] = (xs, np.array([m for m, _ in pairs]), np.array([h for _, h in pairs]),
                        [len(groups[label][x]) for x in xs])
    means = np.concatenate([v[1] for v in stats.values()]) if stats else np.array([])
    log_y = bool(means.size) and np.all(means > 0) and means.max() / means.min() > 20
    styles = ["o-", "s--", "^:", "d-."]
    used = defaultdict(int)
    banded = False
    for label in order:
        color = controller_color(colour_of[label])
        style = styles[used[color] % len(styles)]
        used[color] += 1
        xs, mean, half, counts = stats[label]
        if xs:
            ax.plot(xs, mean, style, color=color, ms=4, label=label)
            if min(counts) >= MIN_BAND and np.any(half > 0):
                lower = mean - half
                if log_y:  # a log axis cannot show a band through zero: it stops at a tenth of the mean
                    lower = np.maximum(lower, 0.1 * mean)
                ax.fill_between(xs, lower, mean + half, color=color, alpha=0.18, lw=0)
                banded = True
        if bad[label]:
            marks = sorted(bad[label])
            failed = sum(bad[label][x] for x in marks)
            total = failed + sum(len(v) for v in groups[label].values())
            ax.plot(marks, [0.97] * len(marks), "x", color=color, mec=DIVERGED_COLOR if len(order) == 1 else color,
                    ms=9, mew=2, transform=ax.get_xaxis_transform(), clip_on=False,
                    label=f"{label}: ✕ diverged or failed ({failed} of {total} runs)")
    values = [float(v) for v in axis.values]
    if min(values) > 0 and max(values) / min(values) >= 8:
        ax.set_xscale("log")
        plain_log_ticks(ax.xaxis, values, factor)
    else:
        ax.set_xticks(sorted(set(values)), [f"{v * factor:g}" for v in sorted(set(values))])
    ticks = sorted(set(values))
    scaled = np.log10(ticks) if ax.get_xscale() == "log" else np.asarray(ticks)
    gaps = np.diff(scaled) / ((scaled[-1] - scaled[0]) or 1.0)
    if len(ticks) > 6 or (gaps.size and gaps.min() < 0.12):  # close values: slanted labels stay apart
        ax.tick_params(axis="x", labelrotation=45, labelsize=8)
    data_lines = [line for line in ax.get_lines() if line.get_marker() != "x"]
    ys = np.concatenate([np.asarray(line.get_ydata(), dtype=float) for line in data_lines]) if data_lines else np.array([])
    if log_y:
        ax.set_yscale("log")
        plain_log_ticks(ax.yaxis)
    if ys.size:
        low, high = float(np.nanmin(ys)), float(np.nanmax(ys))
        for collection in ax.collections:  # bands
            for path in collection.get_paths():
                low, high = min(low, float(path.vertices[:, 1].min())), max(high, float(path.vertices[:, 1].max()))
        if ax.get_yscale() == "log":
            ax.set_ylim(low / 1.3, high * 1.6)  # room for the ✕ row at the top
        else:
            span = high - low or abs(high) or 1.0
            ax.set_ylim(low - 0.08 * span, high + 0.2 * span)
    span = (min(values), max(values))
    if ax.get_xscale() == "log":
        ax.set_xlim(span[0] / 1.25, span[1] * 1.25)
    else:
        pad = 0.05 * ((span[1] - span[0]) or abs(span[0]) or 1.0)
        ax.set_xlim(span[0] - pad, span[1] + pad)
    ax.set_xlabel(math_label(xq.label(axis.values)))
    if n > 1:
        seeds = f"mean of n = {n} seeds per point" + (", band: 95 % interval" if banded else
                                                      f" (no band below n = {MIN_BAND})")
    else:
        seeds = "one run per point"
    ax.set_ylabel(math_label(mq.label()))
    ax.set_title(seeds, fontsize=9)
    ax.grid(alpha=0.3, which="major")
    legend_outside(ax)
    path = out_dir / f"{metric}_vs_{axis.key.replace('.', '_')}.png"
    _save(fig, path)
    plt.close(fig)
    return path


def _map(rows, ax_x, ax_y, others, out_dir, metric, scenario) -> Path:
    from matplotlib.colors import LogNorm, Normalize
    from matplotlib.patches import Patch

    plt = _pyplot()
    labels = []
    for row in rows:
        label = _group(row, others, scenario)[0]
        if label not in labels:
            labels.append(label)
    fig, axes = plt.subplots(1, len(labels), figsize=(4.4 * len(labels) + 2.2, 4.2), layout="constrained",
                             squeeze=False)
    xs = sorted({float(v) for v in ax_x.values})
    ys = sorted({float(v) for v in ax_y.values})
    xq, yq, mq = key_quantity(ax_x.key, scenario), key_quantity(ax_y.key, scenario), metric_quantity(metric)
    (_, fx), (_, fy) = xq.scale(xs), yq.scale(ys)
    ok = [r[metric] for r in rows if r["status"] == "ok" and np.isfinite(r[metric]) and r[metric] > 0]
    norm = (LogNorm(min(ok), max(ok)) if ok and max(ok) / min(ok) > 10 else
            Normalize(min(ok) if ok else 0.0, max(ok) if ok and max(ok) > min(ok) else (min(ok) + 1 if ok else 1.0)))
    image = None
    any_broken = False
    for panel, label in zip(axes[0], labels):
        grid = np.full((len(ys), len(xs)), np.nan)
        broken = np.zeros_like(grid, dtype=bool)
        cells = defaultdict(list)
        for row in rows:
            if _group(row, others, scenario)[0] != label:
                continue
            i, j = ys.index(float(row["point"][ax_y.key])), xs.index(float(row["point"][ax_x.key]))
            if row["status"] == "ok" and np.isfinite(row[metric]):
                cells[(i, j)].append(row[metric])
            else:
                broken[i, j] = True
        for (i, j), values in cells.items():
            grid[i, j] = np.mean(values)
        image = panel.imshow(np.ma.masked_invalid(grid), origin="lower", aspect="auto", cmap="viridis", norm=norm)
        for i in range(len(ys)):
            for j in range(len(xs)):
                if broken[i, j]:
                    any_broken = True
                    panel.add_patch(plt.Rectangle((j - 0.5, i - 0.5), 1, 1, facecolor="none", edgecolor=DIVERGED_COLOR,
                                                  hatch="xx", lw=0))
                    panel.text(j, i, "diverged", ha="center", va="center", fontsize=7, color=DIVERGED_COLOR,
                               fontweight="bold", bbox={"facecolor": "white", "edgecolor": "none", "pad": 1.5})
                elif np.isfinite(grid[i, j]):
                    bright = norm(grid[i, j]) > 0.6
                    panel.text(j, i, f"{grid[i, j]:.3g}", ha="center", va="center", fontsize=7,
                               color="black" if bright else "white")
        panel.set_xticks(range(len(xs)), [f"{x * fx:g}" for x in xs], fontsize=8)
        panel.set_yticks(range(len(ys)), [f"{y * fy:g}" for y in ys], fontsize=8)
        panel.set_xlabel(math_label(xq.label(xs)))
        panel.set_ylabel(math_label(yq.label(ys)))
        panel.set_title(label, fontsize=9, color=controller_color(label) if others else "black")
    if image is not None:
        bar = fig.colorbar(image, ax=axes[0].tolist(), label=math_label(mq.label()) + ", mean over seeds", shrink=0.9)
        if isinstance(norm, LogNorm):
            plain_log_ticks(bar.ax.yaxis)
            from matplotlib.ticker import FuncFormatter, LogLocator

            bar.ax.yaxis.set_minor_locator(LogLocator(subs=(2, 5)))
            bar.ax.yaxis.set_minor_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    if any_broken:
        fig.legend(handles=[Patch(facecolor="none", edgecolor=DIVERGED_COLOR, hatch="xx",
                                  label="diverged or failed (any seed)")],
                   loc="outside lower center", fontsize=8, frameon=False)
    fig.suptitle(math_label(f"{mq.name}: {xq.name} × {yq.name}"), fontsize=10)
    path = out_dir / f"map_{ax_x.key.replace('.', '_')}_{ax_y.key.replace('.', '_')}.png"
    _save(fig, path)
    plt.close(fig)
    return path


def _is_section(axis) -> bool:
    """A sweep axis over whole component sections (``controller: [{kind: mfc}, ...]``)."""
    from ..config import COMPONENTS

    return axis.key in COMPONENTS


def _value_text(row, axis, scenario) -> str:
    """A row's value on ``axis`` for a tick label: a section in words, a number in the
    axis's display units, anything else as written."""
    if _is_section(axis):
        return _words(row, axis, scenario)
    value = row["point"][axis.key]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        _, factor = key_quantity(axis.key, scenario).scale(axis.values)
        return f"{float(value) * factor:g}"
    return str(row["labels"][axis.key])


def _groups(rows, others, out_dir, metric, scenario) -> Path:
    """Sweeps without a numeric axis: the runs (dots), their mean and, from
    :data:`MIN_BAND` runs on, the 95 % interval, per category of the axes; a
    section axis (the controller) is the colour, side by side in each category."""
    from matplotlib.lines import Line2D

    plt = _pyplot()
    mq = metric_quantity(metric)
    colour_axis = next((a for a in others if _is_section(a)), None)
    x_axes = [a for a in others if a is not colour_axis] or ([colour_axis] if colour_axis else [])
    categories, colours, cells = [], [], defaultdict(list)
    for row in rows:
        category = "\n".join(_value_text(row, a, scenario) for a in x_axes) or "all runs"
        colour = _words(row, colour_axis, scenario) if colour_axis else category
        if category not in categories:
            categories.append(category)
        if colour not in colours:
            colours.append(colour)
        cells[(category, colour)].append(row)
    dodge = colour_axis is not None and x_axes != [colour_axis]
    width = 0.8 / len(colours) if dodge else 0.8
    fig, ax = plt.subplots(figsize=(min(13.0, max(8.0, 1.1 * len(categories) * (len(colours) if dodge else 1) + 4)), 4.4),
                           layout="constrained")
    banded = bad_any = False
    counts = set()
    ys = []
    for i, category in enumerate(categories):
        for j, colour in enumerate(colours):
            members = cells.get((category, colour))
            if not members:
                continue
            x = i + ((j - (len(colours) - 1) / 2) * width if dodge else 0.0)
            values = [r[metric] for r in members if r["status"] == "ok" and np.isfinite(r[metric])]
            color = controller_color(colour)
            n = len(values)
            counts.add(n)
            if n:
                mean, half = interval(values)
                spread = np.linspace(-0.3, 0.3, n) * width if n > 1 else np.zeros(1)
                ax.plot(x + spread, values, ".", color=color, alpha=0.45)
                if n >= MIN_BAND:
                    ax.errorbar([x], [mean], yerr=[half], fmt="o", capsize=5, color=color, ms=7)
                    banded = True
                    ys += [mean - half, mean + half]
                else:
                    ax.plot([x], [mean], "o", color=color, ms=7)
                ys += values
            failed = len(members) - n
            if failed:
                bad_any = True
                ax.plot([x], [0.97], "x", color=DIVERGED_COLOR, ms=9, mew=2, transform=ax.get_xaxis_transform())
                ax.annotate(f"{failed}/{len(members)}", (x, 0.97), xycoords=("data", "axes fraction"),
                            textcoords="offset points", xytext=(0, -14), ha="center", fontsize=7, color=DIVERGED_COLOR)
    handles = [Line2D([], [], ls="", marker="o", ms=7, color=controller_color(c), label=c) for c in colours
               if dodge or len(colours) > 1]
    spread = (f"n = {min(counts)} runs each" if len(counts) == 1 else f"n = {min(counts)}–{max(counts)} runs")
    handles.append(Line2D([], [], ls="", marker="o", ms=7, color="gray",
                          label="mean" + (", 95 % interval" if banded else f" (interval from n = {MIN_BAND})")))
    handles.append(Line2D([], [], ls="", marker=".", color="gray", alpha=0.6, label=f"single runs ({spread})"))
    if bad_any:
        handles.append(Line2D([], [], ls="", marker="x", ms=9, mew=2, color=DIVERGED_COLOR,
                              label="diverged or failed (count/runs)"))
    ax.set_xticks(range(len(categories)), categories, fontsize=8)
    ax.set_xlim(-0.6, len(categories) - 0.4)
    if ys:
        low, high = float(np.nanmin(ys)), float(np.nanmax(ys))
        span = high - low or abs(high) or 1.0
        ax.set_ylim(low - 0.1 * span, high + 0.25 * span)
    ax.set_xlabel(", ".join(math_label(key_quantity(a.key, scenario).name) for a in x_axes) or "runs")
    ax.set_ylabel(math_label(mq.label()))
    ax.set_title(math_label(f"{mq.name} over seeds"), fontsize=10)
    ax.grid(alpha=0.3, axis="y")
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8,
              frameon=False)
    path = out_dir / f"{metric}_by_group.png"
    _save(fig, path)
    plt.close(fig)
    return path
