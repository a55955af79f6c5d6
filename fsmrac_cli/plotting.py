"""PNG figures of runs and comparisons (Agg backend). Degrees at this edge only.

Every figure the tool draws follows the same rules (``tests/test_figures.py``,
the look test, checks them on matplotlib's objects):

* axis labels are quantities with units (:mod:`fsmrac_cli.quantities`);
* legends are in words and sit outside the data (right of the axes);
* one colour per controller label in every figure of a report
  (:func:`controller_color`); command black, reference model blue;
* a diverged run is marked and explained in the legend, and clipped to the
  range of the runs that stayed bounded;
* every line's data lie within its axes' limits; log axes carry plain ticks.
"""

from __future__ import annotations

import contextlib
import re
import zlib
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from .controllers import CONTROLLERS
from .quantities import component_words
from .simulation.recorded import SIGNALS
from .storage import atomic_path

DEG = 180.0 / np.pi
COMMAND_COLOR, REFERENCE_COLOR, DIVERGED_COLOR = "black", "tab:blue", "crimson"
#: controller colours (no black or blue: those are the command and the reference model)
#: nor red: that marks divergence
PALETTE = ("tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:cyan", "tab:pink", "tab:olive", "tab:gray",
           "#8c6d31", "#393b79", "#637939", "#7b4173")
_ASSIGNED: dict[str, str] = {}
#: kept for callers of the 0.1 module
COLORS = {"command": COMMAND_COLOR, "reference": REFERENCE_COLOR, "runs": list(PALETTE)}

#: when a list, every saved figure is appended as (path, figure): the look test's hook
RECORDED: Optional[list] = None


def controller_color(label: str) -> str:
    """The colour of a controller label (``"FS-MRAC (σ leakage)"``), the same in every
    figure of a report. A label that starts with a registered controller's title
    starts at that controller's palette slot (registry order), any other at a slot
    picked by a hash of the label; a slot already taken in this process by another
    label moves it to the next free one (variants of one controller, in the order
    they are first drawn)."""
    if label not in _ASSIGNED:
        start = zlib.crc32(label.encode()) % len(PALETTE)
        for i, title in enumerate(_controller_titles()):
            if label == title or label.startswith(title + " ("):
                start = i
                break
        taken = set(_ASSIGNED.values())
        color = PALETTE[start]
        for k in range(len(PALETTE)):
            color = PALETTE[(start + k) % len(PALETTE)]
            if color not in taken:
                break
        _ASSIGNED[label] = color
    return _ASSIGNED[label]


def _controller_titles() -> list[str]:
    return [spec.config_model.model_config.get("title") or spec.name for spec in sorted(CONTROLLERS, key=lambda s: s.name)]


def pyplot():
    """matplotlib.pyplot on the Agg backend (files only, no window)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path) -> Path:
    """Write ``fig`` to ``path`` as PNG atomically (recorded for the figure tests)."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=110)
    if RECORDED is not None:
        RECORDED.append((path, fig))
    return path


@contextlib.contextmanager
def recording():
    """``with recording() as figures:`` collects every figure saved inside."""
    global RECORDED
    previous, RECORDED = RECORDED, []
    try:
        yield RECORDED
    finally:
        RECORDED = previous


def math_label(text: str) -> str:
    """``"actuator ω_c (rad/s)"`` -> ``"actuator $ω_{c}$ (rad/s)"``: subscripts typeset."""
    return re.sub(r"(?<![\w$])([^\W\d_]+)_(\w+)", r"$\1_{\2}$", text)


def legend_outside(ax, **kwargs):
    """The axes' legend right of the axes, out of the data (constrained layout makes room)."""
    handles, labels = ax.get_legend_handles_labels()
    if not handles:
        return None
    return ax.legend(handles, [math_label(label) for label in labels], loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0,
                     fontsize=8, frameon=False, **kwargs)


def plain_log_ticks(axis, values: Optional[Sequence[float]] = None, factor: float = 1.0) -> None:
    """Plain numbers (``0.1``, ``3``, ``100``) on a log axis instead of ``3 × 10⁰``; with
    ``values`` the ticks are exactly those (times ``factor`` in the labels). A view
    narrower than about a decade labels its minor ticks too, so it never goes bare."""
    from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, NullLocator

    plain = FuncFormatter(lambda v, _: f"{v * factor:g}")
    if values is not None:
        ticks = sorted({float(v) for v in values})
        axis.set_major_locator(FixedLocator(ticks))
        axis.set_minor_locator(NullLocator())
        axis.set_major_formatter(plain)
        return

    def minor(v, _):
        low, high = sorted(axis.get_view_interval())
        if low > 0 and high / low < 15.0:
            return f"{v * factor:.2g}"
        return ""

    axis.set_major_formatter(plain)
    axis.set_minor_locator(LogLocator(subs=(2.0, 3.0, 5.0)))
    axis.set_minor_formatter(FuncFormatter(minor))


