"""Scenario files: typed, frozen, validated once at load time.

``load_scenario(path, overrides)`` reads YAML, resolves ``extends:`` chains
(paths relative to the including file; a component section whose ``kind``
changes replaces the inherited one instead of merging), applies ``--set``
overrides (values parsed as YAML), looks every component ``kind`` up in its
registry and validates the whole. Every failure is a :class:`ConfigError` whose
text names the file, the field path, the value and the fix.
"""

from __future__ import annotations

import codecs
import copy
import functools
import errno
import math
import os
import re
import reprlib
import stat
from pathlib import Path
from typing import Any, Literal, Optional

import yaml
from pydantic import BaseModel, Field, ValidationError, field_validator, model_validator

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

    omega: float = Field(0.4, gt=0, description="rad/s, natural frequency", json_schema_extra={"symbol": "ω_r"})
    zeta: float = Field(0.707, gt=0, description="damping ratio", json_schema_extra={"units": "1", "symbol": "ζ_r"})
    initial: Literal["rest", "plant"] = Field(
        "rest", description="where the reference model starts: at rest, or at the plant's initial state "
                            "(the published codes' choice)")


class OutputConfig(Section):
    """Where and what to write. ``dir`` defaults to ``results/<name>``."""

    dir: Optional[str] = None
    plots: bool = True
    decimate: int = Field(10, ge=1, description="store every k-th plant step; metrics use every step")
    traces: Literal["all", "none"] = Field("all", description="none: store metrics and status only")

    @field_validator("dir")
    @classmethod
    def _path(cls, value):
        if value is None:
            return value
        if "\0" in value or not value.strip():
            raise ValueError("output.dir: must be a directory name (no NUL byte, not empty); fix: e.g. results/try")
        if len(value.encode()) > 1024 or any(len(part.encode()) > 255 for part in value.split("/")):
            raise ValueError(f"output.dir: {short(value)} is longer than the file system allows (1024 bytes, "
                             "255 per name); fix: use a shorter directory name")
        return value


