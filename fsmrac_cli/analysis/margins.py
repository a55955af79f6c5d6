"""Margins measured on simulations: bisection brackets of the switch from acceptable to not.

A run is *acceptable* when it does not diverge and its RMS tracking error is at
most ``rms_factor`` times that of the nominal run. For each margin one quantity
is moved away from its nominal value in one direction: first by doubling (or
halving) until a run is not acceptable (or a search limit is passed: the
bracket stays open), then by bisection (geometric, or on integer multiples of
the plant step for delays and sample times) until the bracket is narrower
than ``rel_tol`` (or one plant step). Every round runs the probes of all
margins together, ``workers`` per margin, in a process pool. The result of each
margin is its bracket ``[last acceptable, first not acceptable]``; a probe
beyond the bracket that is acceptable again is reported (the switch is then not
unique and the bracket is the first one).

Margins (names as in :func:`margin_specs`; those whose key the scenario schema
lacks are left out):

- ``delay_measurement``, ``delay_command`` (s): ``delay.measurement``/``delay.command``;
- ``effectiveness_down``, ``effectiveness_up``: scale on ``plant.control_effectiveness``;
- ``actuator_omega`` (rad/s): the plant's actuator slower, the controller still
  designed for the nominal actuator;
- ``sample_time`` (s): larger controller period;
- ``limit_deg`` (deg): the aileron position limit, from the nominal run's peak down.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field, replace
from typing import Callable, Optional

import numpy as np

from ..markdown import table_lines
from ..parallel import process_pool

#: default acceptance: RMS error at most twice the nominal run's
RMS_FACTOR = 2.0
REL_TOL = 0.02


@dataclass(frozen=True)
class MarginSpec:
    """One search: ``value -> overrides``; ``direction`` +1 (larger is worse) or -1."""

    name: str
    label: str
    unit: str
    nominal: float
    start: float
    limit: float
    direction: int
    overrides: Callable[[float], list]
    quantum: Optional[float] = None  # values restricted to integer multiples of this
    keep_design: bool = False


def _fields(model) -> set:
    return set(getattr(model, "model_fields", {}))


def margin_specs(scenario, nominal_peak_aileron_deg: float) -> list[MarginSpec]:
    """The margins this scenario's schema supports."""
    from ..config import Scenario

    h = scenario.plant_step
    specs: list[MarginSpec] = []
    if "delay" in Scenario.model_fields:
        for path in ("measurement", "command"):
            specs.append(MarginSpec(
                f"delay_{path}", f"time-delay margin, {path} path", "s", 0.0, h, 2.0, +1,
                lambda v, path=path: [(["delay", path], float(v))], quantum=h))
    plant_fields = _fields(type(scenario.plant))
    if "control_effectiveness" in plant_fields:
        effectiveness = _effectiveness(scenario)
        for name, direction, start, limit in (("down", -1, 0.5, 1e-3), ("up", +1, 2.0, 1e3)):
            specs.append(MarginSpec(
                f"effectiveness_{name}", f"gain margin on L_delta, scale {name}", "x L_delta", 1.0, start, limit,
                direction, lambda v, e=effectiveness: [(["plant", "control_effectiveness"], float(v * e))]))
    actuator_fields = _fields(type(scenario.actuator))
    if "omega" in actuator_fields:
        w = scenario.actuator.omega
        specs.append(MarginSpec("actuator_omega", "lowest stable actuator frequency (design at nominal)", "rad/s",
                                w, w / 2.0, w / 1e3, -1, lambda v: [(["actuator", "omega"], float(v))],
                                keep_design=True))
    dt = scenario.sample_time
    specs.append(MarginSpec("sample_time", "largest stable sample time", "s", dt, 2.0 * dt,
                            min(1.0, scenario.duration / 10.0), +1, lambda v: [(["sample_time"], float(v))],
                            quantum=h))
    if "limit_deg" in actuator_fields:
        peak = max(nominal_peak_aileron_deg, 1e-6)
        specs.append(MarginSpec("limit_deg", "smallest aileron position limit", "deg", peak, peak / 2.0, peak / 1e4,
                                -1, lambda v: [(["actuator", "limit_deg"], float(v))]))
    return specs


def _effectiveness(scenario) -> float:
    model = getattr(scenario.plant, "model", None)
    if callable(model):
        return float(model()[2])
    value = getattr(scenario.plant, "control_effectiveness", None)
    return 1.0 if value is None else float(value)


