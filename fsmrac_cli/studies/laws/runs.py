"""The runs of the laws study, through the sweep machinery (:mod:`fsmrac_cli.sweep`).

Every run is a row of a batch record ``<out>/runs/batch-<hash>.h5`` (the study keeps no traces;
:func:`fsmrac_cli.storage.write_record`), or of an older study a file ``<out>/runs/<key>.h5``
(``key``: the run's identity, scenario and code, :func:`fsmrac_cli.running.runner.run_identity`):
a run already complete is read back, not rerun, whichever phase asked for it first. Phases, each one process pool:

1. tuning, in rounds: every law's grid on the tuning seeds (challenge case), plus the same
   points with the constraint's measurement delay on the delay seeds; then the rule of
   :mod:`.protocol` and, where the choice sits on an edge, the next round with the grid extended;
2. trade-offs: the delay margin (``fsmrac margins``' bisection, measurement path) along the
   first tuning axis at the chosen values of the others, on the first tuning seed;
3. evaluation: every entry (a law at its tuned point; a thesis law also at the thesis gains)
   on every scenario of the matrix and every evaluation seed.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from ...storage import atomic_path, check_writable
from ...sweep.spec import Axis as SweepAxis
from ...sweep.spec import SweepSpec, job_dict
from .protocol import (Law, Point, PointScore, Protocol, choose, extensions, nearest, overrides, point_text,
                       points)

Log = Callable[[str], None]


@dataclass(frozen=True)
class Entry:
    """A law at one point of its grid: what the evaluation runs."""

    name: str       # e.g. "mrac" (tuned) or "mrac@thesis"
    law: Law
    point: Optional[Point]  # None: the config's own values
    label: str

    def fixed(self) -> dict:
        return overrides(self.law, self.point) if self.point is not None else {}


def _pairs(fixed: dict, label: str) -> list:
    return [(key.split("."), value, f"{label} {key}") for key, value in fixed.items()]


def _spec(name: str, law: Law, seeds, fixed: dict, out: Path, protocol: Protocol, axes: tuple = ()) -> SweepSpec:
    fixed = {**fixed, "output.decimate": 100, "output.traces": "none"}
    if protocol.duration is not None:
        fixed["duration"] = protocol.duration
    return SweepSpec(name, law.path, list(axes), tuple(seeds), _pairs(fixed, "study laws"), out, law.path).resolve()


class Runner:
    """Collects specs, runs what is missing in one pool, hands back rows with their seeds."""

    def __init__(self, out: Path, workers: Optional[int], log: Log) -> None:
        self.runs_dir = out / "runs"
        check_writable(self.runs_dir)
        self.workers, self.log = workers, log
        self.done = 0
        self.ran = 0
        self.failed: dict[str, str] = {}  # run key -> message of a run that raised

    def run(self, specs: list[SweepSpec], what: str) -> list[list[dict]]:
        from ...sweep.execute import execute, read_records, read_row

        rows: dict[str, dict] = {}
        jobs, seen = [], set()
        dumped: dict = {}  # one dict per shared section (sweep.spec.job_dict)
        recorded = read_records(self.runs_dir)
        for spec in specs:
            for run in spec.runs:
                path = self.runs_dir / f"{run.key}.h5"
                if run.key in rows or run.key in seen:
                    continue
                row = recorded.get(run.key) or (read_row(path) if path.exists() else None)
                if row is not None:
                    rows[run.key] = row
                else:
                    seen.add(run.key)
                    jobs.append((run.key, job_dict(run.scenario, dumped), str(path)))
        self.log(f"study laws, {what}: {len(jobs)} runs to do, {len(rows)} already complete")
        self.done += len(rows)
        self.ran += len(jobs)
        if jobs:
            rows.update(execute(jobs, str(specs[0].source.parent), workers=self.workers, records=True))
        for key, row in rows.items():  # a run that could not run is the study's error, not the law's: said
            if row["status"] == "failed" and key not in self.failed:
                self.failed[key] = row["message"]
                self.log(f"study laws, {what}: run {key} failed: {row['message'][:300]}")
        return [[{**rows[run.key], "seed": run.seed, "key": run.key} for run in spec.runs] for spec in specs]


def plan(protocol: Protocol, probes_per_margin: int = 14) -> dict:
    """The study's run count before any extension: tuning, trade-off probes (about
    ``probes_per_margin`` per bisection), evaluation (a scenario without random inputs: one run)."""
    tuned = [law for law in protocol.laws if law.axes]
    tuning = sum(len(points(law.axes)) for law in tuned) * (len(protocol.tuning_seeds) + len(protocol.delay_seeds))
    margins = sum(len(law.axes[0].values) for law in tuned) * probes_per_margin
    n_entries = len(protocol.laws) + sum(law.thesis for law in protocol.laws)
    seeded = [s for s, (_, changes) in protocol.scenarios.items()
              if not (changes.get("noise") == {"kind": "none"} and changes.get("disturbance") == {"kind": "none"})]
    evaluation = n_entries * (len(seeded) * len(protocol.evaluation_seeds) + (len(protocol.scenarios) - len(seeded)))
    return {"tuning": tuning, "margins": margins, "evaluation": evaluation,
            "total": tuning + margins + evaluation}


# ---------------------------------------------------------------------------
# 1. tuning
# ---------------------------------------------------------------------------
def _score(runs: list[dict], delayed: list[dict], factor: float) -> PointScore:
    ok = [r for r in runs if r["status"] == "ok"]
    by_seed = {r["seed"]: r for r in runs}
    delay_ok = all(d["status"] == "ok" and by_seed[d["seed"]]["status"] == "ok"
                   and d["rms_error_deg"] <= factor * by_seed[d["seed"]]["rms_error_deg"] for d in delayed)

    def mean(metric: str) -> float:
        return float(np.mean([r[metric] for r in ok])) if len(ok) == len(runs) and ok else math.nan

    return PointScore(len(runs), len(runs) - len(ok), delay_ok, mean("rms_error_deg"), mean("rms_command_gap_deg"),
                      mean("rms_command_rate_deg_s"))


def tune(protocol: Protocol, runner: Runner, out: Path) -> dict[str, dict]:
    """Every law's tuning, in rounds; ``{law: {"axes", "initial", "scores", "chosen", "rounds", ...}}``."""
    c = protocol.constraints
    state = {law.name: {"law": law, "axes": law.axes, "initial": law.axes, "scores": {}, "rounds": 0}
             for law in protocol.laws if law.axes}
    pending = {name: points(s["axes"]) for name, s in state.items()}
    while pending:
        specs, index = [], []
        for name, todo in pending.items():
            law = state[name]["law"]
            for point in todo:
                fixed = overrides(law, point)
                specs.append(_spec(f"tune-{name}", law, protocol.tuning_seeds, fixed, out, protocol))
                specs.append(_spec(f"tune-{name}-delay", law, protocol.delay_seeds,
                                   {**fixed, "delay.measurement": c.delay_margin_s}, out, protocol))
                index.append((name, point))
        rows = runner.run(specs, f"tuning round {1 + max(s['rounds'] for s in state.values())}")
        for i, (name, point) in enumerate(index):
            state[name]["scores"][point] = _score(rows[2 * i], rows[2 * i + 1], c.rms_factor)
        pending = {}
        for name in {n for n, _ in index}:
            s = state[name]
            s["rounds"] += 1
            chosen = choose(s["scores"], c)
            s["chosen"] = chosen
            target = chosen if chosen is not None else nearest(s["scores"], c)
            new = extensions(s["axes"], target, len(s["scores"]), protocol.budget)
            if new is not None:
                s["axes"] = new
                pending[name] = [p for p in points(new) if p not in s["scores"]]
    for s in state.values():
        law, chosen = s["law"], s["chosen"]
        s["extended"] = s["axes"] != s["initial"]
        s["interior"] = chosen is not None and not _on_edge(s["axes"], chosen)
        s["runs"] = len(s["scores"]) * (len(protocol.tuning_seeds) + len(protocol.delay_seeds))
        s["chosen_text"] = point_text(law, chosen) if chosen is not None else "none feasible"
        s["config_holds"] = chosen is not None and all(_same(overrides(law, chosen)[k], v)
                                                      for k, v in _config_values(law, chosen).items())
    return state


