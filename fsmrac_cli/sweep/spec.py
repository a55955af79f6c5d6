"""Sweep specifications: a base scenario, axes (any dotted key), seeds.

A sweep file::

    base: ../challenge.yaml          # relative to the sweep file
    name: actuator                   # default: the file name
    grid:                            # Cartesian product of the axes
      actuator.omega: [50.27, 62.83]
      sample_time: logspace(-4, -2, 3)
      controller: [{kind: mfc}, {kind: fsmrac, leakage: sigma}]
    seeds: 0:32                      # gust and noise seed of every point (or [0, 5], or 8)
    set: {duration: 50, output.decimate: 100}   # fixed overrides of every run
    out: results/sweeps/actuator     # default results/sweeps/<name>

On the command line the same axes are ``--grid KEY=V1,V2,...``.
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np
import yaml

from ..config import Scenario, apply_pairs, parse_override, parse_yaml, read_resolved, read_yaml, short, validate_scenario
from ..running.runner import run_identity
from ..errors import ConfigError

_RANGE = re.compile(r"^\s*(logspace|linspace|range)\s*\((.*)\)\s*$")
SWEEP_KEYS = {"base", "name", "grid", "seeds", "set", "out", "description", "max_runs"}
#: Runs one sweep may have unless ``--max-runs`` / ``max_runs:`` says more (README, Bad input):
#: every run is resolved and validated up front, about 10 kB of memory and a few ms each.
MAX_RUNS = 10_000


@dataclass(frozen=True)
class Axis:
    """One sweep axis: a dotted scenario key and its values."""

    key: str
    values: tuple

    def label(self, value: Any) -> str:
        return value_label(value)


def value_label(value: Any) -> str:
    """Short text for a value: dict sections by kind and their other keys."""
    if isinstance(value, dict):
        kind = value.get("kind", "")
        rest = ",".join(f"{k}={value_label(v)}" for k, v in value.items() if k != "kind")
        return f"{kind}({rest})" if rest else str(kind)
    if isinstance(value, float):
        return f"{value:g}"
    if isinstance(value, (list, tuple)):
        return "[" + ",".join(value_label(v) for v in value) + "]"
    return str(value)


def _split_top_level(text: str) -> list[str]:
    """Split on commas outside brackets and braces."""
    parts, depth, current = [], 0, ""
    for char in text:
        if char in "[{(":
            depth += 1
        elif char in "]})":
            depth -= 1
        if char == "," and depth == 0:
            parts.append(current)
            current = ""
        else:
            current += char
    parts.append(current)
    return [p.strip() for p in parts if p.strip()]


def expand_values(raw: Any, where: str, max_values: int = MAX_RUNS) -> tuple:
    """A list, a range text (``logspace(a, b, n)``, ``linspace(a, b, n)``,
    ``range(a, b[, step])``) or a comma-separated text -> tuple of values."""
    if isinstance(raw, (list, tuple)):
        if not raw:
            raise ConfigError(f"{where}: an axis needs at least one value. Fix: list the values, e.g. [1, 2, 3].")
        if len(raw) > max_values:
            raise ConfigError(f"{where}: {len(raw)} values, more than {max_values}. Fix: fewer values, or --max-runs N.")
        return tuple(_number_or_value(v) for v in raw)
    if isinstance(raw, str):
        match = _RANGE.match(raw)
        if match:
            return _range_values(match.group(1), match.group(2), raw, where, max_values)
        parts = _split_top_level(raw)
        if not parts:
            raise ConfigError(f"{where}: no values in {short(raw)}. Fix: list them, e.g. --grid {where.split()[-1]}=1,2,3.")
        if len(parts) > max_values:
            raise ConfigError(f"{where}: {len(parts)} values, more than {max_values}. Fix: fewer values, or --max-runs N.")
        return tuple(_number_or_value(parse_yaml(p, where)) for p in parts)
    return (raw,)


def _range_values(kind: str, body: str, raw: str, where: str, max_values: int) -> tuple:
    """``logspace(a, b, n)``, ``linspace(a, b, n)``, ``range(a, b[, step])``: counted before allocating."""
    usage = "Fix: write logspace(a, b, n), linspace(a, b, n) or range(a, b, step) with finite numbers"
    try:
        args = [float(a) for a in body.split(",")]
    except ValueError:
        raise ConfigError(f"{where}: cannot read {short(raw)}. {usage}.") from None
    if not all(math.isfinite(a) for a in args) or len(args) != (3 if kind != "range" else len(args)) \
            or not 2 <= len(args) <= 3:
        raise ConfigError(f"{where}: cannot read {short(raw)}. {usage}.")
    if kind == "range":
        start, stop, step = (*args, 1.0) if len(args) == 2 else args
        if step == 0:
            raise ConfigError(f"{where}: {short(raw)} has step 0. {usage}, step not 0.")
        count = math.ceil((stop - start) / step)
    else:
        count = args[2]
        if count != int(count):
            raise ConfigError(f"{where}: {short(raw)}: the count n must be a whole number. {usage}.")
    if count < 1:
        raise ConfigError(f"{where}: {short(raw)} has no values. Fix: check the bounds and count.")
    if count > max_values:
        raise ConfigError(f"{where}: {short(raw)} has {count:.4g} values, more than {max_values}. "
                          "Fix: fewer values, or raise the limit with --max-runs N.")
    if kind == "logspace":
        values = np.logspace(args[0], args[1], int(count))
    elif kind == "linspace":
        values = np.linspace(args[0], args[1], int(count))
    else:
        values = np.arange(start, stop, step)
    return tuple(float(v) for v in values)


def _number_or_value(value: Any) -> Any:
    """YAML 1.1 reads ``1e-4`` (no dot) as text; an axis value that is a number is one."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def parse_axis(text: str, max_values: int = MAX_RUNS) -> Axis:
    """``"actuator.omega=50.27,62.83"`` -> Axis."""
    key, sep, raw = text.partition("=")
    if not sep or not key.strip() or not all(p.strip() for p in key.split(".")):
        raise ConfigError(f"--grid {short(text)}: expected KEY=V1,V2,... Fix: e.g. --grid sample_time=1e-4,1e-3")
    return Axis(key.strip(), expand_values(raw, f"--grid {key.strip()}", max_values))