class LimitsConfig(Section):
    """Resource guards checked before a run starts (README, Bad input). They bound
    what a run may allocate, not what it computes: raise them with ``--set``."""

    memory_mb: float = Field(2048.0, gt=0, description="MiB a run may hold: traces kept plus tabulated signals")
    steps: int = Field(10**9, ge=1, description="plant steps of one run")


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

    name: str = Field(pattern=r"^[A-Za-z0-9_.\-]+$", max_length=100)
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
    limits: LimitsConfig = LimitsConfig()

    @model_validator(mode="after")
    def _steps(self):
        """Step relations, in float arithmetic that cannot overflow."""
        h = self.plant_step
        steps = self.duration / h
        if not steps <= self.limits.steps:
            raise ValueError(
                f"duration: {self.duration:g} s at plant_step {h:g} s is {steps:.3g} plant steps, more than "
                f"limits.steps ({self.limits.steps:g}); fix: shorten duration, raise plant_step, or raise the limit "
                f"with --set limits.steps=N"
            )
        if steps < 1.0 - 1e-9:
            raise ValueError(
                f"duration: {self.duration:g} s is shorter than one plant_step ({h:g} s); fix: use e.g. {h:g} or more"
            )
        if abs(steps - round(steps)) > 1e-9 * steps:
            raise ValueError(
                f"duration: must be an integer multiple of plant_step ({h:g} s), got "
                f"{self.duration:g} s; fix: use e.g. {max(1, round(steps)) * h:g}"
            )
        ratio = self.sample_time / h
        if ratio > steps * (1.0 + 1e-9):
            raise ValueError(
                f"sample_time: {self.sample_time:g} s is longer than the run ({self.duration:g} s): the controller "
                f"would act once; fix: use a sample_time of at most duration, e.g. {h:g}"
            )
        if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-9 * ratio:
            raise ValueError(
                f"sample_time: must be an integer multiple of plant_step ({h:g} s), got "
                f"{self.sample_time:g} s; fix: use e.g. {max(1, round(ratio)) * h:g}"
            )
        nyquist = math.pi / self.sample_time
        omega, zeta = self.reference.omega, self.reference.zeta
        fastest = omega * (zeta + math.sqrt(zeta * zeta - 1.0) if zeta > 1.0 else 1.0)  # rad/s, poles of (2.10)
        if not (omega >= 1e-6 and fastest < nyquist):
            raise ValueError(
                f"reference.omega, reference.zeta: the reference poles ({omega:g} rad/s, damping {zeta:g}; fastest "
                f"{fastest:.4g} rad/s) must lie in [1e-06, pi / sample_time = {nyquist:.4g}) rad/s for a sampled "
                "reference model to mean something; fix: use e.g. omega 0.4, zeta 0.707"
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
        for key in ("name", "description", "expect", "limits"):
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
# reading files safely
# ---------------------------------------------------------------------------
#: Limits on what is read (README, Bad input). Scenario files are small: these
#: are far above any real one and far below what would hurt the machine.
MAX_FILE_BYTES = 1 << 20          # one file
MAX_DEPTH = 32                    # nesting of mappings and lists
MAX_VALUES = 100_000              # values in a document, aliases expanded
MAX_EXTENDS = 16                  # files in one extends: chain
MAX_SHOWN = 80                    # characters of a value quoted in a message

_SHORT = reprlib.Repr()
_SHORT.maxlevel, _SHORT.maxdict, _SHORT.maxlist, _SHORT.maxtuple = 3, 6, 6, 6
_SHORT.maxstring, _SHORT.maxother, _SHORT.maxlong = MAX_SHOWN, MAX_SHOWN, MAX_SHOWN


def short(value: Any) -> str:
    """``repr(value)`` cut to about :data:`MAX_SHOWN` characters (bounded work for any value)."""
    text = _SHORT.repr(value)
    return text if len(text) <= 2 * MAX_SHOWN else text[: 2 * MAX_SHOWN] + "..."


_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


class _Loader(_BaseLoader):
    """Safe loader that rejects duplicate keys and reads ``1e-4`` as a number (YAML 1.2)."""

    def construct_mapping(self, node, deep=False):
        seen: dict = {}
        for key_node, _ in node.value:
            if isinstance(key_node, yaml.ScalarNode) and key_node.tag != "tag:yaml.org,2002:merge":
                ident = (key_node.tag, key_node.value)
                if ident in seen:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"duplicate key {short(key_node.value)} (first at line {seen[ident].line + 1})",
                        key_node.start_mark)
                seen[ident] = key_node.start_mark
        return super().construct_mapping(node, deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*(?:\.[0-9_]*)?|\.[0-9_]+)[eE][-+]?[0-9]+$"),
    list("-+.0123456789"),
)


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    if isinstance(node, yaml.SequenceNode):
        return list(node.value)
    return []


def _check_expansion(root, where: str) -> None:
    """Bound depth and size with aliases expanded (billion laughs), and reject cycles."""
    size: dict[int, int] = {}
    height: dict[int, int] = {}
    on_path: set[int] = set()
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if done:
            on_path.discard(key)
            kids = _children(node)
            size[key] = 1 + sum(size[id(k)] for k in kids)
            height[key] = 1 + max((height[id(k)] for k in kids), default=0)
            if size[key] > MAX_VALUES:
                raise ConfigError(
                    f"{where}: line {node.start_mark.line + 1}: more than {MAX_VALUES} values once aliases are "
                    "expanded (a YAML alias bomb, or a huge list). Fix: a scenario has a few dozen values; remove "
                    "the aliases or the long list.")
            if height[key] > MAX_DEPTH:
                raise ConfigError(
                    f"{where}: line {node.start_mark.line + 1}: nested deeper than {MAX_DEPTH} levels "
                    "(aliases expanded). Fix: flatten the structure; scenario files nest 3 levels.")
            continue
        if key in size:
            continue
        if key in on_path:
            raise ConfigError(f"{where}: line {node.start_mark.line + 1}: an alias refers to itself (a recursive "
                              "structure). Fix: remove the alias.")
        on_path.add(key)
        stack.append((node, True))
        stack.extend((k, False) for k in _children(node) if id(k) not in size)


