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
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import numpy as np
import yaml

from ..config import Scenario, apply_pairs, read_resolved, validate_scenario
from ..errors import ConfigError

_RANGE = re.compile(r"^\s*(logspace|linspace|range)\s*\((.*)\)\s*$")
SWEEP_KEYS = {"base", "name", "grid", "seeds", "set", "out", "description"}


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


def expand_values(raw: Any, where: str) -> tuple:
    """A list, a range text (``logspace(a, b, n)``, ``linspace(a, b, n)``,
    ``range(a, b[, step])``) or a comma-separated text -> tuple of values."""
    if isinstance(raw, (list, tuple)):
        if not raw:
            raise ConfigError(f"{where}: an axis needs at least one value. Fix: list the values, e.g. [1, 2, 3].")
        return tuple(_number_or_value(v) for v in raw)
    if isinstance(raw, str):
        match = _RANGE.match(raw)
        if match:
            try:
                args = [float(a) for a in match.group(2).split(",")]
                if match.group(1) == "logspace":
                    values = np.logspace(args[0], args[1], int(args[2]))
                elif match.group(1) == "linspace":
                    values = np.linspace(args[0], args[1], int(args[2]))
                else:
                    values = np.arange(*args)
            except (ValueError, IndexError, TypeError):
                raise ConfigError(
                    f"{where}: cannot read {raw!r}. Fix: write logspace(a, b, n), linspace(a, b, n) or range(a, b, step)."
                ) from None
            if values.size == 0:
                raise ConfigError(f"{where}: {raw!r} has no values. Fix: check the bounds and count.")
            return tuple(float(v) for v in values)
        parts = _split_top_level(raw)
        try:
            return tuple(_number_or_value(yaml.safe_load(p)) for p in parts)
        except yaml.YAMLError:
            raise ConfigError(f"{where}: cannot read the values {raw!r} as YAML. Fix: e.g. 1e-4,1e-3,1e-2.") from None
    return (raw,)