def parse_seeds(raw: Any, where: str = "--seeds", max_runs: int = MAX_RUNS, _text: bool = True) -> tuple[int, ...]:
    """``"0:32"`` -> 0..31; ``[1, 5]`` -> (1, 5); ``8`` -> 0..7; ``None`` -> (). Counted before expanding."""
    usage = "Fix: write START:STOP (e.g. 0:32), a list [0, 1] or a count"
    if raw is None:
        return ()
    if isinstance(raw, bool) or isinstance(raw, float):
        raise ConfigError(f"{where}: got {short(raw)}. {usage}.")
    if isinstance(raw, int):
        if raw < 1:
            raise ConfigError(f"{where}: a seed count must be >= 1, got {raw}. {usage}, e.g. --seeds 8.")
        if raw > max_runs:
            raise ConfigError(f"{where}: {raw} seeds, more than {max_runs} runs. Fix: fewer seeds, or --max-runs N.")
        return tuple(range(raw))
    if isinstance(raw, (list, tuple)):
        if not raw or not all(isinstance(s, int) and not isinstance(s, bool) and 0 <= s < 2**63 for s in raw):
            raise ConfigError(f"{where}: seeds must be whole numbers in [0, 2**63), got {short(raw)}. {usage}.")
        if len(raw) > max_runs:
            raise ConfigError(f"{where}: {len(raw)} seeds, more than {max_runs} runs. Fix: fewer seeds, or --max-runs N.")
        return tuple(raw)
    text = str(raw)
    match = re.fullmatch(r"\s*(\d+)\s*:\s*(\d+)\s*", text)
    if match:
        start, stop = int(match.group(1)), int(match.group(2))
        if stop <= start:
            raise ConfigError(f"{where}: {short(text)} is empty. Fix: write START:STOP with STOP > START, e.g. 0:32.")
        if stop > 2**63:
            raise ConfigError(f"{where}: seeds must lie below 2**63, got {short(text)}. {usage}.")
        if stop - start > max_runs:
            raise ConfigError(f"{where}: {short(text)} is {stop - start} seeds, more than {max_runs} runs. "
                              "Fix: fewer seeds, or raise the limit with --max-runs N.")
        return tuple(range(start, stop))
    if _text:
        try:
            value = parse_yaml(text, where)
        except ConfigError:
            value = None
        if not isinstance(value, str) and value is not None:
            return parse_seeds(value, where, max_runs, _text=False)
    raise ConfigError(f"{where}: cannot read {short(text)}. {usage}.")