def parse_yaml(text: str, where: str) -> Any:
    """YAML text -> Python data, with bounded depth and alias expansion and no duplicate keys."""
    try:
        depth = 0
        for event in yaml.parse(text, Loader=_BaseLoader):
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_DEPTH:
                    raise ConfigError(
                        f"{where}: line {event.start_mark.line + 1}: nested deeper than {MAX_DEPTH} levels. "
                        "Fix: flatten the structure; scenario files nest 3 levels.")
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
        loader = _Loader(text)
        try:
            node = loader.get_single_node()
            if node is None:
                return None
            _check_expansion(node, where)
            return loader.construct_document(node)
        finally:
            loader.dispose()
    except ConfigError:
        raise
    except (ValueError, OverflowError) as exc:  # e.g. a whole number of more than 4300 digits
        raise ConfigError(f"{where}: a value cannot be read ({short(str(exc))[1:-1]}). Fix: write a number that "
                          "fits in 64 bits (e.g. 1e300 for a large float).") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        if mark is None and getattr(exc, "position", None) is not None:  # a reader error
            line = text.count("\n", 0, exc.position) + 1
            column = exc.position - (text.rfind("\n", 0, exc.position) + 1) + 1
            where_text = f"line {line}, column {column}: "
        else:
            where_text = f"line {mark.line + 1}, column {mark.column + 1}: " if mark else ""
        problem = getattr(exc, "problem", None) or str(exc)
        character = getattr(exc, "character", None)
        if character is not None and getattr(exc, "position", None) is not None:
            code = character if isinstance(character, int) else ord(character[:1] or "\0")
            problem = f"character {code:#x} is not allowed in YAML"
        if "nesting depth" in problem and mark is not None:  # libyaml's own limit, reached while scanning
            raise ConfigError(f"{where}: line {mark.line + 1}: nested deeper than {MAX_DEPTH} levels. "
                              "Fix: flatten the structure; scenario files nest 3 levels.") from None
        if "tag" in problem and "constructor" in problem:
            problem += "; tags (!!python/..., !custom) are not accepted"
        raise ConfigError(
            f"{where}: {where_text}malformed YAML ({problem if len(problem) <= 3 * MAX_SHOWN else problem[:3 * MAX_SHOWN] + '...'}). "
            "Fix: correct the YAML syntax there (indentation, a missing ':', an unclosed bracket or quote, "
            "a duplicate key)."
        ) from None