# ---------------------------------------------------------------------------
# running probes
# ---------------------------------------------------------------------------
def _probe(job) -> dict:
    """Worker: one run, no file written. ``job = (scenario dict, nominal dict or None)``."""
    from ..config import scenario_from_dict
    from ..running import prepare, simulate

    data, design_from = job
    try:
        scenario = scenario_from_dict(data, "<margins>")
        prepared = prepare(scenario)
        if design_from is not None:  # the controller keeps its nominal design
            prepared = replace(prepared, law=prepare(scenario_from_dict(design_from, "<margins>")).law)
        result = simulate(scenario, prepared=prepared)
        aileron = result.signals.get("aileron")
        peak = float(np.max(np.abs(aileron))) if aileron is not None and aileron.size else math.nan
        return {"status": result.status, "diverged_at": result.diverged_at,
                "rms_error_deg": result.metrics["rms_error_deg"], "peak_aileron_deg": math.degrees(peak)}
    except Exception as exc:  # a probe that cannot run is not acceptable, and says why
        return {"status": "failed", "message": f"{type(exc).__name__}: {exc}", "rms_error_deg": math.nan}


class _Pool:
    def __init__(self, workers: int) -> None:
        self.workers = workers
        self.pool = None
        if workers > 1:
            self.pool = process_pool(workers)

    def map(self, jobs: list) -> list[dict]:
        if self.pool is None:
            return [_probe(job) for job in jobs]
        return list(self.pool.map(_probe, jobs))

    def close(self) -> None:
        if self.pool is not None:
            self.pool.shutdown(wait=True, cancel_futures=True)


# ---------------------------------------------------------------------------
# the search
# ---------------------------------------------------------------------------
@dataclass
class _Search:
    spec: MarginSpec
    good: float
    bad: Optional[float] = None
    next_probe: Optional[float] = None
    probes: list = field(default_factory=list)  # (value, acceptable, row)
    again_acceptable: list = field(default_factory=list)
    done: bool = False
    open_note: str = ""

    def __post_init__(self):
        self.next_probe = self.spec.start

    def _snap(self, value: float) -> float:
        q = self.spec.quantum
        return value if q is None else max(1, round(value / q)) * q

    def _narrow(self) -> bool:
        q = self.spec.quantum
        if q is not None and abs(self.bad - self.good) <= q * (1 + 1e-9):
            return True
        return abs(self.bad - self.good) <= REL_TOL * max(abs(self.good), abs(self.bad))

    def proposals(self, k: int) -> list[float]:
        if self.done:
            return []
        s = self.spec
        if self.bad is None:  # expanding
            out, value = [], self.next_probe
            factor = 2.0 if s.direction > 0 else 0.5
            for _ in range(k):
                beyond = value > s.limit if s.direction > 0 else value < s.limit
                if beyond:
                    # the limit itself is the last probe, once
                    last = self._snap(s.limit)
                    if self.good != last and not any(v == last for v, _, _ in self.probes) and last not in out:
                        out.append(last)
                    break
                out.append(self._snap(value))
                value *= factor
            if not out:
                self.done = True
                self.open_note = f"acceptable up to the search limit {s.limit:g} {s.unit}"
            return sorted(set(out), key=lambda v: s.direction * v)
        if self._narrow():
            self.done = True
            return []
        if s.quantum is not None:
            lo, hi = sorted((round(self.good / s.quantum), round(self.bad / s.quantum)))
            inner = np.unique(np.round(np.linspace(lo, hi, k + 2)[1:-1])).astype(int)
            return [float(n * s.quantum) for n in inner if lo < n < hi]
        if self.good > 0:
            ratio = self.bad / self.good
            return [self.good * ratio ** ((i + 1) / (k + 1)) for i in range(k)]
        return [self.good + (self.bad - self.good) * (i + 1) / (k + 1) for i in range(k)]

    def update(self, results: list[tuple[float, bool, dict]]) -> None:
        s = self.spec
        self.probes.extend(results)
        ordered = sorted(results, key=lambda item: s.direction * item[0])
        first_bad = next((i for i, (_, ok, _) in enumerate(ordered) if not ok), None)
        if first_bad is None:
            self.good = ordered[-1][0] if ordered else self.good
            if self.bad is None and ordered:
                factor = 2.0 if s.direction > 0 else 0.5
                self.next_probe = ordered[-1][0] * factor
            return
        if first_bad > 0:
            self.good = ordered[first_bad - 1][0]
        self.bad = ordered[first_bad][0]
        self.again_acceptable.extend(v for v, ok, _ in ordered[first_bad + 1:] if ok)

    def report(self, prediction: Optional[dict]) -> dict:
        s = self.spec
        out = {"label": s.label, "unit": s.unit, "nominal": s.nominal,
               "direction": "increase" if s.direction > 0 else "decrease", "runs": len(self.probes)}
        if self.bad is None:
            out.update(margin=None, bracket=[self.good, None], note=self.open_note or "search not finished")
        else:
            out.update(margin=self.good, bracket=[self.good, self.bad])
            bad_row = next(row for v, ok, row in self.probes if v == self.bad)
            out["first_failure"] = ("diverged at t = %.4g s" % bad_row["diverged_at"] if bad_row.get("diverged_at")
                                    else bad_row.get("message") or
                                    f"RMS error {bad_row['rms_error_deg']:.4g} deg")
        if self.again_acceptable:
            out["acceptable_again_at"] = sorted(set(self.again_acceptable))
        if prediction is not None:
            out["linear_prediction"] = prediction
        return out