def share_sections(scenario: Scenario, name: str, pool: dict) -> Scenario:
    """``scenario`` named ``name``, each frozen section replaced by an equal one already in
    ``pool`` (looked up by its class and JSON form), or added to it. Runs of a sweep differ in a
    seed or an axis value, so they share most sections: a 1000-run sweep held 10 kB a run (model
    and job dict), which every forked worker counts again in its resident memory."""
    sections = {}
    for field in _section_fields(scenario):
        section = getattr(scenario, field)
        known = pool.get(id(section))  # a section object met before (validated once: validate_scenario)
        if known is not None and known[0] is section:
            sections[field] = known[1]
            continue
        pooled = pool.setdefault((type(section), section.model_dump_json()), section)
        # equal JSON is not enough where a field typed as a base class holds a subclass (its
        # own fields are left out of this dump): only an equal model is shared
        sections[field] = pooled if pooled == section else section
        pool[id(section)] = (section, sections[field])  # kept with it, so its id stays its own
    return scenario.model_copy(update={"name": name, **sections})


def job_dict(scenario: Scenario, dumped: dict) -> dict:
    """``scenario.to_dict()`` with one dict per section object (``dumped``: ``id(section) ->
    (section, its dict)``), so the job dicts of runs sharing sections (:func:`share_sections`)
    share them too; they are read-only."""
    fields = _section_fields(scenario)
    out = scenario.model_dump(mode="json", serialize_as_any=True, exclude=set(fields))
    for field in fields:
        section = getattr(scenario, field)
        hit = dumped.get(id(section))
        if hit is None:
            hit = dumped[id(section)] = (section, section.model_dump(mode="json", serialize_as_any=True))
        out[field] = hit[1]
    return {field: out[field] for field in type(scenario).model_fields if field in out}