def _kind_of(mode: int) -> str:
    for test, name in ((stat.S_ISDIR, "a directory"), (stat.S_ISFIFO, "a named pipe (FIFO)"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket")):
        if test(mode):
            return name
    return "not a regular file"


def read_text(path: Path, top: Optional[Path] = None) -> str:
    """The UTF-8 text of a regular file of at most :data:`MAX_FILE_BYTES`; every failure a ConfigError."""
    top = top or path
    shown = short(str(path))[1:-1]
    extended = "" if path == top else f" (extended from {top})"
    try:
        info = os.stat(path)
    except FileNotFoundError:
        dangling = os.path.islink(path)
        raise ConfigError(f"{shown}: {'a symbolic link to a missing file' if dangling else 'no such file'}{extended}. "
                          "Fix: check the path and the file name.") from None
    except (OSError, ValueError) as exc:
        reason = {errno.ELOOP: "a loop of symbolic links", errno.ENAMETOOLONG: "the name is too long",
                  errno.ENOTDIR: "a part of the path is not a directory"}.get(getattr(exc, "errno", None))
        reason = reason or ("the name contains a NUL byte" if isinstance(exc, ValueError) else exc.strerror)
        raise ConfigError(f"{shown}: cannot be read ({reason}){extended}. Fix: check the path.") from None
    if not stat.S_ISREG(info.st_mode):
        raise ConfigError(f"{shown}: is {_kind_of(info.st_mode)}, not a regular file{extended}. "
                          "Fix: pass a scenario YAML file.")
    if info.st_size > MAX_FILE_BYTES:
        raise ConfigError(f"{shown}: is {info.st_size} bytes, more than the {MAX_FILE_BYTES} bytes a scenario file "
                          f"may have{extended}. Fix: pass a scenario YAML file (they are a few hundred bytes).")
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ConfigError(f"{shown}: cannot be read ({exc.strerror}){extended}. "
                          "Fix: check the path and its permissions.") from None
    if len(data) > MAX_FILE_BYTES:
        raise ConfigError(f"{shown}: is more than {MAX_FILE_BYTES} bytes{extended}. Fix: pass a scenario YAML file.")
    return decode(data, shown + extended)


def decode(data: bytes, where: str) -> str:
    """UTF-8 bytes -> text; UTF-16/32 and Latin-1 get a message that says so."""
    fix = "Fix: save the file as UTF-8 (e.g. iconv -f {0} -t UTF-8 FILE > NEW)."
    for bom, name in ((codecs.BOM_UTF32_LE, "UTF-32"), (codecs.BOM_UTF32_BE, "UTF-32"),
                      (codecs.BOM_UTF16_LE, "UTF-16"), (codecs.BOM_UTF16_BE, "UTF-16")):
        if data.startswith(bom):
            raise ConfigError(f"{where}: is {name} encoded, not UTF-8. " + fix.format(name))
    if data.startswith(codecs.BOM_UTF8):
        data = data[len(codecs.BOM_UTF8):]
    nul = data.find(b"\x00")
    if nul >= 0:
        wide = data[:64].count(b"\x00") * 4 >= min(len(data), 64)
        line = data.count(b"\n", 0, nul) + 1
        raise ConfigError(f"{where}: " + ("looks UTF-16 or UTF-32 encoded (NUL bytes), not UTF-8. " + fix.format("UTF-16")
                                          if wide else f"line {line}: contains a NUL byte. Fix: remove it; a scenario "
                                          "file is text."))
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        column = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ConfigError(
            f"{where}: line {line}, column {column}: byte {data[exc.start]:#04x} is not UTF-8 (the file looks "
            "Latin-1 or Windows-1252 encoded). " + fix.format("LATIN1")) from None


def _read_yaml(path: Path, top: Path) -> dict:
    text = read_text(path, top)
    where = short(str(path))[1:-1] + ("" if path == top else f" (extended from {top})")
    data = parse_yaml(text, where)
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ConfigError(
            f"{where}: the top level must be a mapping of keys to values, got {type(data).__name__}. "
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
    """The raw mapping of ``path`` with its ``extends:`` chain merged in (at most
    :data:`MAX_EXTENDS` files)."""
    top = _top or path
    try:
        resolved = path.resolve()
    except (OSError, RuntimeError, ValueError):  # symlink loops, NUL bytes: read_text says which
        resolved = path
    if resolved in _chain:
        names = " -> ".join(str(p) for p in (*_chain, resolved))
        raise ConfigError(f"{top}: extends: circular chain {short(names)[1:-1]}. Fix: remove one of the extends lines.")
    if len(_chain) >= MAX_EXTENDS:
        raise ConfigError(f"{top}: extends: the chain is longer than {MAX_EXTENDS} files ({_chain[0]} -> "
                          f"{_chain[1] if len(_chain) > 1 else ''} -> ... -> {path}). Fix: flatten the chain.")
    data = _read_yaml(path, top)
    parent = data.pop("extends", None)
    if parent is None:
        return data
    if not isinstance(parent, str) or not parent or "\0" in parent or len(parent) > 1024:
        raise ConfigError(f"{path}: extends: must be a file name, got {short(parent)}. Fix: write extends: base.yaml")
    base = read_resolved(path.parent / parent, top, (*_chain, resolved))
    return merge(base, data)


def parse_override(text: str) -> tuple[list[str], Any]:
    """``"controller.gamma=0.5"`` -> (["controller", "gamma"], 0.5); the value is YAML."""
    key, sep, raw = text.partition("=")
    if not sep or not key.strip():
        raise ConfigError(f"--set {short(text)}: expected KEY=VALUE with a dotted key. Fix: e.g. --set controller.gamma=0.5")
    parts = [part.strip() for part in key.strip().split(".")]
    if not all(parts):
        raise ConfigError(f"--set {short(text)}: the key has an empty part. Fix: e.g. --set controller.gamma=0.5")
    value = parse_yaml(raw, f"--set {short(text)}") if raw.strip() else None
    return parts, value


def apply_overrides(data: dict, overrides: list[str], source: Path) -> dict:
    """Apply ``KEY=VALUE`` texts (``--set``)."""
    pairs = []
    for text in overrides:
        try:
            pairs.append((*parse_override(text), text))
        except ConfigError as exc:
            raise ConfigError(f"{source}: {exc}") from None
    return apply_pairs(data, pairs, source)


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
                    f"{source}: --set {short(text)[1:-1]}: {where} is {short(child)}, not a section. "
                    f"Fix: set {where} itself."
                )
            node = child
        leaf = path[-1]
        old = node.get(leaf)
        if isinstance(old, dict) and isinstance(value, dict) and value.get("kind", old.get("kind")) == old.get("kind"):
            node[leaf] = merge(old, value)
        else:
            node[leaf] = copy.deepcopy(value)  # never alias the caller's value (sweep axes reuse it)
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
    if kind == "int_range":
        return "use a whole number below 2**63 (9.2e18)"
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
    if kind == "number_strict":
        return "write a number (e.g. 0.5 or 1e-4), without quotes"
    if kind == "finite_number":
        return "use a finite number (NaN and infinities are not values of any field)"
    if kind in ("string_too_long", "string_type"):
        return "use a short name of letters, digits, '_', '-' or '.'" if field == "name" else "use a short text"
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
        field = field if len(field) <= 2 * MAX_SHOWN else field[: 2 * MAX_SHOWN] + "..."
        owner = _owner(model, error["loc"]) if error["type"] == "extra_forbidden" else model
        message = error["msg"]
        if error["type"] == "value_error":
            message = message.removeprefix("Value error, ")
            if "; fix:" in message:  # our own validators carry their fix
                text, fix = message.split("; fix:", 1)
                out.append(f"{source}: {text.strip()}. Fix: {fix.strip()}.")
                continue
        value = error.get("input")
        shown = str(value).lower() if isinstance(value, bool) else short(value)
        got = "" if error["type"] == "missing" else f", got {shown}"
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
                f"{source}: {field}: must be a section with a 'kind', got {short(raw)}. Fix: e.g. "
                f"{field}: {{kind: {registry.names()[0]}}}."
            )
            data.pop(field, None)
            continue
        raw = {"kind": (default or {}).get("kind"), **raw} if default else raw
        kind = raw.get("kind")
        if not isinstance(kind, str) or len(kind) > 64:
            problems.append(f"{source}: {field}.kind: must be the name of a {field} kind, got {short(kind)}. "
                            f"Fix: use one of {', '.join(registry.names())}.")
            data.pop(field, None)
            continue
        try:
            spec = registry.get(kind)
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
            problems = preflight(scenario, source)
            if not problems:
                return scenario
    raise ConfigError("\n".join(dict.fromkeys(problems)))


# ---------------------------------------------------------------------------
# checks before a run: design, cross-section relations, resources
# ---------------------------------------------------------------------------
def _build_law(scenario: Scenario):
    """The controller law of ``scenario`` (design only: nothing tabulated, nothing drawn).
    Cached on what it depends on: a sweep over seeds designs each controller once."""
    return _design(scenario.controller, scenario.actuator, scenario.reference, scenario.sample_time,
                   scenario.plant_step)


@functools.lru_cache(maxsize=256)
def _design(controller, actuator_config, reference, sample_time: float, plant_step: float):
    from .controllers import DesignContext

    actuator = ACTUATORS.get(actuator_config.kind).build(actuator_config)
    context = DesignContext(actuator, reference.omega, reference.zeta, sample_time, plant_step)
    return CONTROLLERS.get(controller.kind).build(controller, context)


def _finite(value) -> bool:
    import numpy as np

    if value is None:  # an absent part (e.g. a law without a nominal part)
        return True
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return True  # not numeric (labels, kinds)
    return bool(np.all(np.isfinite(array)))


def footprint(scenario: Scenario, law=None) -> dict:
    """What a run will hold and store, estimated before it starts.

    ``rows x columns`` float64 traces (kept in memory, then written), plus every
    table a component draws before the run (three copies: draw, filter, scale).
    """
    from .simulation.result import SIGNALS

    law = law if law is not None else _build_law(scenario)
    steps = scenario.duration / scenario.plant_step
    traces = getattr(scenario.output, "traces", "all") != "none"  # none: metrics and status only
    rows = math.floor(steps / scenario.output.decimate) + 1 if traces else 1
    columns = len(SIGNALS) + max(law.n_basis, 1)
    tables = {field: getattr(scenario, field).table_samples(scenario.duration) for field in COMPONENTS}
    table_bytes = 3 * 8 * sum(tables.values())
    trace_bytes = 8 * rows * columns
    return {"steps": steps, "rows": rows, "columns": columns, "trace_bytes": trace_bytes,
            "table_bytes": table_bytes, "tables": tables, "memory_bytes": trace_bytes + table_bytes,
            "file_bytes": 8 * rows * (len(SIGNALS) + law.n_basis) if traces else 0}


def size_text(n_bytes: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{n_bytes:.0f} B"


def preflight(scenario: Scenario, source: Path) -> list[str]:
    """Every check that can be made before simulating, beyond each field's own range:
    the controller design succeeds and is finite, each component's checks against
    the whole scenario, and the memory the run will need."""
    problems = []
    for field in COMPONENTS:
        for text in getattr(scenario, field).preflight(scenario):
            what, _, fix = text.partition("; fix:")
            problems.append(f"{source}: {field}.{what.strip()}. Fix: {fix.strip() or 'see README'}.")
    if problems:
        return problems
    import warnings

    import numpy as np

    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            law = _build_law(scenario)
    except (ValueError, ArithmeticError, ImportError) as exc:  # LinAlgError is a ValueError
        message = str(exc) if len(str(exc)) <= 2 * MAX_SHOWN else str(exc)[: 2 * MAX_SHOWN] + "..."
        return [f"{source}: controller, reference, actuator: the controller design fails for these values "
                f"({type(exc).__name__}: {message}). Fix: check those sections (see README, Scenario files)."]
    bad = sorted(name for name, value in vars(law).items() if name != "report" and not _finite(value))
    if bad:
        return [f"{source}: controller, reference, actuator: the controller design gives non-finite "
                f"{', '.join(bad)} for these values. Fix: check those sections (extreme values overflow)."]
    estimate = footprint(scenario, law)
    limit = scenario.limits.memory_mb * 2**20
    if estimate["memory_bytes"] > limit:
        table_field = max(estimate["tables"], key=estimate["tables"].get)
        if estimate["table_bytes"] > estimate["trace_bytes"]:
            fields = ", ".join(f"{table_field}.{f}" for f in getattr(scenario, table_field).table_fields) or table_field
            what = f"its {table_field} table of {estimate['tables'][table_field]:.3g} samples"
            fix = f"coarsen or shorten it ({fields})"
        else:
            fields = "duration, plant_step, output.decimate"
            what = f"{estimate['rows']:.3g} rows x {estimate['columns']} columns of traces"
            need = math.ceil(scenario.output.decimate * estimate["trace_bytes"] / (0.5 * limit))
            fix = f"keep fewer rows (output.decimate: {need} or more), or shorten duration"
        problems.append(
            f"{source}: {fields}: the run would hold about {size_text(estimate['memory_bytes'])} ({what}), more "
            f"than limits.memory_mb ({scenario.limits.memory_mb:g} MiB). Fix: {fix}, or raise the limit with "
            f"--set limits.memory_mb=N.")
    return problems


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