def _number_or_value(value: Any) -> Any:
    """YAML 1.1 reads ``1e-4`` (no dot) as text; an axis value that is a number is one."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            return value
    return value


def parse_axis(text: str) -> Axis:
    """``"actuator.omega=50.27,62.83"`` -> Axis."""
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--grid {text!r}: expected KEY=V1,V2,... Fix: e.g. --grid sample_time=1e-4,1e-3")
    return Axis(key.strip(), expand_values(raw, f"--grid {key.strip()}"))


def parse_seeds(raw: Any, where: str = "--seeds") -> tuple[int, ...]:
    """``"0:32"`` -> 0..31; ``[1, 5]`` -> (1, 5); ``8`` -> 0..7; ``None`` -> ()."""
    if raw is None:
        return ()
    if isinstance(raw, bool):
        raise ConfigError(f"{where}: got {raw!r}. Fix: write 0:32, a list [0, 1] or a count.")
    if isinstance(raw, int):
        if raw < 1:
            raise ConfigError(f"{where}: a seed count must be >= 1, got {raw}. Fix: e.g. --seeds 8")
        return tuple(range(raw))
    if isinstance(raw, (list, tuple)):
        if not all(isinstance(s, int) and not isinstance(s, bool) and s >= 0 for s in raw):
            raise ConfigError(f"{where}: seeds must be non-negative integers, got {raw!r}. Fix: e.g. [0, 1, 2].")
        return tuple(raw)
    text = str(raw)
    match = re.fullmatch(r"\s*(\d+)\s*:\s*(\d+)\s*", text)
    if match:
        start, stop = int(match.group(1)), int(match.group(2))
        if stop <= start:
            raise ConfigError(f"{where}: {text!r} is empty. Fix: write START:STOP with STOP > START, e.g. 0:32.")
        return tuple(range(start, stop))
    try:
        return parse_seeds(yaml.safe_load(text), where)
    except (yaml.YAMLError, ConfigError):
        raise ConfigError(f"{where}: cannot read {text!r}. Fix: write 0:32, a list [0, 1] or a count.") from None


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

    def resolve(self) -> "SweepSpec":
        base = read_resolved(self.base)
        problems: list[str] = []
        values = [axis.values for axis in self.axes] or [()]
        combos = itertools.product(*values) if self.axes else [()]
        seen: dict[str, RunSpec] = {}
        for combo in combos:
            point = {axis.key: value for axis, value in zip(self.axes, combo)}
            for seed in self.seeds or (None,):
                pairs = list(self.fixed)
                pairs += [(axis.key.split("."), value, f"grid {axis.key}={value_label(value)}")
                          for axis, value in zip(self.axes, combo)]
                data = apply_pairs(base, pairs, self.source)
                if seed is not None:
                    data = _with_seed(data, seed)
                data["output"] = {**(data.get("output") or {}), "plots": False}
                try:
                    scenario = validate_scenario(data, self.source)
                except ConfigError as exc:
                    where = ", ".join(f"{k}={value_label(v)}" for k, v in point.items())
                    problems.append(f"{exc} (sweep point {where}{'' if seed is None else f', seed {seed}'})")
                    continue
                key = scenario.identity()[:16]
                scenario = scenario.model_copy(update={"name": f"{self.name}-{key[:10]}"})
                seen.setdefault(key, RunSpec(scenario, point, seed, key))
        if problems:
            raise ConfigError("\n".join(dict.fromkeys(problems)))
        self.runs = list(seen.values())
        return self


def _with_seed(data: dict, seed: int) -> dict:
    """Set the gust and noise seeds of a point (each signal has its own stream)."""
    data = dict(data)
    for section in ("disturbance", "noise"):
        if isinstance(data.get(section), dict) and data[section].get("kind") not in (None, "none", "sine"):
            data[section] = {**data[section], "seed": seed}
    return data


def load_sweep(path: Path, grid: Optional[list[str]] = None, seeds: Optional[str] = None,
               overrides: Optional[list[str]] = None, out: Optional[Path] = None) -> SweepSpec:
    """Read a sweep file, or take a scenario file as the base of command-line axes."""
    from ..config import _read_yaml, parse_override

    path = Path(path)
    raw = _read_yaml(path, path)
    cli_axes = [parse_axis(text) for text in grid or []]
    if "base" in raw:
        unknown = sorted(set(raw) - SWEEP_KEYS)
        if unknown:
            raise ConfigError(
                f"{path}: {unknown[0]}: not a sweep-file key, got {raw[unknown[0]]!r}. Fix: remove it; sweep files take "
                f"{', '.join(sorted(SWEEP_KEYS))} (scenario keys go under 'set:')."
            )
        base = path.parent / str(raw["base"])
        name = str(raw.get("name") or path.stem)
        grid_raw = raw.get("grid") or {}
        if not isinstance(grid_raw, dict):
            raise ConfigError(f"{path}: grid: must map keys to value lists, got {grid_raw!r}. Fix: grid: {{sample_time: [1e-4, 1e-3]}}")
        axes = [Axis(str(k), expand_values(v, f"{path}: grid.{k}")) for k, v in grid_raw.items()]
        fixed_raw = raw.get("set") or {}
        if not isinstance(fixed_raw, dict):
            raise ConfigError(f"{path}: set: must map keys to values, got {fixed_raw!r}. Fix: set: {{duration: 20}}")
        fixed = [(str(k).split("."), v, f"set {k}") for k, v in fixed_raw.items()]
        seed_values = parse_seeds(raw.get("seeds"), f"{path}: seeds")
        default_out = Path(raw["out"]) if raw.get("out") else Path("results") / "sweeps" / name
    else:
        base, name, axes, fixed, seed_values = path, path.stem, [], [], ()
        default_out = Path("results") / "sweeps" / path.stem
    by_key = {axis.key: axis for axis in axes}
    for axis in cli_axes:
        by_key[axis.key] = axis
    fixed += [(*parse_override(text), f"--set {text}") for text in overrides or []]
    if seeds is not None:
        seed_values = parse_seeds(seeds)
    spec = SweepSpec(name, base, list(by_key.values()), seed_values, fixed, Path(out) if out else default_out, path)
    return spec.resolve()