#: Points per line at most: a figure is ~900 px wide, more points only cost time.
MAX_POINTS = 6000


def thin_signals(signals: dict, weights=None):
    """Every k-th sample so that a line has at most MAX_POINTS points."""
    n = len(signals["time"])
    stride = max(1, n // MAX_POINTS)
    index = np.arange(0, n, stride)
    if n and index[-1] != n - 1:
        index = np.r_[index, n - 1]  # the last sample too: lines end where the run ends
    thin = {k: v[index] for k, v in signals.items()}
    return thin, (None if weights is None else weights[index])


#: the earlier private names, still used inside the package
_pyplot, _save, _thin = pyplot, save_figure, thin_signals


#: SI units of a record signal -> (shown units, factor): degrees at this edge only
_SHOWN = {"rad": ("deg", DEG), "rad/s": ("deg/s", DEG), "rad/s^2": ("deg/s²", DEG)}


def shown(name: str, info: Optional[dict] = None) -> tuple[str, float]:
    """Units a figure shows a record signal in, and the factor from its declared SI
    units (``info``: a run's ``signal_info``, else :data:`simulation.recorded.SIGNALS`)."""
    if info is None or name not in info:
        info = SIGNALS
    units = info[name][0] if name in info else ""
    return _SHOWN.get(units, (units, 1.0))


def _held_command(t: np.ndarray, command: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The command as the controller holds it, without a change at the final sample
    (a step sequence's next period begins exactly at the end and lasts no time)."""
    if len(command) > 1 and command[-1] != command[-2]:
        return t[:-1], command[:-1]
    return t, command


def basis_groups(labels: Sequence[str]) -> list[tuple[str, list[int]]]:
    """Basis functions grouped for the weights figure: ``1`` (bias), ``cos1..cosN``,
    ``sin1..sinN`` — labels sharing a stem before their index — and the rest as one
    group (a state basis). Returns ``(title, indices)`` in label order."""
    groups: dict[str, list[int]] = {}
    for i, label in enumerate(labels):
        indexed = re.fullmatch(r"([A-Za-z]+)(\d+)", label)
        called = re.fullmatch(r"([A-Za-z]+)\(.*\)", label)
        if label == "1":
            key = "bias 1"
        elif indexed:
            stem = indexed.group(1)
            key = f"{stem} k ω₀ t" if stem in ("cos", "sin") else f"{stem} k"
        elif called:
            key = f"{called.group(1)} basis"  # rbf(c1,c2): one group per kind of term
        else:
            key = "state basis"
        groups.setdefault(key, []).append(i)
    return list(groups.items())


def plot_result(result, directory: Path, stem: str) -> list[Path]:
    """The figures of one run (roll angle, tracking error, aileron, disturbance and,
    for adaptive laws, weights); returns the files written."""
    if not result.signals or "time" not in result.signals:  # output.traces: none
        return []
    plt = _pyplot()
    s, weights = _thin(result.signals, result.weights)
    t = s["time"]
    words = component_words(result.scenario.controller)
    color = controller_color(words)
    title = f"{result.scenario.name}: {words}"
    diverged = None if result.ok else float(result.diverged_at)
    paths: list[Path] = []

    def figure(rows: int = 1, heights=None, height: float = 3.6):
        fig, axes = plt.subplots(rows, 1, figsize=(9, height), layout="constrained", sharex=True, squeeze=False,
                                 gridspec_kw={"height_ratios": heights} if heights else None)
        fig.suptitle(title + (f" — diverged at {diverged:.3f} s" if diverged is not None else ""), fontsize=10)
        for ax in axes[:, 0]:
            ax.grid(alpha=0.3)
        axes[-1, 0].set_xlabel("time (s)")
        return fig, list(axes[:, 0])

    def mark_divergence(ax):
        if diverged is not None:
            ax.axvline(diverged, color=DIVERGED_COLOR, lw=1, ls=":", label=f"diverged at {diverged:.3f} s")

    def finish(fig, axes, name):
        end = max(float(t[-1]), diverged or 0.0)
        for ax in axes:
            ax.set_xlim(float(t[0]), end if end > float(t[0]) else float(t[0]) + 1.0)
            legend_outside(ax)
        paths.append(_save(fig, directory / f"{stem}_{name}.png"))
        plt.close(fig)

    info = getattr(result, "signal_info", None)
    angle, k = shown("roll_angle", info)
    fig, (ax,) = figure()
    tc, command = _held_command(t, s["command"])
    ax.plot(tc, command * k, color=COMMAND_COLOR, lw=1, drawstyle="steps-post", label="command r")
    ax.plot(t, s["reference_roll_angle"] * k, color=REFERENCE_COLOR, lw=1.6, label="reference model $φ_{r}$")
    ax.plot(t, s["roll_angle"] * k, color=color, lw=1, label=f"plant φ ({words})")
    ax.set_ylabel(f"roll angle ({angle})")
    mark_divergence(ax)
    finish(fig, [ax], "roll_angle")

    fig, (ax,) = figure()
    ax.plot(t, (s["roll_angle"] - s["reference_roll_angle"]) * k, color=color, lw=1, label=f"{words}")
    ax.axhline(0.0, color="black", lw=0.6)
    ax.set_ylabel(f"tracking error $φ - φ_{{r}}$ ({angle})")
    mark_divergence(ax)
    finish(fig, [ax], "tracking_error")

    surface, k = shown("aileron", info)
    fig, (ax,) = figure()
    ax.plot(t, s["aileron_command"] * k, color="tab:gray", lw=0.8, label="commanded $u_{c}$")
    ax.plot(t, s["aileron"] * k, color=color, lw=1, label="actuated u")
    ax.set_ylabel(f"aileron ({surface})")
    mark_divergence(ax)
    finish(fig, [ax], "aileron")

    zero = np.zeros_like(t)
    true = (s.get("wing_rock", zero) + s.get("gust", zero)) * DEG
    if weights is not None and "adaptive_input" in s:
        fig, axes = figure(2, [2, 1], height=5.0)
        estimate = s["adaptive_input"] * DEG
        # the estimate wide and light underneath, the truth thin and dark on top: both stay visible
        axes[0].plot(t, estimate, color=color, lw=2.6, alpha=0.55, label="adaptive estimate $u_{ad}$")
        axes[0].plot(t, true, color="black", lw=0.8, label="true matched disturbance\n$δ_{wr} + δ_{ex}$")
        axes[0].set_ylabel("equivalent aileron (deg)")
        axes[1].plot(t, estimate - true, color=color, lw=0.8, label="estimate − true")
        axes[1].axhline(0.0, color="black", lw=0.6)
        axes[1].set_ylabel("difference (deg)")
    else:
        fig, axes = figure()
        axes[0].plot(t, true, color="black", lw=1.2, label="true matched disturbance\n$δ_{wr} + δ_{ex}$")
        axes[0].set_ylabel("equivalent aileron (deg)")
    for ax in axes:
        mark_divergence(ax)
    finish(fig, axes, "disturbance")

    if weights is not None:
        groups = basis_groups(result.basis_labels)
        fig, axes = figure(len(groups) + 1, height=1.9 * (len(groups) + 1) + 0.6)
        for ax, (group, indices) in zip(axes, groups):
            cmap = plt.get_cmap("viridis")
            for j, i in enumerate(indices):
                shade = cmap(0.85 * j / max(len(indices) - 1, 1))
                ax.plot(t, weights[:, i], lw=0.9, color=shade if len(indices) > 1 else color,
                        label=result.basis_labels[i] if len(indices) <= 6 or j in (0, len(indices) - 1) else None)
            ax.set_ylabel(f"W, {group}\n(rad per unit of β)", fontsize=8)
        norm = np.linalg.norm(weights, axis=1)
        axes[-1].plot(t, norm, color=color, lw=1.2, label="‖W‖")
        axes[-1].set_ylabel("norm ‖W‖ (rad)", fontsize=8)
        for ax in axes:
            mark_divergence(ax)
        finish(fig, axes, "weights")
    return paths


def _label_color(run: dict, label: str) -> str:
    attrs = run.get("attrs", {})
    return controller_color(str(attrs.get("controller_label") or attrs.get("controller") or label))


def _clip_run(t, y, low, high):
    """``(t, y)`` up to the last sample before the line first leaves ``[low, high]``,
    and where it left (or None)."""
    outside = np.nonzero(~np.isfinite(y) | (y < low) | (y > high))[0]
    if outside.size == 0:
        return t, y, None
    k = int(outside[0])
    return t[:k], y[:k], (float(t[k]), float(np.clip(y[k] if np.isfinite(y[k]) else high, low, high)))


def compare_runs(runs: Sequence[dict], labels: Sequence[str], out: Path, title: str = "", zoom=None) -> Path:
    """Overlay roll angles of several runs (thesis Figures 4.6, 4.8): command,
    reference of the first run, one labelled line per run, coloured by controller.
    The y-range is that of the runs that stayed bounded; a diverged run is drawn
    until it leaves it, marked there and explained in the legend. ``zoom =
    ((t0, t1), (y0, y1))`` (s, deg) adds a second panel at full resolution."""
    plt = _pyplot()
    fig, axes = plt.subplots(1, 2 if zoom else 1, figsize=(13 if zoom else 9.5, 4.2), layout="constrained",
                             squeeze=False)
    kept = [r["signals"] for r in runs if r["attrs"].get("status", "ok") == "ok"] or [r["signals"] for r in runs]
    values = np.concatenate([np.r_[sig["roll_angle"], sig["command"]] * DEG for sig in kept])
    values = values[np.isfinite(values)]
    low, high = (float(values.min()), float(values.max())) if values.size else (-1.0, 1.0)
    margin = 0.15 * (high - low or 1.0)
    low, high = low - margin, high + margin
    colors = [_label_color(run, label) for run, label in zip(runs, labels)]
    styles = ["-", "--", ":", "-."]
    for k, ax in enumerate(axes[0]):
        if k:
            (t0, t1), (y0, y1) = zoom
        else:
            t0, t1, y0, y1 = -np.inf, np.inf, low, high

        def window(sig):
            sig = sig if k else _thin(sig)[0]
            inside = (sig["time"] >= t0) & (sig["time"] <= t1)
            return {name: v[inside] for name, v in sig.items()}

        first = window(runs[0]["signals"])
        tc, command = _held_command(first["time"], first["command"] * DEG)
        ax.plot(*_masked(tc, command, y0, y1), color=COMMAND_COLOR, lw=1, drawstyle="steps-post", label="command r")
        ax.plot(*_masked(first["time"], first["reference_roll_angle"] * DEG, y0, y1), color=REFERENCE_COLOR, lw=1.8,
                label="reference model $φ_{r}$")
        for i, (run, label) in enumerate(zip(runs, labels)):
            sig = window(run["signals"])
            same = sum(1 for c in colors[:i] if c == colors[i])
            status = run["attrs"].get("status", "ok")
            t, y = sig["time"], sig["roll_angle"] * DEG
            if k:
                ax.plot(*_masked(t, y, y0, y1), color=colors[i], lw=1, ls=styles[same % len(styles)])
                continue
            if status != "ok":
                at = float(run["attrs"].get("diverged_at"))
                t, y, exit_point = _clip_run(t, y, y0, y1)
                ax.plot(t, y, color=colors[i], lw=1, ls=styles[same % len(styles)], label=f"{label}: diverged at {at:.2f} s")
                if exit_point is not None:
                    ax.plot([exit_point[0]], [exit_point[1]], "x", color=DIVERGED_COLOR, ms=9, mew=2,
                            label=f"{label} leaves the plot ({exit_point[0]:.2f} s)")
            else:
                ax.plot(t, y, color=colors[i], lw=1, ls=styles[same % len(styles)], label=label)
        ax.set_xlabel("time (s)")
        ax.set_ylabel("roll angle (deg)")
        ax.grid(alpha=0.3)
        ax.set_ylim(y0, y1)
        if k:
            ax.set_xlim(t0, t1)
            ax.set_title("zoom", fontsize=9)
        else:
            t_end = max(float(r["signals"]["time"][-1]) for r in runs)
            ax.set_xlim(0.0, t_end)
            ax.set_title(title or "comparison", fontsize=10)
    _legend_for(axes[0][0], axes[0][-1])
    _save(fig, out)
    plt.close(fig)
    return out


def _legend_for(source, target):
    """The legend of ``source``'s lines, placed right of ``target``."""
    handles, labels = source.get_legend_handles_labels()
    if handles:
        target.legend(handles, labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=8,
                      frameon=False)


def _masked(t, y, low, high):
    """``y`` with the points outside ``[low, high]`` blanked (NaN): a clipped line."""
    y = np.array(y, dtype=float)
    y[(y < low) | (y > high)] = np.nan
    return t, y