def _section_fields(scenario: Scenario) -> list[str]:
    """The fields of ``scenario`` that hold a section (a frozen model), in field order."""
    return [field for field in type(scenario).model_fields if hasattr(getattr(scenario, field), "model_dump_json")]


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: its resolved scenario and where it sits in the grid."""

    scenario: Scenario
    point: dict  # axis key -> value
    seed: Optional[int]
    key: str     # identity hash of the scenario

    @property
    def labels(self) -> dict:
        return {k: value_label(v) for k, v in self.point.items()}


@dataclass
class SweepSpec:
    """A validated sweep: every run resolved before anything is simulated."""

    name: str
    base: Path
    axes: list[Axis]
    seeds: tuple[int, ...]
    fixed: list  # (path, value, label) pairs applied to every run
    out: Path
    source: Path
    runs: list[RunSpec] = field(default_factory=list)
    max_runs: int = MAX_RUNS

    @property
    def planned(self) -> int:
        """Runs of the grid (points x seeds), counted without expanding it."""
        return math.prod(len(axis.values) for axis in self.axes) * max(1, len(self.seeds))

    def resolve(self) -> "SweepSpec":
        if self.planned > self.max_runs:
            sizes = " x ".join([f"{len(a.values)} ({a.key})" for a in self.axes] + [f"{len(self.seeds)} seeds"] * bool(self.seeds))
            raise ConfigError(
                f"{self.source}: runs: the sweep has {self.planned} runs ({sizes}), more than the {self.max_runs} "
                "allowed. Fix: fewer values or seeds, or raise the limit with --max-runs N (or max_runs: in the sweep file).")
        base = read_resolved(self.base)
        problems: list[str] = []
        values = [axis.values for axis in self.axes] or [()]
        combos = itertools.product(*values) if self.axes else [()]
        seen: dict[str, RunSpec] = {}
        sections: dict = {}  # shared section models (share_sections)
        validated: dict = {}  # section mappings validated (validate_scenario)
        for combo in combos:
            point = {axis.key: value for axis, value in zip(self.axes, combo)}
            pairs = list(self.fixed)
            pairs += [(axis.key.split("."), value, f"grid {axis.key}={value_label(value)}")
                      for axis, value in zip(self.axes, combo)]
            combined = apply_pairs(base, pairs, self.source)  # a point's seeds share it (read only)
            for seed in self.seeds or (None,):
                data = _with_seed(combined, seed) if seed is not None else dict(combined)
                data["output"] = {**(data.get("output") or {}), "plots": False}
                try:
                    scenario = validate_scenario(data, self.source, validated)
                except ConfigError as exc:
                    where = ", ".join(f"{k}={value_label(v)}" for k, v in point.items())
                    problems.append(f"{exc} (sweep point {where}{'' if seed is None else f', seed {seed}'})")
                    continue
                key = run_identity(scenario)[:16]
                if key not in seen:
                    scenario = share_sections(scenario, f"{self.name}-{key[:10]}", sections)
                    seen[key] = RunSpec(scenario, point, seed, key)
        if problems:
            problems = list(dict.fromkeys(problems))
            more = f"\n... and {len(problems) - 5} more problems like these" if len(problems) > 5 else ""
            raise ConfigError("\n".join(problems[:5]) + more)
        self.runs = list(seen.values())
        return self


def _with_seed(data: dict, seed: int) -> dict:
    """Set the gust and noise seeds of a point (each signal has its own stream)."""
    data = dict(data)
    for section in ("disturbance", "noise"):
        if isinstance(data.get(section), dict) and data[section].get("kind") not in (None, "none", "sine"):
            data[section] = {**data[section], "seed": seed}
    return data


def is_sweep_file(data: dict) -> bool:
    """A sweep file has a ``base:`` key (a scenario never does): the one rule."""
    return isinstance(data, dict) and "base" in data


def is_sweep_path(path: Path) -> bool:
    """Whether the file at ``path`` is a sweep file (:func:`is_sweep_file`). A file that cannot
    be read is not: the scenario loader then says why, with the same message."""
    try:
        return is_sweep_file(read_yaml(Path(path), Path(path)))
    except ConfigError:
        return False


def load_sweep(path: Path, grid: Optional[list[str]] = None, seeds: Optional[str] = None,
               overrides: Optional[list[str]] = None, out: Optional[Path] = None,
               max_runs: Optional[int] = None) -> SweepSpec:
    """Read a sweep file, or take a scenario file as the base of command-line axes."""
    path = Path(path)
    raw = read_yaml(path, path)
    limit = max_runs
    if limit is None and is_sweep_file(raw) and raw.get("max_runs") is not None:
        limit = raw["max_runs"]
        if not isinstance(limit, int) or isinstance(limit, bool) or limit < 1:
            raise ConfigError(f"{path}: max_runs: must be a whole number >= 1, got {short(limit)}. Fix: e.g. max_runs: 20000")
    limit = limit or MAX_RUNS
    cli_axes = [parse_axis(text, limit) for text in grid or []]
    if is_sweep_file(raw):
        unknown = sorted(set(map(str, raw)) - SWEEP_KEYS)
        if unknown:
            raise ConfigError(
                f"{path}: {unknown[0]}: not a sweep-file key, got {short(raw.get(unknown[0]))}. Fix: remove it; sweep "
                f"files take {', '.join(sorted(SWEEP_KEYS))} (scenario keys go under 'set:')."
            )
        if not isinstance(raw["base"], str) or not raw["base"] or "\0" in raw["base"]:
            raise ConfigError(f"{path}: base: must be a scenario file name, got {short(raw['base'])}. Fix: base: ../challenge.yaml")
        base = path.parent / raw["base"]
        name = str(raw.get("name") or path.stem)
        if not re.fullmatch(r"[A-Za-z0-9_.\-]{1,80}", name):
            raise ConfigError(f"{path}: name: {short(name)} is not a short file-name-safe name. Fix: use at most 80 "
                              "letters, digits, '_', '-' or '.'.")
        grid_raw = raw.get("grid") or {}
        if not isinstance(grid_raw, dict):
            raise ConfigError(f"{path}: grid: must map keys to value lists, got {short(grid_raw)}. Fix: grid: {{sample_time: [1e-4, 1e-3]}}")
        axes = [Axis(str(k), expand_values(v, f"{path}: grid.{k}", limit)) for k, v in grid_raw.items()]
        fixed_raw = raw.get("set") or {}
        if not isinstance(fixed_raw, dict):
            raise ConfigError(f"{path}: set: must map keys to values, got {short(fixed_raw)}. Fix: set: {{duration: 20}}")
        fixed = [(str(k).split("."), v, f"set {k}") for k, v in fixed_raw.items()]
        seed_values = parse_seeds(raw.get("seeds"), f"{path}: seeds", limit)
        if raw.get("out") is not None and (not isinstance(raw["out"], str) or "\0" in raw["out"]):
            raise ConfigError(f"{path}: out: must be a directory name, got {short(raw['out'])}. Fix: out: results/sweeps/x")
        default_out = Path(raw["out"]) if raw.get("out") else Path("results") / "sweeps" / name
    else:
        base, name, axes, fixed, seed_values = path, path.stem, [], [], ()
        default_out = Path("results") / "sweeps" / path.stem
    by_key = {axis.key: axis for axis in axes}
    for axis in cli_axes:
        by_key[axis.key] = axis
    fixed += [(*parse_override(text), f"--set {text}") for text in overrides or []]
    if seeds is not None:
        seed_values = parse_seeds(seeds, max_runs=limit)
    spec = SweepSpec(name, base, list(by_key.values()), seed_values, fixed, Path(out) if out else default_out, path,
                     max_runs=limit)
    return spec.resolve()

