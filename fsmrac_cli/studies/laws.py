"""``fsmrac study laws``: the comparison the thesis did not make (issue 9).

Every law of ``configs/laws/`` (one scenario each, on the thesis's challenging
case: wing rock + gust + noise, ``extends: ../base.yaml``) is run on

- ``step``: the challenging case, step command (gust seed 1, noise seed 2);
- ``sine``: the same with the sine command (5 deg at 1/50 Hz);
- ``monte_carlo``: the step case over gust and noise seeds 0..31, mean and 95 %
  t-interval of every metric;
- ``wing_rock``: step command, wing rock only (no gust, no noise);
- ``actuator``: step case over the actuator natural frequency, 1..20 Hz: the
  lowest frequency from which every higher one is stable;
- ``sample_time``: step case over the controller sample time 1e-4..0.1 s:
  the largest sample time up to which every smaller one is stable;

through the sweep machinery (:mod:`fsmrac_cli.sweep`): run files under
``results/laws/runs/<law>/<challenge>/``, resumable, and ``results/laws/LAWS.md``
with the tables and figures.

Gains: ``fsmrac study laws --tune`` runs the tuning sweeps of :data:`TUNINGS`
on a *tuning* case (the step case with gust and noise seeds 101..104, seeds no
evaluation uses) and picks, per law, by one rule for all (:func:`choose`): the
lowest mean RMS roll-angle error among the grid points stable on every tuning
seed *and* whose next larger gain (first axis) is stable too -- one grid step of
margin from the stability edge, so no law is tuned onto its edge. The
thesis's MFC, MRAC and FS-MRAC keep the thesis's gains (the baselines; FS-MRAC
with ``leakage: sigma``, the form that is stable here, see configs/challenge.yaml),
and so does MRAC + hedging (the thesis's MRAC with hedging on: what hedging alone
changes).
The tuning table goes into LAWS.md beside whether each shipped config still
holds the chosen values.
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np

from ..config import apply_pairs, read_resolved, validate_scenario
from ..storage import atomic_path, check_writable
from ..sweep.spec import Axis, SweepSpec, value_label

ROOT = Path(__file__).resolve().parents[2]
CONFIG_DIR = ROOT / "configs" / "laws"

#: law name (the config file stem) -> legend label; the thesis's three first
LAWS: dict[str, str] = {
    "mfc": "MFC (thesis)",
    "mrac": "MRAC (thesis)",
    "fsmrac": "FS-MRAC (thesis, σ leakage)",
    "mrac_emod": "MRAC + e-mod",
    "mrac_projection": "MRAC + projection",
    "mrac_dead_zone": "MRAC + dead zone",
    "mrac_cl": "MRAC + concurrent learning",
    "rbf_emod": "RBF-MRAC + e-mod",
    "state_fourier": "MRAC state + Fourier basis",
    "mrac_hedging": "MRAC (thesis) + hedging",
    "l1": "L1 (piecewise constant)",
}

#: 1, 1.5, 2, 3, 4, 5, 6, 8, 10, 15, 20 Hz (rad/s)
ACTUATOR_OMEGA = (6.283, 9.425, 12.57, 18.85, 25.13, 31.42, 37.70, 50.27, 62.83, 94.25, 125.66)
SAMPLE_TIMES = (1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2, 2.0e-2, 5.0e-2, 1.0e-1)
SEEDS = tuple(range(32))
SINE = {"kind": "sine", "amplitude_deg": 5.0, "frequency_hz": 0.02}
QUIET = {"disturbance": {"kind": "none"}, "noise": {"kind": "none"}}
METRIC_NAMES = ("rms_error_deg", "max_error_deg", "rms_aileron_deg", "max_aileron_deg", "max_weight_norm")


@dataclass(frozen=True)
class Challenge:
    """One column group of the comparison: fixed overrides, optional axes and seeds."""

    name: str
    text: str
    fixed: dict = field(default_factory=dict)
    axes: tuple = ()
    seeds: tuple = ()
    traces: bool = False


CHALLENGES = (
    Challenge("step", "challenging case, step command", traces=True),
    Challenge("sine", "challenging case, sine command", {"command": SINE}, traces=True),
    Challenge("monte_carlo", "step, gust and noise seeds 0..31", seeds=SEEDS),
    Challenge("wing_rock", "step, wing rock only", dict(QUIET), traces=True),
    Challenge("actuator", "step, actuator 1..20 Hz", axes=(Axis("actuator.omega", ACTUATOR_OMEGA),)),
    Challenge("sample_time", "step, sample time 1e-4..0.1 s", axes=(Axis("sample_time", SAMPLE_TIMES),)),
)
QUICK = ("step", "sine", "wing_rock")


@dataclass(frozen=True)
class Tuning:
    """A tuning grid: dotted controller keys -> values; the first axis is the gain of the margin rule."""

    law: str
    axes: tuple[tuple[str, tuple], ...]
    why: str = ""


GAMMAS = (1.0, 3.0, 10.0, 30.0, 100.0)
TUNINGS = (
    Tuning("mrac_emod", (("controller.gamma", GAMMAS), ("controller.update.sigma_e", (0.01, 0.1, 1.0)))),
    Tuning("mrac_projection", (("controller.gamma", GAMMAS), ("controller.update.bound", (0.5, 2.0, 10.0))),
           "bounds around |W*| = 0.58 of the thesis weights, which a designer would not know: a decade each way"),
    Tuning("mrac_dead_zone", (("controller.gamma", GAMMAS), ("controller.update.threshold", (1.0, 3.0, 10.0))),
           "|s| = |e'PB| is about 9 from the roll-rate noise alone ((PB)_1 = 884, 0.01 rad/s)"),
    Tuning("mrac_cl", (("controller.gamma", GAMMAS), ("controller.update.gamma_cl", (1.0, 10.0, 100.0))),
           "window 1 s: the noise of the Delta estimate is 0.014 rad/s^2 there, the motion is slow (0.4 rad/s)"),
    Tuning("rbf_emod", (("controller.gamma", (0.001, 0.003, 0.01, 0.03, 0.1)),
                        ("controller.update.sigma_e", (0.01, 0.1, 1.0))),
           "gamma two decades below MRAC's: near the origin |beta|^2 is several units (bias + Gaussians), against "
           "|beta|^2 << 1 for the state basis, so gamma |beta|^2 (PB)_1 is comparable"),
    Tuning("state_fourier", (("controller.gamma", (0.05, 0.1, 0.2, 0.5, 1.0)),),
           "sigma = 100 with leakage sigma, as the shipped FS-MRAC"),
    Tuning("l1", (("controller.bandwidth", (2.0, 5.0, 10.0, 20.0, 50.0, 100.0)),),
           "the filter bandwidth is L1's one design knob here (piecewise-constant adaptation at the sample time)"),
)
#: the tuning case: the step case on its own gust and noise seeds (no evaluation run uses them)
TUNING_SEEDS = (101, 102, 103, 104)


def law_path(law: str) -> Path:
    return CONFIG_DIR / f"{law}.yaml"


# ---------------------------------------------------------------------------
# building runs through the sweep machinery
# ---------------------------------------------------------------------------
def _pairs(fixed: dict, label: str) -> list:
    return [(key.split("."), value, f"{label} {key}") for key, value in fixed.items()]


def _spec(name: str, base: Path, axes, seeds, fixed: dict, out: Path, traces: bool) -> SweepSpec:
    fixed = {**fixed, "output.decimate": 100, "output.traces": "all" if traces else "none"}
    return SweepSpec(name, base, list(axes), tuple(seeds), _pairs(fixed, "study laws"), out, base).resolve()


def _execute(specs: list[SweepSpec], workers: Optional[int], log: Callable[[str], None]) -> dict[str, dict]:
    """Every run of every spec in one pool; complete run files are skipped (resume)."""
    from ..sweep.execute import execute, read_row

    rows: dict[str, dict] = {}
    jobs = []
    for spec in specs:
        runs_dir = spec.out / "runs"
        check_writable(runs_dir)
        for run in spec.runs:
            path = runs_dir / f"{run.key}.h5"
            row = read_row(path) if path.exists() else None
            if row is not None:
                rows[f"{spec.name}/{run.key}"] = row
            else:
                jobs.append((f"{spec.name}/{run.key}", run.scenario.to_dict(), str(path)))
    log(f"study laws: {len(jobs)} runs to do, {len(rows)} already complete")
    rows.update(execute(jobs, str(CONFIG_DIR), workers=workers))
    return rows


def _rows_of(spec: SweepSpec, rows: dict[str, dict]) -> list[dict]:
    out = []
    for run in spec.runs:
        row = dict(rows[f"{spec.name}/{run.key}"])
        row.update(point=run.point, seed=run.seed, key=run.key)
        out.append(row)
    return out


# ---------------------------------------------------------------------------
# tuning
# ---------------------------------------------------------------------------
def choose(rows: list[dict], axes: tuple[tuple[str, tuple], ...]) -> Optional[dict]:
    """The tuning rule. A grid point is stable when every tuning seed's run is; its score is the
    mean ``rms_error_deg`` over the seeds. Pick the lowest score among the stable points whose
    next larger first-axis value (the others equal) is stable too -- one grid step from the
    stability edge; the largest value has no such neighbour and is never picked (the margin
    is unknown there). Ties: the smaller gain. Returns ``{"point", "rms_error_deg"}`` or None."""
    first, values = axes[0][0], axes[0][1]
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(sorted(row["point"].items())), []).append(row)

    def stable(point: dict) -> bool:
        group = groups.get(tuple(sorted(point.items())))
        return bool(group) and all(r["status"] == "ok" and math.isfinite(r["rms_error_deg"]) for r in group)

    best = None
    for key, group in groups.items():
        point = dict(key)
        index = values.index(point[first])
        if not stable(point) or index + 1 >= len(values) or not stable({**point, first: values[index + 1]}):
            continue
        score = float(np.mean([r["rms_error_deg"] for r in group]))
        if best is None or (score, point[first]) < best[0]:
            best = ((score, point[first]), {"point": point, "rms_error_deg": score})
    return None if best is None else best[1]


def _config_value(law: str, dotted: str):
    node: Any = read_resolved(law_path(law))
    for part in dotted.split("."):
        node = node.get(part) if isinstance(node, dict) else None
    return node


def tune(out: Path, workers: Optional[int] = None, log: Callable[[str], None] = print) -> list[dict]:
    """Run the tuning sweeps; one row per law with the chosen point and whether the config holds it."""
    specs = []
    for tuning in TUNINGS:
        axes = [Axis(key, values) for key, values in tuning.axes]
        specs.append(_spec(f"tune-{tuning.law}", law_path(tuning.law), axes, TUNING_SEEDS, {},
                           out / "tuning" / tuning.law, traces=False))
    rows = _execute(specs, workers, log)
    table = []
    for tuning, spec in zip(TUNINGS, specs):
        runs = _rows_of(spec, rows)
        chosen = choose(runs, tuning.axes)
        point = chosen["point"] if chosen else {}
        holds = bool(chosen) and all(_config_value(tuning.law, k) == v for k, v in point.items())
        table.append({"law": tuning.law, "grid": {k: list(v) for k, v in tuning.axes}, "why": tuning.why,
                      "runs": len(runs), "stable": sum(r["status"] == "ok" for r in runs), "chosen": point,
                      "rms_error_deg": chosen["rms_error_deg"] if chosen else math.nan, "config_holds": holds})
    return table


# ---------------------------------------------------------------------------
# evaluation
# ---------------------------------------------------------------------------
def evaluate(out: Path, workers: Optional[int] = None, quick: bool = False,
             log: Callable[[str], None] = print) -> dict:
    """Run every law on every challenge; returns ``{law: {challenge: rows}}``."""
    challenges = [c for c in CHALLENGES if not quick or c.name in QUICK]
    specs: dict[tuple[str, str], SweepSpec] = {}
    for law in LAWS:
        for challenge in challenges:
            specs[(law, challenge.name)] = _spec(f"{law}-{challenge.name}", law_path(law), challenge.axes,
                                                 challenge.seeds, challenge.fixed,
                                                 out / "runs" / law / challenge.name, challenge.traces)
    rows = _execute(list(specs.values()), workers, log)
    return {law: {c.name: _rows_of(specs[(law, c.name)], rows) for c in challenges} for law in LAWS}


def _ok(row: dict) -> bool:
    return row["status"] == "ok"


def stability_edge(rows: list[dict], key: str, lowest: bool) -> Optional[float]:
    """Lowest actuator frequency from which every higher one is stable (``lowest``), or the
    largest sample time up to which every smaller one is stable; None if the easiest value fails."""
    ordered = sorted(rows, key=lambda r: r["point"][key], reverse=lowest)
    edge = None
    for row in ordered:
        if not _ok(row):
            break
        edge = row["point"][key]
    return edge


def summary_rows(results: dict) -> list[dict]:
    """One row per law: the metrics of each challenge (Monte Carlo: mean and 95 % half-width)."""
    from ..sweep.plots import interval

    table = []
    for law, by_challenge in results.items():
        row: dict[str, Any] = {"law": law, "label": LAWS[law]}
        for name, rows in by_challenge.items():
            if name == "monte_carlo":
                ok = [r for r in rows if _ok(r)]
                row["monte_carlo_runs"], row["monte_carlo_diverged"] = len(rows), len(rows) - len(ok)
                for metric in METRIC_NAMES:
                    values = [r.get(metric, math.nan) for r in ok]
                    values = [v for v in values if math.isfinite(v)]
                    row[f"monte_carlo_{metric}"] = interval(values) if values else (math.nan, math.nan)
            elif name == "actuator":
                edge = stability_edge(rows, "actuator.omega", lowest=True)
                row["lowest_stable_actuator_hz"] = None if edge is None else edge / (2 * math.pi)
                row["actuator_at_grid_end"] = edge == min(ACTUATOR_OMEGA)
            elif name == "sample_time":
                edge = stability_edge(rows, "sample_time", lowest=False)
                row["largest_stable_sample_time"] = edge
                row["sample_time_at_grid_end"] = edge == max(SAMPLE_TIMES)
            else:
                (single,) = rows
                row[name] = single
        table.append(row)
    return table


# ---------------------------------------------------------------------------
# report
# ---------------------------------------------------------------------------
def _f(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}g}"


def _run_cells(row: dict) -> list[str]:
    if not _ok(row):
        at = row.get("diverged_at")
        return [f"diverged at {at:.3g} s" if at is not None else row["status"]] + ["–"] * 4
    return [_f(row.get(m, math.nan)) for m in METRIC_NAMES]


def markdown_tables(table: list[dict], challenges: list[str]) -> str:
    header = "| law | RMS error (deg) | max error (deg) | RMS aileron (deg) | peak aileron (deg) | peak ‖W‖ |"
    rule = "|---|---:|---:|---:|---:|---:|"
    parts = []
    for name in challenges:
        if name in ("monte_carlo", "actuator", "sample_time"):
            continue
        text = next(c.text for c in CHALLENGES if c.name == name)
        body = "\n".join(f"| {r['label']} | " + " | ".join(_run_cells(r[name])) + " |" for r in table)
        parts.append(f"### {text}\n\n{header}\n{rule}\n{body}")
    if "monte_carlo" in challenges:
        lines = ["### Monte Carlo, 32 gust and noise seeds: mean ± 95 % interval (t, over the stable runs)\n\n"
                 "| law | diverged | RMS error (deg) | max error (deg) | RMS aileron (deg) | peak aileron (deg) | "
                 "peak ‖W‖ |\n|---|---:|---:|---:|---:|---:|---:|"]
        for r in table:
            cells = [f"{_f(m)} ± {_f(h, 2)}" if math.isfinite(m) else "–"
                     for m, h in (r[f"monte_carlo_{metric}"] for metric in METRIC_NAMES)]
            lines.append(f"| {r['label']} | {r['monte_carlo_diverged']}/{r['monte_carlo_runs']} | " + " | ".join(cells) + " |")
        parts.append("\n".join(lines))
    if "actuator" in challenges:
        parts.append("### Robustness (challenging case, step): from the sweeps\n\n"
                     "| law | lowest stable actuator frequency (Hz) | largest stable sample time (s) |\n|---|---:|---:|\n"
                     + "\n".join(f"| {r['label']} | {'≤ ' if r.get('actuator_at_grid_end') else ''}"
                                 f"{_f(r.get('lowest_stable_actuator_hz'))} | "
                                 f"{'≥ ' if r.get('sample_time_at_grid_end') else ''}"
                                 f"{_f(r.get('largest_stable_sample_time'))} |" for r in table)
                     + "\n\n(≤ / ≥: stable over the whole grid. Stability means the run ends without tripping a "
                       "divergence bound of `simulation:`; a stable run may still track badly: see the figures.)")
    return "\n\n".join(parts)


def ranking(table: list[dict]) -> str:
    """One line per law, best first, from the Monte Carlo columns."""
    rows = sorted(table, key=lambda r: (r["monte_carlo_diverged"], r["monte_carlo_rms_error_deg"][0]))
    return "\n".join(f"{i}. {r['label']}: {_f(r['monte_carlo_rms_error_deg'][0])} deg"
                     + (f" ({r['monte_carlo_diverged']} of {r['monte_carlo_runs']} runs diverged)"
                        if r["monte_carlo_diverged"] else "") for i, r in enumerate(rows, 1))


def tuning_markdown(tuning: list[dict]) -> str:
    lines = ["| law | grid | stable runs | chosen | mean RMS error, tuning case (deg) | config holds it |",
             "|---|---|---:|---|---:|---|"]
    for t in tuning:
        grid = "; ".join(f"{k.removeprefix('controller.')} ∈ {{{', '.join(value_label(v) for v in vs)}}}"
                         for k, vs in t["grid"].items())
        chosen = ", ".join(f"{k.removeprefix('controller.')} = {value_label(v)}" for k, v in t["chosen"].items()) or "none"
        lines.append(f"| {LAWS[t['law']]} | {grid} | {t['stable']}/{t['runs']} | {chosen} | {_f(t['rms_error_deg'])} | "
                     f"{'yes' if t['config_holds'] else '**no**'} |")
    notes = [f"- {LAWS[t['law']]}: {t['why']}." for t in tuning if t["why"]]
    return "\n".join(lines) + ("\n\n" + "\n".join(notes) if notes else "")


def _style(label: str, used: dict) -> tuple:
    """The law's report colour (:func:`fsmrac_cli.plotting.controller_color`) and a line
    style that tells apart laws whose colours coincide."""
    from ..plotting import controller_color

    color = controller_color(label)
    style = ("-", "--", ":", "-.")[used.get(color, 0) % 4]
    used[color] = used.get(color, 0) + 1
    return color, style


def _overlay(runs: list[tuple[str, dict]], path: Path, title: str) -> Path:
    """Roll-angle error of every law against time (the overlay of roll angles is unreadable at 11 laws).
    A diverged law is drawn until it leaves the range of the others and marked there."""
    from ..plotting import (DEG, DIVERGED_COLOR, _clip_run, _held_command, _pyplot, _save, _thin, legend_outside,
                            math_label)

    plt = _pyplot()
    fig, axes = plt.subplots(2, 1, figsize=(10, 6.4), layout="constrained", sharex=True)
    first = _thin(runs[0][1]["signals"])[0]
    tc, command = _held_command(first["time"], first["command"] * DEG)
    axes[0].plot(tc, command, color="black", lw=1, drawstyle="steps-post", label="command r")
    axes[0].plot(first["time"], first["reference_roll_angle"] * DEG, color="tab:blue", lw=1.8,
                 label="reference model $φ_{r}$")
    kept = [_thin(run["signals"])[0] for _, run in runs if run["attrs"].get("status", "ok") == "ok"] or [first]
    ranges = []
    for k, (name, f) in enumerate((("roll", lambda g: g["roll_angle"]),
                                   ("error", lambda g: g["roll_angle"] - g["reference_roll_angle"]))):
        values = np.concatenate([f(g) * DEG for g in kept] + ([first["command"] * DEG] if k == 0 else []))
        low, high = float(np.nanmin(values)), float(np.nanmax(values))
        pad = 0.1 * (high - low or 1.0)
        ranges.append((low - pad, high + pad))
    used: dict = {}
    for label, run in runs:
        sig = _thin(run["signals"])[0]
        color, style = _style(label, used)
        status = run["attrs"].get("status", "ok")
        for k, y in enumerate((sig["roll_angle"] * DEG, (sig["roll_angle"] - sig["reference_roll_angle"]) * DEG)):
            t, y, exit_point = _clip_run(sig["time"], y, *ranges[k])
            text = label if status == "ok" else f"{label}: diverged at {float(run['attrs'].get('diverged_at')):.2f} s"
            axes[k].plot(t, y, color=color, ls=style, lw=1, label=text if k == 0 else None)
            if exit_point is not None:
                axes[k].plot([exit_point[0]], [exit_point[1]], "x", color=DIVERGED_COLOR, ms=8, mew=2,
                             label=f"{label} leaves the plot" if k == 0 else None)
    axes[0].set_ylabel("roll angle φ (deg)")
    axes[1].set_ylabel(math_label("error φ − φ_r (deg)"))
    axes[1].set_xlabel("time t (s)")
    axes[0].set_title(title, fontsize=10)
    for ax, (low, high) in zip(axes, ranges):
        ax.grid(alpha=0.3)
        ax.set_ylim(low, high)
    axes[1].set_xlim(0.0, max(float(run["signals"]["time"][-1]) for _, run in runs))
    legend_outside(axes[0])
    _save(fig, path)
    plt.close(fig)
    return path


def plot_figures(results: dict, table: list[dict], directory: Path) -> list[Path]:
    from ..plotting import _pyplot, _save
    from ..storage import read_result

    figures = []
    for name, title in (("step", "challenging case, step"), ("sine", "challenging case, sine"),
                        ("wing_rock", "wing rock only, step")):
        runs = [(LAWS[law], by[name][0]) for law, by in results.items() if name in by]
        if not runs:
            continue
        loaded = [(label, read_result(Path(row["file"]))) for label, row in runs if Path(row["file"]).exists()]
        if loaded:
            figures.append(_overlay(loaded, directory / f"laws_{name}.png", f"every law: {title}"))

    from ..plotting import DIVERGED_COLOR, legend_outside, plain_log_ticks

    plt = _pyplot()
    if table and "monte_carlo_rms_error_deg" in table[0]:
        fig, ax = plt.subplots(figsize=(9, 3.8), layout="constrained")
        used: dict = {}
        for i, r in enumerate(table):
            mean, half = r["monte_carlo_rms_error_deg"][:2]
            ax.errorbar([i], [mean], yerr=[half], fmt="o", capsize=4, color=_style(r["label"], used)[0])
        ax.set_xticks(range(len(table)), [r["label"] for r in table], rotation=25, ha="right", fontsize=8)
        ax.set_xlabel("law")
        ax.set_ylabel("RMS roll error (deg)")
        ax.set_yscale("log")
        plain_log_ticks(ax.yaxis)
        ax.set_title("Monte Carlo, 32 seeds: mean ± 95 % interval of the RMS roll error", fontsize=10)
        ax.grid(alpha=0.3)
        figures.append(_save(fig, directory / "laws_monte_carlo.png"))
        plt.close(fig)
    for name, key, xlabel, scale, log in (("actuator", "actuator.omega", "actuator natural frequency (Hz)",
                                           1 / (2 * math.pi), False),
                                          ("sample_time", "sample_time", "sample time (ms)", 1e3, True)):
        present = [(law, by[name]) for law, by in results.items() if name in by]
        if not present:
            continue
        fig, ax = plt.subplots(figsize=(10, 4.2), layout="constrained")
        bottom = ax.get_xaxis_transform()  # x in data, y in axes fractions
        used = {}
        lost = False
        for i, (law, rows) in enumerate(present):
            rows = sorted(rows, key=lambda r: r["point"][key])
            x = [r["point"][key] * scale for r in rows]
            y = [r["rms_error_deg"] if _ok(r) else math.nan for r in rows]
            color, style = _style(LAWS[law], used)
            ax.plot(x, y, marker="o", ms=3, color=color, ls=style, label=LAWS[law])
            bad = [xi for xi, r in zip(x, rows) if not _ok(r)]
            if bad:
                lost = True
                ax.plot(bad, [0.02 + 0.025 * (i % 4)] * len(bad), "x", color=color, ms=6, transform=bottom)
        if lost:
            ax.plot([], [], "x", color=DIVERGED_COLOR, ms=6, ls="", label="✕ at the bottom: diverged (law's colour)")
        ax.set_xlabel(xlabel)
        ax.set_ylabel("RMS roll error (deg)")
        ax.set_yscale("log")
        plain_log_ticks(ax.yaxis)
        if log:
            ax.set_xscale("log")
            plain_log_ticks(ax.xaxis)
        ax.set_title(f"challenging case, step: against the {xlabel.rsplit(' (', 1)[0]}", fontsize=10)
        ax.grid(alpha=0.3)
        legend_outside(ax)
        figures.append(_save(fig, directory / f"laws_{name}.png"))
        plt.close(fig)
    return figures


def write_report(out: Path, table: list[dict], challenges: list[str], tuning: Optional[list[dict]],
                 figures: list[Path], extra: str = "") -> Path:
    from ..analysis.approximation import approximation_markdown, approximation_table

    lines = ["# The field's adaptive laws on the thesis's testbed",
             "",
             "Generated by `fsmrac study laws` (fsmrac_cli/studies/laws.py): every number below comes from the runs "
             "it made; rerun it to regenerate this file. One scenario per law in `configs/laws/` (the challenging "
             "case of the thesis, `configs/base.yaml`: wing rock (2.4) as printed, gust, roll-rate noise).",
             "",
             "Laws and their sources: README, *Adaptive laws of the field*. A diverged run is reported with its "
             "time and never averaged in.",
             "",
             "## Comparison", "", markdown_tables(table, challenges), ""]
    if "monte_carlo" in challenges:
        lines += ["Ranked by the Monte Carlo mean RMS roll error (stable runs; diverged runs counted apart):", "",
                  ranking(table), ""]
    for path in figures:
        lines += [f"![{path.stem}]({path.name})", ""]
    lines += ["## How the gains were chosen", "",
              "One rule for every law (`choose` in fsmrac_cli/studies/laws.py): on a tuning case (the challenging "
              "step case with gust and noise seeds 101..104; no evaluation run uses these seeds) run the grid below; "
              "among the points stable on every tuning seed whose next larger gain is stable too (one grid step from "
              "the stability edge; the largest gain of a grid is never taken), take the lowest mean RMS roll error. "
              "The thesis's MFC, MRAC and FS-MRAC keep the thesis's gains. The grids were fixed before the "
              "evaluation runs (no grid was moved to favour a law).", ""]
    lines += [tuning_markdown(tuning) if tuning else "(tuning not rerun in this generation: `fsmrac study laws --tune`)", ""]
    lines += ["## RBF approximation of the thesis's wing-rock term", "",
              "Least-squares fit of a Gaussian RBF network (bias, n × n centres spanning the box, widths = spacing) to "
              "Δ(φ, p) of (2.4) (fsmrac_cli/analysis/approximation.py); the state basis (3.11) represents it exactly. "
              "Operating box |φ| ≤ 0.2 rad, |p| ≤ 0.1 rad/s (every shipped controller stays inside on the "
              "challenging case); literature box [−2, 2]² (Chowdhary's RBF set-ups).", "",
              approximation_markdown(approximation_table()), ""]
    if extra:
        lines += [extra, ""]
    lines += ["## Time-delay margins", "",
              "Every law's measurement- and command-path delay margin (bisection brackets on simulations, "
              "`fsmrac margins`) is in [MARGINS.md](MARGINS.md), with the command that regenerates it.", ""]
    path = out / "LAWS.md"
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines))
    return path


def study_laws(out: Path = Path("results/laws"), workers: Optional[int] = None, quick: bool = False,
               tune_gains: bool = False, log: Callable[[str], None] = print) -> Path:
    """Tune (optionally), evaluate, plot and write ``out/LAWS.md``."""
    check_writable(out)
    tuning = tune(out, workers, log) if tune_gains else None
    results = evaluate(out, workers, quick, log)
    challenges = [c.name for c in CHALLENGES if not quick or c.name in QUICK]
    table = summary_rows(results)
    figures = plot_figures(results, table, out)
    return write_report(out, table, challenges, tuning, figures, chowdhary_section(out, log))


def chowdhary_section(out: Path, log: Callable[[str], None] = print) -> str:
    """Concurrent learning on Chowdhary's set-up: |W - W*| at the end, plain MRAC against CL."""
    from ..config import load_scenario
    from ..running import simulate

    path = CONFIG_DIR / "chowdhary_cl.yaml"
    scenario = load_scenario(path)
    w_star = np.asarray(scenario.plant.model()[1])
    rows = []
    for label, overrides in (("plain MRAC (Γ_W = 1, no modification)", ["controller.update={kind: sigma}"]),
                             ("concurrent learning (Γ_CL = 1, 30 points)", [])):
        result = simulate(load_scenario(path, overrides))
        error = float(np.linalg.norm(result.weights[-1] - w_star)) if result.ok else math.nan
        stack = result.signals.get("stack_size")
        rows.append(f"| {label} | {result.status} | {_f(result.metrics['rms_error_deg'])} | {_f(error)} | "
                    f"{_f(100 * error / np.linalg.norm(w_star))} % | "
                    f"{int(stack[-1]) if stack is not None else '–'} |")
    log("study laws: Chowdhary concurrent-learning set-up done")
    return "\n".join([
        "## Concurrent learning on Chowdhary's set-up (`configs/laws/chowdhary_cl.yaml`)", "",
        f"W* = the plant's weights, ‖W*‖ = {np.linalg.norm(w_star):.4g}. LITERATURE.md reports ‖W − W*‖ ≈ 0.8 for "
        "plain MRAC in Chowdhary's own code (its reference model starts at the plant state; ours starts at rest, "
        "see the config for every difference).", "",
        "| law | status | RMS error (deg) | ‖W − W*‖ at 40 s | of ‖W*‖ | stack size |", "|---|---|---:|---:|---:|---:|",
        *rows])
