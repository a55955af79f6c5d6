"""The study's protocol (``configs/laws/study/protocol.yaml``) and the tuning rule.

Pure data and rules, no simulation: which laws, their grids, the constraints a
grid point must meet, the rule that picks a point, and the rule that extends a
grid whose choice sits on its edge.

The rule (:func:`choose`), the same for every law: a grid point is *feasible*
when (1) no tuning-seed run diverged, (2) the runs with the constraint's
measurement delay are acceptable by the margins bisection's criterion
(:mod:`fsmrac_cli.analysis.margins`: not diverged and RMS error at most
``rms_factor`` times the same seed's undelayed run), i.e. the delay margin is
at least ``delay_margin_s``, and (3) the mean RMS(uc − u) over the tuning seeds
is at most ``max_command_gap_deg``. Among the feasible points the lowest mean
RMS roll error over the tuning seeds wins (ties: the earlier grid point).

Extension (:func:`extensions`): a choice is *interior* when along every axis
with two or more values the grid holds a value on each side of it. Otherwise
the axis is extended by one value beyond the edge (the ratio of the last two
values, geometric) for every combination of the other axes, while the law's
point budget lasts; the report says which grids were extended and whether the
choice became interior.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Optional

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from ...errors import ConfigError
from ...sweep.spec import parse_seeds, value_label

ROOT = Path(__file__).resolve().parents[3]
CONFIG_DIR = ROOT / "configs" / "laws"
PROTOCOL = CONFIG_DIR / "study" / "protocol.yaml"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid")


class AxisConfig(_Strict):
    key: str
    values: list[float] = Field(min_length=1)
    index: Optional[int] = Field(None, ge=0, description="one entry of a list-valued key (e.g. Qz)")
    name: Optional[str] = None


class LawConfig(_Strict):
    label: str
    why: str = ""
    grid: list[AxisConfig] = Field(default_factory=list, max_length=2)


class DefaultGrid(_Strict):
    key: str
    factors: list[float] = Field(min_length=2)


class TuningConfig(_Strict):
    seeds: Any
    delay_seeds: int = Field(ge=1)
    budget: int = Field(ge=1)
    default_grid: DefaultGrid


class Constraints(_Strict):
    diverged_tuning_runs: int = Field(0, ge=0)
    delay_margin_s: float = Field(ge=0)
    rms_factor: float = Field(gt=1)
    max_command_gap_deg: float = Field(gt=0)


class EvaluationConfig(_Strict):
    seeds: Any
    scenarios: dict[str, tuple[str, dict]]


class QuickConfig(_Strict):
    duration: float = Field(gt=0)
    tuning_seeds: Any
    delay_seeds: int = Field(ge=1)
    evaluation_seeds: Any
    budget: int = Field(ge=1)
    scenarios: list[str]


class ProtocolConfig(_Strict):
    reference: str
    thesis: list[str]
    skip: list[str] = Field(default_factory=list)
    tuning: TuningConfig
    constraints: Constraints
    evaluation: EvaluationConfig
    quick: QuickConfig
    laws: dict[str, LawConfig] = Field(default_factory=dict)


@dataclass(frozen=True)
class Axis:
    """One tuning axis: ``key`` (dotted), ``values``; ``index`` sets one entry of a list key."""

    key: str
    values: tuple[float, ...]
    index: Optional[int] = None
    name: str = ""

    @property
    def label(self) -> str:
        return self.name or self.key.removeprefix("controller.")


@dataclass(frozen=True)
class Law:
    """A law of the study: its config file, label, tuning grid (empty: not tuned), note."""

    name: str
    path: Path
    label: str
    axes: tuple[Axis, ...] = ()
    why: str = ""
    thesis: bool = False


@dataclass(frozen=True)
class Protocol:
    reference: str
    laws: tuple[Law, ...]
    tuning_seeds: tuple[int, ...]
    delay_seeds: tuple[int, ...]
    evaluation_seeds: tuple[int, ...]
    budget: int
    constraints: Constraints
    scenarios: dict[str, tuple[str, dict]]
    duration: Optional[float] = None  # quick: every run shortened to this
    source: Path = PROTOCOL
    notes: list = field(default_factory=list)

    def law(self, name: str) -> Law:
        return next(law for law in self.laws if law.name == name)


def _config_node(path: Path, dotted: str):
    from ...config import read_resolved

    node: Any = read_resolved(path)
    for part in dotted.split("."):
        node = node.get(part) if isinstance(node, dict) else None
    return node


def _default_axes(path: Path, grid: DefaultGrid) -> tuple[Axis, ...]:
    value = _config_node(path, grid.key)
    if not isinstance(value, (int, float)) or isinstance(value, bool) or value <= 0:
        return ()
    return (Axis(grid.key, tuple(float(f"{value * f:.6g}") for f in grid.factors)),)


def load_protocol(path: Path = PROTOCOL, quick: bool = False, config_dir: Optional[Path] = None) -> Protocol:
    """Read and check the protocol; every ``configs/laws/*.yaml`` not skipped is a law."""
    config_dir = config_dir or (path.parent.parent if path.parent.name == "study" else CONFIG_DIR)
    try:
        raw = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError(f"{path}: cannot read the study protocol ({exc}). Fix: restore it from git.") from exc
    try:
        config = ProtocolConfig.model_validate(raw)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise ConfigError(f"{path}: {where}: {first['msg']} (got {first.get('input')!r}). "
                          "Fix: see the comments in the shipped protocol.yaml.") from exc
    every = {p.stem: p for p in sorted(config_dir.glob("*.yaml"))}
    files = {name: p for name, p in every.items() if name not in config.skip}
    unknown = [name for name in [config.reference, *config.thesis] if name not in files]
    unknown += [name for name in config.laws if name not in every]  # a skipped law may keep its entry
    if unknown:
        raise ConfigError(f"{path}: law {unknown[0]!r} has no scenario file {config_dir / (unknown[0] + '.yaml')}. "
                          f"Fix: add it or remove the name (laws: {', '.join(files)}).")
    laws = []
    for name, file in files.items():
        entry = config.laws.get(name)
        if entry is not None:
            axes = tuple(Axis(a.key, tuple(a.values), a.index, a.name or "") for a in entry.grid)
            laws.append(Law(name, file, entry.label, axes, entry.why, name in config.thesis))
        else:
            laws.append(Law(name, file, name.replace("_", " "), _default_axes(file, config.tuning.default_grid),
                            f"not in the protocol: default grid {config.tuning.default_grid.key} x "
                            f"{{{', '.join(value_label(f) for f in config.tuning.default_grid.factors)}}} of its own",
                            name in config.thesis))
    # the thesis's laws first, in the protocol's order, then the rest as the files sort
    laws.sort(key=lambda law: (0, config.thesis.index(law.name)) if law.thesis else (1, 0))
    seeds = parse_seeds(config.tuning.seeds, f"{path}: tuning.seeds")
    evaluation = parse_seeds(config.evaluation.seeds, f"{path}: evaluation.seeds")
    scenarios = dict(config.evaluation.scenarios)
    duration, budget, delay_seeds = None, config.tuning.budget, config.tuning.delay_seeds
    if quick:
        q = config.quick
        seeds = parse_seeds(q.tuning_seeds, f"{path}: quick.tuning_seeds")
        evaluation = parse_seeds(q.evaluation_seeds, f"{path}: quick.evaluation_seeds")
        missing = [s for s in q.scenarios if s not in scenarios]
        if missing:
            raise ConfigError(f"{path}: quick.scenarios: {missing[0]!r} is not a scenario of evaluation.scenarios. "
                              f"Fix: one of {', '.join(scenarios)}.")
        scenarios = {s: scenarios[s] for s in q.scenarios}
        duration, budget, delay_seeds = q.duration, q.budget, q.delay_seeds
        laws = [Law(law.name, law.path, law.label, tuple(_thin(a) for a in law.axes), law.why, law.thesis)
                for law in laws]
    shared = set(seeds) & set(evaluation)
    if shared:
        raise ConfigError(f"{path}: tuning.seeds and evaluation.seeds share seed {min(shared)}: tuning must not see "
                          "an evaluation run. Fix: disjoint ranges, e.g. tuning 100:116, evaluation 0:32.")
    if delay_seeds > len(seeds):
        raise ConfigError(f"{path}: tuning.delay_seeds: {delay_seeds} is more than the {len(seeds)} tuning seeds. "
                          f"Fix: at most {len(seeds)}.")
    return Protocol(config.reference, tuple(laws), seeds, seeds[:delay_seeds], evaluation, budget,
                    config.constraints, scenarios, duration, path)


def _thin(axis: Axis) -> Axis:
    """--quick: the first, middle and last value of a grid axis."""
    v = axis.values
    keep = sorted({0, len(v) // 2, len(v) - 1})
    return Axis(axis.key, tuple(v[i] for i in keep), axis.index, axis.name)


# ---------------------------------------------------------------------------
# points, the rule, extension
# ---------------------------------------------------------------------------
Point = tuple  # one value per axis, in the law's axis order


def points(axes: tuple[Axis, ...]) -> list[Point]:
    import itertools

    return [tuple(p) for p in itertools.product(*(a.values for a in axes))] if axes else [()]


def overrides(law: Law, point: Point) -> dict:
    """Dotted key -> value of a grid point (list keys rebuilt from the law's own list)."""
    out: dict = {}
    for axis, value in zip(law.axes, point):
        if axis.index is None:
            out[axis.key] = value
            continue
        base = out.get(axis.key)
        if base is None:
            base = list(_config_node(law.path, axis.key) or [])
        if axis.index >= len(base):
            raise ConfigError(f"{PROTOCOL}: laws.{law.name}.grid: index {axis.index} is outside {axis.key} "
                              f"({len(base)} entries). Fix: an index below {len(base)}.")
        base = list(base)
        base[axis.index] = value
        out[axis.key] = base
    return out


def point_text(law: Law, point: Point) -> str:
    return ", ".join(f"{a.label} = {value_label(v)}" for a, v in zip(law.axes, point)) or "its config"


@dataclass
class PointScore:
    """What the rule needs of one grid point (means over the tuning seeds)."""

    runs: int
    diverged: int
    delay_ok: bool
    rms_error_deg: float
    command_gap_deg: float
    command_rate_deg_s: float = math.nan

    def failures(self, c: Constraints) -> list[str]:
        out = []
        if self.diverged > c.diverged_tuning_runs:
            out.append(f"{self.diverged} of {self.runs} diverged")
        if not self.delay_ok:
            out.append(f"delay margin < {c.delay_margin_s * 1e3:g} ms")
        if math.isfinite(self.command_gap_deg) and self.command_gap_deg > c.max_command_gap_deg:
            out.append(f"RMS(uc − u) {self.command_gap_deg:.3g} > {c.max_command_gap_deg:g} deg")
        return out


def choose(scores: dict[Point, PointScore], c: Constraints) -> Optional[Point]:
    """The rule (module text): the feasible point of lowest mean RMS error, or None."""
    best = None
    for point, score in scores.items():
        if score.failures(c) or not math.isfinite(score.rms_error_deg):
            continue
        if best is None or score.rms_error_deg < scores[best].rms_error_deg:
            best = point
    return best


def edges(axes: tuple[Axis, ...], point: Point) -> list[tuple[int, int]]:
    """(axis index, side) of every axis on whose edge ``point`` sits: side -1 low, +1 high."""
    out = []
    for i, (axis, value) in enumerate(zip(axes, point)):
        values = sorted(axis.values)
        if len(values) < 2:
            continue
        if value == values[0]:
            out.append((i, -1))
        elif value == values[-1]:
            out.append((i, +1))
    return out


def extend(axes: tuple[Axis, ...], side_of: list[tuple[int, int]]) -> tuple[Axis, ...]:
    """The axes with one value added beyond each named edge (geometric step of the last two)."""
    axes = list(axes)
    for i, side in side_of:
        values = sorted(axes[i].values)
        if side > 0:
            ratio = values[-1] / values[-2]
            new = values[-1] * ratio
        else:
            ratio = values[1] / values[0]
            new = values[0] / ratio
        new = float(f"{new:.4g}")
        axes[i] = Axis(axes[i].key, tuple(sorted({*values, new})), axes[i].index, axes[i].name)
    return tuple(axes)


def nearest(scores: dict[Point, PointScore], c: Constraints) -> Optional[Point]:
    """With no feasible point: the one closest to feasible (fewest failed constraints, then the
    fewest diverged runs, then the smallest RMS(uc − u)): the direction to extend towards."""
    if not scores:
        return None
    return min(scores, key=lambda p: (len(scores[p].failures(c)), scores[p].diverged,
                                      scores[p].command_gap_deg if math.isfinite(scores[p].command_gap_deg)
                                      else math.inf))


def extensions(axes: tuple[Axis, ...], target: Optional[Point], run_points: int, budget: int
               ) -> Optional[tuple[Axis, ...]]:
    """The next grid if ``target`` (the choice, or with none :func:`nearest`) sits on an edge of
    an axis and the budget allows the new points, else None. Both edges of a corner at once if
    the budget allows, else the first axis's alone."""
    if target is None:
        return None
    side_of = edges(axes, target)
    for sides in (side_of, side_of[:1]):
        if not sides:
            return None
        new = extend(axes, sides)
        if len(points(new)) <= budget and len(points(new)) > run_points:
            return new
    return None
