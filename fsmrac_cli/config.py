"""Scenario files: typed, frozen, validated once at load time.

``load_scenario(path, overrides)`` reads YAML, resolves ``extends:`` chains
(paths relative to the including file; a component section whose ``kind``
changes replaces the inherited one instead of merging), applies ``--set``
overrides (values parsed as YAML), looks every component ``kind`` up in its
registry and validates the whole. Every failure is a :class:`ConfigError` whose
text names the file, the field path, the value and the fix.
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Literal, Optional

import yaml
from pydantic import BaseModel, Field, ValidationError, model_validator

from .controllers import CONTROLLERS
from .errors import ConfigError, UnknownComponentError
from .plant import ACTUATORS, PLANTS
from .registry import Registry
from .schema import ComponentConfig, Section
from .simulation.delay import DelayConfig, check_delays
from .signals import COMMANDS, DISTURBANCES, NOISES

#: libyaml's emitter when present (10x faster than the pure-Python one; same output).
_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)

#: Component sections: field -> (registry, default section).
COMPONENTS: dict[str, tuple[Registry, Optional[dict]]] = {
    "plant": (PLANTS, {"kind": "delta_wing_roll"}),
    "actuator": (ACTUATORS, {"kind": "second_order"}),
    "command": (COMMANDS, {"kind": "step_sequence"}),
    "disturbance": (DISTURBANCES, {"kind": "none"}),
    "noise": (NOISES, {"kind": "none"}),
    "controller": (CONTROLLERS, None),
}


class ReferenceConfig(Section):
    """Desired rigid-body dynamics (2.10): natural frequency (rad/s) and damping."""

    omega: float = Field(0.4, gt=0)
    zeta: float = Field(0.707, gt=0)


class OutputConfig(Section):
    """Where and what to write. ``dir`` defaults to ``results/<name>``."""

    dir: Optional[str] = None
    plots: bool = True
    decimate: int = Field(10, ge=1, description="store every k-th plant step; metrics use every step")
    traces: Literal["all", "none"] = Field("all", description="none: store metrics and status only")


class SimulationConfig(Section):
    """Divergence detection, after every plant step: the run stops (status ``diverged``) when a
    state or the weights leave these bounds or are not finite. The defaults are far outside
    every shipped scenario that stays ok (they reach 7.5 deg, 5 deg/s, 21 deg, |W| 53)."""

    max_roll_angle_deg: float = Field(180.0, gt=0)
    max_roll_rate_deg_s: float = Field(1000.0, gt=0)
    max_aileron_deg: float = Field(90.0, gt=0, description="actuated aileron; beyond any real surface")
    max_weight_norm: float = Field(1.0e4, gt=0, description="|W| of an adaptive law")


class Bound(Section):
    """``{min: a, max: b}``: either may be left out."""

    min: Optional[float] = None
    max: Optional[float] = None

    def holds(self, value: float) -> bool:
        if value is None or value != value:  # NaN never satisfies a bound
            return False
        return (self.min is None or value >= self.min) and (self.max is None or value <= self.max)

    def text(self) -> str:
        parts = ([f">= {self.min:g}"] if self.min is not None else []) + ([f"<= {self.max:g}"] if self.max is not None else [])
        return " and ".join(parts) or "any"


class Expectations(Section):
    """What ``fsmrac batch`` checks after the run (CI gates)."""

    status: Optional[Literal["ok", "diverged"]] = None
    diverged_at: Optional[Bound] = None
    rms_error_deg: Optional[Bound] = None
    max_error_deg: Optional[Bound] = None
    rms_aileron_deg: Optional[Bound] = None
    rms_estimation_error: Optional[Bound] = None
    final_weight_norm: Optional[Bound] = None

    def failures(self, status: str, diverged_at, metrics: dict) -> list[str]:
        """Each expectation that does not hold, as one line."""
        out = []
        if self.status is not None and status != self.status:
            out.append(f"status is {status}, expected {self.status}")
        if self.diverged_at is not None and not self.diverged_at.holds(diverged_at):
            out.append(f"diverged_at = {diverged_at}, expected {self.diverged_at.text()}")
        for name in ("rms_error_deg", "max_error_deg", "rms_aileron_deg", "rms_estimation_error", "final_weight_norm"):
            bound = getattr(self, name)
            if bound is not None and not bound.holds(metrics.get(name)):
                out.append(f"{name} = {metrics.get(name):.6g}, expected {bound.text()}")
        return out


class Scenario(Section):
    """One resolved scenario. SI units; a field in degrees says so in its name."""

    name: str = Field(pattern=r"^[A-Za-z0-9_.\-]+$")
    description: str = ""
    duration: float = Field(50.0, gt=0, description="s")
    plant_step: float = Field(1.0e-4, gt=0, description="s, fixed RK4 step")
    sample_time: float = Field(1.0e-4, gt=0, description="s, controller period")
    plant: ComponentConfig
    actuator: ComponentConfig
    command: ComponentConfig
    disturbance: ComponentConfig
    noise: ComponentConfig
    reference: ReferenceConfig = ReferenceConfig()
    controller: ComponentConfig
    output: OutputConfig = OutputConfig()
    simulation: SimulationConfig = SimulationConfig()
    delay: DelayConfig = DelayConfig()
    expect: Optional[Expectations] = None

    @model_validator(mode="after")
    def _steps(self):
        ratio = self.sample_time / self.plant_step
        if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValueError(
                f"sample_time: must be an integer multiple of plant_step ({self.plant_step:g} s), got "
                f"{self.sample_time:g} s; fix: use e.g. {max(1, round(ratio)) * self.plant_step:g}"
            )
        steps = self.duration / self.plant_step
        if abs(steps - round(steps)) > 1e-9 * steps:
            raise ValueError(
                f"duration: must be an integer multiple of plant_step ({self.plant_step:g} s), got "
                f"{self.duration:g} s; fix: use e.g. {round(steps) * self.plant_step:g}"
            )
        check_delays(self.delay, self.plant_step)
        return self

    # -- derived quantities -------------------------------------------------
    @property
    def steps_per_sample(self) -> int:
        return int(round(self.sample_time / self.plant_step))

    @property
    def n_steps(self) -> int:
        return int(round(self.duration / self.plant_step))

    @property
    def output_dir(self) -> Path:
        return Path(self.output.dir) if self.output.dir else Path("results") / self.name

    def to_dict(self) -> dict[str, Any]:
        return self.model_dump(mode="json", serialize_as_any=True)

    def to_yaml(self) -> str:
        return yaml.dump(self.to_dict(), Dumper=_DUMPER, sort_keys=False)

    def identity(self) -> str:
        """Hash of what determines the traces (not the name, output place or expectations)."""
        import hashlib
        import json

        data = self.to_dict()
        for key in ("name", "description", "expect"):
            data.pop(key, None)
        data["output"] = {"decimate": data["output"]["decimate"]}
        return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()

    def seeds(self) -> dict[str, int]:
        out = {}
        for section in ("disturbance", "noise"):
            seed = getattr(getattr(self, section), "seed", None)
            if seed is not None:
                out[f"{section}_seed"] = int(seed)
        return out


# ---------------------------------------------------------------------------
# reading files
# ---------------------------------------------------------------------------
def _read_yaml(path: Path, top: Path) -> dict:
    try:
        text = path.read_text()
    except FileNotFoundError:
        where = "" if path == top else f" (extended from {top})"
        raise ConfigError(f"{path}: no such file{where}. Fix: check the path and the file name.") from None
    except OSError as exc:
        raise ConfigError(f"{path}: cannot be read ({exc.strerror}). Fix: check the path and its permissions.") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(
            f"{path}: {where}malformed YAML ({problem}). Fix: correct the YAML syntax there "
            "(indentation, a missing ':' or an unclosed bracket or quote)."
        ) from None
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(
            f"{path}: the top level must be a mapping of keys to values, got {type(data).__name__}. "
            "Fix: write the scenario as 'key: value' lines (see README, Scenario files)."
        )
    return data


def merge(base: dict, child: dict) -> dict:
    """Deep-merge ``child`` into ``base``; a section whose ``kind`` changes is replaced whole."""
    out = copy.deepcopy(base)
    for key, value in child.items():
        old = out.get(key)
        if isinstance(old, dict) and isinstance(value, dict) and value.get("kind", old.get("kind")) == old.get("kind"):
            out[key] = merge(old, value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def read_resolved(path: Path, _top: Optional[Path] = None, _chain: tuple = ()) -> dict:
    """The raw mapping of ``path`` with its ``extends:`` chain merged in."""
    top = _top or path
    resolved = path.resolve()
    if resolved in _chain:
        names = " -> ".join(str(p) for p in (*_chain, resolved))
        raise ConfigError(f"{top}: extends: circular chain {names}. Fix: remove one of the extends lines.")
    data = _read_yaml(path, top)
    parent = data.pop("extends", None)
    if parent is None:
        return data
    if not isinstance(parent, str):
        raise ConfigError(f"{path}: extends: must be a file name, got {parent!r}. Fix: write extends: base.yaml")
    base = read_resolved(path.parent / parent, top, (*_chain, resolved))
    return merge(base, data)


def parse_override(text: str) -> tuple[list[str], Any]:
    """``"controller.gamma=0.5"`` -> (["controller", "gamma"], 0.5); the value is YAML."""
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set {text!r}: expected KEY=VALUE with a dotted key. Fix: e.g. --set controller.gamma=0.5")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        raise ConfigError(f"--set {text!r}: the value {raw!r} is not valid YAML. Fix: quote it or correct it.") from None
    return [part for part in key.strip().split(".")], value


def apply_overrides(data: dict, overrides: list[str], source: Path) -> dict:
    """Apply ``KEY=VALUE`` texts (``--set``)."""
    return apply_pairs(data, [(*parse_override(text), text) for text in overrides], source)


def apply_pairs(data: dict, pairs: list, source: Path) -> dict:
    """Apply ``(key path, value, label)`` triples; a dict value for a section merges
    into it unless its ``kind`` differs (then it replaces the section)."""
    data = copy.deepcopy(data)
    for path, value, text in pairs:
        node = data
        for i, part in enumerate(path[:-1]):
            child = node.get(part)
            if child is None:
                child = node[part] = {}
            if not isinstance(child, dict):
                where = ".".join(path[: i + 1])
                raise ConfigError(
                    f"{source}: --set {text}: {where} is {child!r}, not a section. Fix: set {where} itself."
                )
            node = child
        leaf = path[-1]
        old = node.get(leaf)
        if isinstance(old, dict) and isinstance(value, dict) and value.get("kind", old.get("kind")) == old.get("kind"):
            node[leaf] = merge(old, value)
        else:
            node[leaf] = value
    return data


# ---------------------------------------------------------------------------
# validation and messages
# ---------------------------------------------------------------------------
def _dotted(loc) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _fix(error: dict, model: Optional[type], field: str) -> str:
    kind, ctx = error["type"], error.get("ctx", {})
    if kind == "missing":
        return f"add '{field}' (see README, Scenario files)"
    if kind == "extra_forbidden":
        allowed = ", ".join(sorted(model.model_fields)) if model is not None else "see README"
        return f"remove it or correct the spelling; allowed keys here: {allowed}"
    bounds = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}
    if kind in bounds:
        limit = next(iter(ctx.values()))
        return f"use a value {bounds[kind]} {limit:g}" if isinstance(limit, (int, float)) else f"use a value {bounds[kind]} {limit}"
    if kind.startswith("float") or kind.startswith("int"):
        return "use a number" if kind.startswith("float") else "use a whole number"
    if kind in ("too_short", "too_long", "tuple_type", "list_type"):
        return "give the list with the documented number of entries (see README, Scenario files)"
    if kind == "literal_error":
        return f"use one of {ctx.get('expected', '')}"
    if kind == "string_pattern_mismatch":
        return "use letters, digits, '_', '-' or '.' only"
    if kind == "bool_parsing":
        return "use true or false"
    return "see README, Scenario files"


def _owner(model: Optional[type], loc: tuple) -> Optional[type]:
    """The section model that holds the last key of ``loc`` (through Optional[...])."""
    import typing

    for part in loc[:-1]:
        field = getattr(model, "model_fields", {}).get(part)
        if field is None:
            return model
        candidates = [field.annotation, *typing.get_args(field.annotation)]
        model = next((c for c in candidates if isinstance(c, type) and issubclass(c, BaseModel)), model)
    return model


def _messages(errors: list, source: Path, prefix: tuple, model: Optional[type]) -> list[str]:
    out = []
    for error in errors:
        loc = prefix + tuple(error["loc"])
        field = _dotted(loc)
        owner = _owner(model, error["loc"]) if error["type"] == "extra_forbidden" else model
        message = error["msg"]
        if error["type"] == "value_error":
            message = message.removeprefix("Value error, ")
            if "; fix:" in message:  # our own validators carry their fix
                text, fix = message.split("; fix:", 1)
                out.append(f"{source}: {text.strip()}. Fix: {fix.strip()}.")
                continue
        value = error.get("input")
        got = "" if error["type"] == "missing" else f", got {value!r}"
        out.append(f"{source}: {field}: {message[0].lower() + message[1:]}{got}. Fix: {_fix(error, owner, field)}.")
    return out


def validate_scenario(data: dict, source: Path) -> Scenario:
    """Validate a raw mapping; raise one :class:`ConfigError` listing every problem."""
    data = dict(data)
    problems: list[str] = []
    data.setdefault("name", source.stem)
    for field, (registry, default) in COMPONENTS.items():
        raw = data.get(field, default)
        if raw is None:
            problems.append(
                f"{source}: {field}: missing. Fix: add a '{field}:' section with a kind, one of "
                f"{', '.join(registry.names())}."
            )
            continue
        if not isinstance(raw, dict):
            problems.append(
                f"{source}: {field}: must be a section with a 'kind', got {raw!r}. Fix: e.g. "
                f"{field}: {{kind: {registry.names()[0]}}}."
            )
            data.pop(field, None)
            continue
        raw = {"kind": (default or {}).get("kind"), **raw} if default else raw
        try:
            spec = registry.get(raw.get("kind"))
        except UnknownComponentError as exc:
            problems.append(f"{source}: {field}.kind: {exc}. Fix: use one of the known kinds.")
            data.pop(field, None)
            continue
        try:
            data[field] = spec.config_model.model_validate(raw)
        except ValidationError as exc:
            problems.extend(_messages(exc.errors(), source, (field,), spec.config_model))
            data.pop(field, None)
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        # a component that failed above is absent here: do not report it twice
        failed = {field for field in COMPONENTS if not isinstance(data.get(field), ComponentConfig)}
        kept = [e for e in exc.errors() if not (e["loc"] and e["loc"][0] in failed and problems)]
        if kept:
            problems.extend(_messages(kept, source, (), Scenario))
    else:
        if not problems:
            return scenario
    raise ConfigError("\n".join(dict.fromkeys(problems)))


def load_scenario(path: str | Path, overrides: Optional[list[str]] = None) -> Scenario:
    """Read, resolve and validate a scenario file."""
    path = Path(path)
    data = read_resolved(path)
    if overrides:
        data = apply_overrides(data, list(overrides), path)
    return validate_scenario(data, path)


def scenario_from_dict(data: dict, source: str = "<scenario>") -> Scenario:
    """Validate an in-memory mapping (tests, sweeps)."""
    return validate_scenario(data, Path(source))