def _on_edge(axes, point) -> bool:
    from .protocol import edges

    return bool(edges(axes, point))


def _config_values(law: Law, point: Point) -> dict:
    from .protocol import _config_node

    return {key: _config_node(law.path, key) for key in overrides(law, point)}


def _same(a, b) -> bool:
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    try:
        return b is not None and math.isclose(float(a), float(b), rel_tol=1e-12)
    except (TypeError, ValueError):
        return a == b


def entries(protocol: Protocol, tuning: dict[str, dict]) -> list[Entry]:
    """What the evaluation runs: each law tuned (or at its config if it has no grid or no feasible
    point), and each thesis law also at the thesis gains (its config)."""
    out = []
    for law in protocol.laws:
        chosen = tuning.get(law.name, {}).get("chosen")
        if law.thesis:
            out.append(Entry(f"{law.name}@thesis", law, None, f"{law.label}, thesis gains"))
        if chosen is not None:
            out.append(Entry(law.name, law, chosen, f"{law.label}, tuned" if law.thesis else law.label))
        elif not law.thesis:
            why = "no tuning grid" if not law.axes else "no feasible grid point"
            out.append(Entry(law.name, law, None, f"{law.label} (config values: {why})"))
    return out


def reference_entry(protocol: Protocol, names: list[str]) -> str:
    """The reference of the paired rankings: the reference law at the thesis gains if a thesis law."""
    for name in (f"{protocol.reference}@thesis", protocol.reference):
        if name in names:
            return name
    return names[0]