def check_only(scenarios, only: Optional[list[str]], where: str = "--only") -> None:
    """Raise ConfigError if ``only`` names a margin none of ``scenarios`` supports."""
    from ..errors import ConfigError, short

    known = sorted({spec.name for scenario in scenarios for spec in margin_specs(scenario, 1.0)})
    unknown = [name for name in only or [] if name not in known]
    if unknown:
        raise ConfigError(f"{where} {short(unknown[0])}: not a margin of these scenarios. Fix: use one of "
                          f"{', '.join(known)}.")


def measure_margins(scenario, workers: Optional[int] = None, rms_factor: float = RMS_FACTOR,
                    only: Optional[list[str]] = None, progress=None, pool: Optional[_Pool] = None) -> dict:
    """Run the bisections of every supported margin of ``scenario``; see the module text."""
    from pathlib import Path

    from ..config import apply_pairs
    from .linear_margins import linear_predictions

    workers = max(1, workers or os.cpu_count() or 1)
    base = scenario.to_dict()
    base.setdefault("output", {})["plots"] = False
    own_pool = pool is None
    pool = pool or _Pool(workers)
    try:
        nominal = pool.map([(base, None)])[0]
        report = {"scenario": scenario.name, "controller": scenario.controller.kind,
                  "criterion": f"no divergence and RMS error <= {rms_factor:g} x the nominal run's",
                  "nominal": nominal}
        if nominal["status"] != "ok":
            report["margins"] = {}
            report["note"] = f"the nominal run is not ok ({nominal['status']}): no margins"
            return report
        threshold = rms_factor * nominal["rms_error_deg"]
        specs = [s for s in margin_specs(scenario, nominal.get("peak_aileron_deg", math.nan))
                 if only is None or s.name in only]
        try:
            predictions = linear_predictions(scenario)
        except Exception as exc:  # a law without a linearisation
            predictions = {"_error": str(exc)}
        searches = [_Search(s, s.nominal) for s in specs]
        per_margin = max(1, workers // max(1, len(specs))) if len(specs) < workers else 1
        rounds = 0
        while True:
            batch = []
            for search in searches:
                for value in search.proposals(per_margin):
                    data = apply_pairs(base, [(path, v, f"{search.spec.name}={value:g}")
                                              for path, v in search.spec.overrides(value)], Path("<margins>"))
                    batch.append((search, value, (data, base if search.spec.keep_design else None)))
            if not batch:
                break
            rows = pool.map([job for _, _, job in batch])
            rounds += 1
            grouped: dict[int, list] = {}
            for (search, value, _), row in zip(batch, rows):
                ok = row["status"] == "ok" and row["rms_error_deg"] <= threshold
                grouped.setdefault(id(search), []).append((value, ok, row))
            for search in searches:
                if id(search) in grouped:
                    search.update(grouped[id(search)])
            if progress:
                progress(rounds, sum(s.done for s in searches), len(searches))
        report["rounds"] = rounds
        report["runs"] = 1 + sum(len(s.probes) for s in searches)
        report["margins"] = {s.spec.name: s.report(predictions.get(s.spec.name)) for s in searches}
        return report
    finally:
        if own_pool:
            pool.close()


def measure_sweep_margins(spec, workers: Optional[int] = None, rms_factor: float = RMS_FACTOR,
                          only: Optional[list[str]] = None, progress=None) -> dict:
    """Margins at every point of a sweep (:class:`fsmrac_cli.sweep.spec.SweepSpec`), one pool for all."""
    workers = max(1, workers or os.cpu_count() or 1)
    pool = _Pool(workers)
    points = []
    try:
        for i, run in enumerate(spec.runs):
            report = measure_margins(run.scenario, workers, rms_factor, only, pool=pool)
            from ..quantities import point_words

            points.append({"point": run.labels, "values": run.point, "seed": run.seed,
                           "words": {k: point_words(k, v, run.scenario) for k, v in run.point.items()}, **report})
            if progress:
                progress(i + 1, len(spec.runs))
    finally:
        pool.close()
    return {"sweep": spec.name, "axes": [axis.key for axis in spec.axes], "points": points}


def plot_sweep_margins(sweep: dict, margin: str, path, scenario=None):
    """Margin (bracket as a bar) against the first numeric axis, one line per other-axis
    combination (in words, coloured by controller); labels with units from the schema."""
    from matplotlib.lines import Line2D

    from ..plotting import _pyplot, _save, controller_color, legend_outside, math_label, plain_log_ticks
    from ..quantities import Quantity, key_quantity

    axes = sweep["axes"]
    numeric = next((a for a in axes if all(isinstance(p["values"][a], (int, float)) for p in sweep["points"])), None)
    if numeric is None:
        raise ValueError("no numeric sweep axis to plot against")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(8.5, 4), layout="constrained")
    groups: dict[str, list] = {}
    colour_of: dict[str, str] = {}
    failed = []
    name, unit = margin, ""
    for p in sweep["points"]:
        words = p.get("words") or {}
        others = [a for a in axes if a != numeric]
        label = ", ".join(str(words.get(a, p["point"][a])) for a in others) or "nominal"
        colour_of[label] = str(words.get(next((a for a in others if "." not in a), ""), label))
        m = p.get("margins", {}).get(margin)
        if m is None:
            failed.append((p["values"][numeric], label))
            continue
        name, unit = m.get("label", margin), m["unit"]
        low, high = m["bracket"]
        groups.setdefault(label, []).append((p["values"][numeric], low, high))
    quantity = Quantity(margin, name, unit)
    brackets = [v for rows in groups.values() for r in rows for v in r[1:] if v is not None]
    shown, factor = quantity.scale(brackets)
    opened = False
    for label, rows in groups.items():
        rows.sort()
        color = controller_color(colour_of[label])
        x = np.array([r[0] for r in rows], dtype=float)
        low = np.array([np.nan if r[1] is None else r[1] for r in rows], dtype=float) * factor
        high = np.array([np.nan if r[2] is None else r[2] for r in rows], dtype=float) * factor
        ax.plot(x, low, "o-", color=color, label=label)
        ax.vlines(x, low, high, color=color, alpha=0.6)
        open_ = np.isnan(high)
        if open_.any():
            opened = True
            ax.plot(x[open_], low[open_], "^", color=color)
    labelled = set()
    for x, label in failed:  # one legend entry per group
        text = f"{label}: nominal run not ok"
        ax.axvline(x, color="grey", ls=":", lw=1, label=None if text in labelled else text)
        labelled.add(text)
    values = [p["values"][numeric] for p in sweep["points"]]
    xq = key_quantity(numeric, scenario)
    if min(values) > 0 and max(values) / min(values) > 10:
        ax.set_xscale("log")
        plain_log_ticks(ax.xaxis, values)
    ax.set_yscale("log")
    plain_log_ticks(ax.yaxis)
    ax.plot([], [], color="black", alpha=0.6, label="bar: bracket (last stable, first lost)")
    if opened:
        ax.plot([], [], "^", color="black", label="open bracket: no loss found")
    ax.set_xlabel(math_label(xq.label(values)))
    ax.set_ylabel(math_label(f"{name} ({shown})" if shown else name))
    ax.set_title(f"{sweep['sweep']}: {name}", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    legend_outside(ax)
    _save(fig, path)
    plt.close(fig)
    return path


def _cell(value) -> str:
    return "open" if value is None else f"{value:.4g}"


def markdown_tables(reports: list[dict]) -> str:
    """One Markdown table per scenario: margin, bracket, first failure, linear prediction."""
    lines = []
    for report in reports:
        lines += [f"### {report['scenario']} ({report['controller']})", "",
                  f"Criterion: {report['criterion']}; nominal RMS error "
                  f"{report['nominal'].get('rms_error_deg', float('nan')):.4g} deg, status {report['nominal']['status']}.", ""]
        if report.get("note"):
            lines += [report["note"], ""]
            continue
        rows = []
        for name, m in report["margins"].items():
            low, high = m["bracket"]
            prediction = m.get("linear_prediction") or {}
            rows.append([name, m["unit"], m["nominal"], f"[{_cell(low)}, {_cell(high)}]",
                         m.get("first_failure", m.get("note", "")),
                         _cell(prediction.get("value")) if prediction else "-", prediction.get("method", "")])
        lines += table_lines(["margin", "unit", "nominal", "bracket [acceptable, not]", "first failure",
                              "linear prediction", "method"], rows, formats={"nominal": ".4g"})
        lines.append("")
    return "\n".join(lines)