# ---------------------------------------------------------------------------
# 2. trade-offs: delay margin along the first axis
# ---------------------------------------------------------------------------
def tradeoffs(protocol: Protocol, tuning: dict[str, dict], out: Path, workers: Optional[int], log: Log) -> dict:
    """``{law: [{"point", "margin_s", "open", "rms_error_deg", "command_gap_deg", "chosen"}]}``, cached per
    law in ``<out>/tradeoff/<law>.json`` (reused while its runs' identities are unchanged)."""
    from ...analysis.margins import measure_sweep_margins

    c = protocol.constraints
    result = {}
    for name, s in tuning.items():
        chosen = s["chosen"]
        if chosen is None:
            continue
        law, axes = s["law"], s["axes"]
        line = [p for p in points(axes) if p[1:] == chosen[1:] and p in s["scores"]]
        line.sort(key=lambda p: p[0])
        key = axes[0].key
        values = [overrides(law, p)[key] for p in line]
        fixed = {k: v for k, v in overrides(law, chosen).items() if k != key}
        spec = _spec(f"margin-{name}", law, protocol.tuning_seeds[:1], fixed, out, protocol,
                     (SweepAxis(key, tuple(values)),))
        keys = [run.key for run in spec.runs]
        cache = out / "tradeoff" / f"{name}.json"
        margins = None
        if cache.exists():
            try:
                stored = json.loads(cache.read_text())
                margins = stored["margins"] if stored.get("keys") == keys else None
            except (OSError, ValueError, KeyError):
                margins = None
        if margins is None:
            log(f"study laws, trade-offs: {name}, delay margins at {len(line)} gains")
            report = measure_sweep_margins(spec, workers, c.rms_factor, only=["delay_measurement"])
            margins = []
            for point in report["points"]:
                m = point.get("margins", {}).get("delay_measurement")
                margins.append(None if m is None else {"low": m["bracket"][0], "high": m["bracket"][1]})
            cache.parent.mkdir(parents=True, exist_ok=True)
            with atomic_path(cache) as tmp:
                tmp.write_text(json.dumps({"keys": keys, "margins": margins}))
        rows = []
        for p, m in zip(line, margins):
            score = s["scores"][p]
            rows.append({"point": p, "margin_s": None if m is None else m["low"],
                         "open": m is not None and m["high"] is None, "rms_error_deg": score.rms_error_deg,
                         "command_gap_deg": score.command_gap_deg, "command_rate_deg_s": score.command_rate_deg_s,
                         "feasible": not score.failures(c), "chosen": p == chosen})
        result[name] = rows
    return result


# ---------------------------------------------------------------------------
# 3. evaluation
# ---------------------------------------------------------------------------
def evaluate(protocol: Protocol, entry_list: list[Entry], runner: Runner, out: Path) -> dict:
    """``{scenario: {entry: rows}}`` over the evaluation seeds (a scenario without random inputs: one run)."""
    specs, index = [], []
    for scenario, (_, changes) in protocol.scenarios.items():
        for entry in entry_list:
            specs.append(_spec(f"{entry.name.replace('@', '-')}-{scenario}", entry.law, protocol.evaluation_seeds,
                               {**entry.fixed(), **changes}, out, protocol))
            index.append((scenario, entry.name))
    rows = runner.run(specs, "evaluation")
    result: dict = {s: {} for s in protocol.scenarios}
    for (scenario, name), r in zip(index, rows):
        result[scenario][name] = r
    return result


# ---------------------------------------------------------------------------
# L1 at the thesis's sample time
# ---------------------------------------------------------------------------
def l1_details(protocol: Protocol, entry_list: list[Entry], log: Log) -> list[dict]:
    """Each L1 entry (file stem starting ``l1``) on the challenge case, evaluation seed 0, traced:
    RMS of its raw estimate σ̂ against RMS of what it estimates (Δ + δ_ex), and its command activity."""
    from ...config import apply_pairs, read_resolved, validate_scenario
    from ...running import simulate

    out = []
    for entry in entry_list:
        if not entry.law.name.startswith("l1"):
            continue
        fixed = {**entry.fixed(), "output.plots": False, "output.decimate": 10}
        if protocol.duration is not None:
            fixed["duration"] = protocol.duration
        data = apply_pairs(read_resolved(entry.law.path), _pairs(fixed, "study laws"), entry.law.path)
        for section in ("disturbance", "noise"):
            data[section] = {**data[section], "seed": protocol.evaluation_seeds[0]}
        scenario = validate_scenario(data, entry.law.path)
        result = simulate(scenario)
        sig = result.signals
        sigma = sig.get("sigma_hat")
        truth = sig["wing_rock"] + sig["gust"]
        out.append({"entry": entry.name, "label": entry.label, "sample_time": scenario.sample_time,
                    "bandwidth": getattr(scenario.controller, "bandwidth", math.nan), "status": result.status,
                    "sigma_hat_rms": float(np.sqrt(np.mean(sigma ** 2))) if sigma is not None else math.nan,
                    "truth_rms": float(np.sqrt(np.mean(truth ** 2))),
                    "uad_error_rms": result.metrics["rms_estimation_error"],
                    **{k: result.metrics[k] for k in ("rms_error_deg", "rms_command_gap_deg",
                                                      "rms_command_rate_deg_s")}})
    log(f"study laws: L1 details, {len(out)} runs")
    return out


def chowdhary(log: Log) -> list[dict]:
    """Concurrent learning on Chowdhary's set-up: |W − W*| at the end, plain MRAC against CL."""
    from ...config import load_scenario
    from ...running import simulate
    from .protocol import CONFIG_DIR

    path = CONFIG_DIR / "chowdhary_cl.yaml"
    scenario = load_scenario(path)
    w_star = np.asarray(scenario.plant.model()[1])
    rows = []
    for label, changes in (("plain MRAC (Γ_W = 1, no modification)", ["controller.update={kind: sigma}"]),
                           ("concurrent learning (Γ_CL = 1, 30 points)", [])):
        result = simulate(load_scenario(path, changes))
        error = float(np.linalg.norm(result.weights[-1] - w_star)) if result.ok else math.nan
        stack = result.signals.get("stack_size")
        rows.append({"label": label, "status": result.status, "rms_error_deg": result.metrics["rms_error_deg"],
                     "weight_error": error, "relative": error / float(np.linalg.norm(w_star)),
                     "stack": int(stack[-1]) if stack is not None else None})
    log("study laws: Chowdhary concurrent-learning set-up done")
    return [{"w_star_norm": float(np.linalg.norm(w_star))}, *rows]
