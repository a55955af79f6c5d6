"""The Python API, and the library entry points the CLI calls (no science in
fsmrac_cli/cli/, no printing here).

For notebooks and scripts (``pip install 'fsmrac[xarray]'`` for the Datasets)::

    from fsmrac_cli import api
    scenario = api.load("configs/challenge.yaml", {"duration": 5.0})
    ds = api.simulate(scenario)          # xarray.Dataset of the traces and metrics
    cube = api.sweep("configs/challenge.yaml", grid={"sample_time": [1e-4, 1e-3]}, seeds=4)

Traces are SI (rad, rad/s, s) with ``units`` and ``long_name`` on every variable.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional, Sequence

from .config import Scenario
from .running.limits import wall_time_guard
from .storage import check_writable


@dataclass
class RunOutput:
    result: object
    file: Path
    plots: list[Path] = field(default_factory=list)


def run_scenario(scenario: Scenario, out_dir: Optional[Path] = None, plots: Optional[bool] = None,
                 progress: Optional[Callable[[float], None]] = None) -> RunOutput:
    """Simulate ``scenario`` and write ``<dir>/<name>.h5`` (+ PNGs). Diverged runs are
    written too, with ``status = diverged``, never as a normal result; a run that takes
    longer than ``limits.seconds`` raises :class:`~fsmrac_cli.running.limits.WallTimeExceeded`
    and writes nothing."""
    from .plotting import plot_result
    from .running import simulate
    from .storage import write_result

    directory = Path(out_dir) if out_dir is not None else scenario.output_dir
    check_writable(directory)
    result = simulate(scenario, progress=wall_time_guard(scenario.limits.seconds, 1, progress, scenario.name))
    path = write_result(result, directory / f"{scenario.name}.h5")
    pngs = plot_result(result, directory, scenario.name) if (scenario.output.plots if plots is None else plots) else []
    return RunOutput(result, path, pngs)


def _override_texts(overrides) -> list[str]:
    """``{"controller.sigma": 50}`` or ``["controller.sigma=50"]`` -> ``KEY=VALUE`` texts
    (values as JSON, which is YAML)."""
    import json

    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [f"{key}={json.dumps(value)}" for key, value in overrides.items()]
    return [str(text) for text in overrides]


def load(path, overrides=None) -> Scenario:
    """Read and validate a scenario file, ``extends:`` resolved, ``overrides`` applied
    (a mapping of dotted keys to values, or ``KEY=VALUE`` texts as for ``--set``).
    Bad input raises :class:`~fsmrac_cli.errors.ConfigError` with the CLI's message.

    >>> from fsmrac_cli import api
    >>> scenario = api.load("configs/challenge.yaml", {"duration": 5.0, "controller.sigma": 50})
    >>> scenario.duration, scenario.controller.sigma, scenario.controller.label()
    (5.0, 50.0, 'FS-MRAC (σ leakage)')
    """
    from .config import load_scenario

    return load_scenario(Path(path), _override_texts(overrides))


def to_dataset(run: dict):
    """An ``xarray.Dataset`` from a run in the form :func:`~fsmrac_cli.storage.read_result`
    returns: every recorded signal over ``time`` (units and long names as the run's
    blocks declared them), ``weights`` over ``(time, basis)`` with the basis labels
    as coordinate, each metric as a 0-d variable (so runs concatenate along a new
    dimension), and the run's attributes (status, diverged_at, ...). A run stored
    with ``output.traces: none`` gives the metrics alone."""
    import numpy as np
    import xarray as xr

    from .simulation.recorded import METRICS, SIGNALS

    signals = run.get("signals") or {}
    info = {**SIGNALS, **(run.get("signal_info") or {})}
    coords, data = {}, {}
    if "time" in signals:
        coords["time"] = ("time", signals["time"], dict(zip(("units", "long_name"), info["time"])))
    for name, values in signals.items():
        if name != "time":
            units, long_name = info.get(name, ("", name))
            data[name] = ("time", values, {"units": units, "long_name": long_name})
    if run.get("weights") is not None and "time" in signals:
        units, long_name = run.get("weights_info") or ("rad", "adaptive weights W")
        coords["basis"] = ("basis", list(run["basis"]), {"long_name": "basis function"})
        data["weights"] = (("time", "basis"), run["weights"], {"units": units, "long_name": long_name})
    for name, value in run["metrics"].items():
        units, long_name = METRICS.get(name, ("", name))
        data[name] = ((), np.asarray(value), {"units": units, "long_name": long_name})
    attrs = {k: v for k, v in run["attrs"].items() if k in (
        "name", "controller", "controller_label", "status", "diverged_at", "divergence_reason", "fsmrac_version",
        "output_dir", "disturbance_seed", "noise_seed")}
    attrs["config"] = run["config"]
    return xr.Dataset(data, coords=coords, attrs=attrs)


def simulate(scenario, overrides=None, progress: Optional[Callable[[float], None]] = None):
    """Simulate a scenario (a :class:`Scenario` or a file path) in memory — nothing
    is written — and return its ``xarray.Dataset`` (:func:`to_dataset`).

    >>> ds = api.simulate("configs/challenge.yaml", {"duration": 2.0})
    >>> ds.attrs["status"], ds.roll_angle.attrs["units"], ds.sizes["basis"], int(ds.steps)
    ('ok', 'rad', 21, 20001)
    >>> float(ds.time[-1]), ds.weights.sel(basis="cos1").dims
    (2.0, ('time',))
    """
    from . import __version__
    from .quantities import component_words
    from .running import simulate as run

    if not isinstance(scenario, Scenario):
        scenario = load(scenario, overrides)
    elif overrides:
        raise ValueError("overrides apply to a scenario file; for a Scenario use scenario.model_copy(update=...)")
    result = run(scenario, progress=wall_time_guard(scenario.limits.seconds, 1, progress, scenario.name))
    return to_dataset({
        "signals": result.signals, "signal_info": getattr(result, "signal_info", None),
        "weights": result.weights, "weights_info": getattr(result, "weights_info", None),
        "basis": list(result.basis_labels),
        "metrics": result.metrics, "config": scenario.to_yaml(),
        "attrs": {"name": scenario.name, "controller": scenario.controller.kind,
                  "controller_label": component_words(scenario.controller), "status": result.status,
                  "diverged_at": float("nan") if result.diverged_at is None else float(result.diverged_at),
                  "divergence_reason": getattr(result, "divergence_reason", ""),
                  "fsmrac_version": __version__, **scenario.seeds()},
    })


def open_run(path):
    """The ``xarray.Dataset`` of a run file written by ``fsmrac run`` or a sweep."""
    from .storage import read_result

    return to_dataset(read_result(Path(path)))


def sweep(path, grid: Optional[dict] = None, seeds=None, overrides=None, out=None, workers: Optional[int] = None,
          plots: bool = False):
    """Run a sweep (a sweep file, or a scenario file with ``grid``) like ``fsmrac
    sweep`` — resumable, one file per run under ``out`` — and return its cube, the
    ``summary.nc`` Dataset loaded into memory. ``grid`` maps dotted keys to value
    lists; ``seeds`` is a count, a list or ``"0:32"``."""
    import json

    import xarray as xr

    from .sweep import load_sweep
    from .sweep.run import run_sweep

    axes = [f"{key}=" + ",".join(json.dumps(v) for v in values) for key, values in (grid or {}).items()]
    seed_text = None if seeds is None else (json.dumps(list(seeds)) if isinstance(seeds, (list, tuple)) else str(seeds))
    spec = load_sweep(Path(path), axes, seed_text, _override_texts(overrides), Path(out) if out else None)
    run_sweep(spec, workers=workers, plots=plots)
    with xr.open_dataset(spec.out / "summary.nc") as cube:
        return cube.load()


def footprint(scenario: Scenario) -> dict:
    """What a run of ``scenario`` will hold in memory and write, estimated before it starts
    (:func:`fsmrac_cli.config.footprint`: steps, rows, columns, memory_bytes, file_bytes, ...)."""
    from .running.preflight import footprint as estimate

    return estimate(scenario)


def sweep_footprint(spec) -> tuple[float, float]:
    """``(memory_bytes of the largest run, file_bytes of all runs)`` of a sweep, before it starts.
    Each controller is designed once (the design is cached on what it depends on)."""
    from .running.preflight import footprint as estimate

    largest, written = 0.0, 0.0
    for run in spec.runs:
        f = estimate(run.scenario)
        largest, written = max(largest, f["memory_bytes"]), written + f["file_bytes"]
    return largest, written


def design_summary(scenario: Scenario) -> dict:
    """Gains and matrices of the scenario's controller, computed from the config."""
    from .analysis.design_summary import design_summary as summary

    return summary(scenario)


def analysis_report(scenario: Scenario, directory: Path, open_loop_angle_rad: Optional[float] = None,
                    open_loop_rate_rad_s: Optional[float] = None, run: Optional[Path] = None,
                    at: Sequence[float] = ()) -> dict:
    """What ``fsmrac analyze`` prints: every registered analysis the scenario's law offers what
    it needs (:mod:`fsmrac_cli.analysis.registry`): the design, the open-loop wing rock, the
    MFC's transfer functions (Bode plots written to ``directory``), the sampled and linearised
    loop stability, the L1 delay margin; with ``run`` and ``at`` the run's linearisation at those times."""
    from .analysis.report import analysis_report as report

    return report(scenario, directory, open_loop_angle_rad, open_loop_rate_rad_s, run, at)


def run_linearisation(run: Path, at: Sequence[float], samples: int = 1) -> dict:
    """The loop linearised about the state and weights of the run file ``run`` at the times ``at`` (s)
    (:mod:`fsmrac_cli.analysis.run_linearisation`; LinearisationError, a ValueError, on bad input)."""
    from .analysis.run_linearisation import linearise_run

    return linearise_run(run, at, samples)


def lyapunov_bounds(run: dict) -> dict:
    """The Lyapunov bounds (4.32), (4.33) of an FS-MRAC run read by :func:`~fsmrac_cli.storage.read_result`
    (KeyError or ValueError if the run does not carry what they need)."""
    from .analysis.bounds import lyapunov_bounds as bounds

    return bounds(run)


def _type_text(annotation) -> str:
    """``Optional[tuple[float, float]]`` -> ``"[float, float] | null"``: a type as a user writes it in YAML."""
    import typing

    origin, args = typing.get_origin(annotation), typing.get_args(annotation)
    if origin is typing.Literal:
        return " | ".join(str(a) for a in args)
    if origin is typing.Union or str(origin) == "types.UnionType" or type(annotation).__name__ == "UnionType":
        return " | ".join("null" if a is type(None) else _type_text(a) for a in args)
    if origin in (tuple, list):
        if origin is tuple and len(args) == 2 and args[1] is Ellipsis:
            return f"[{_type_text(args[0])}, ...]"
        return "[" + ", ".join(_type_text(a) for a in args) + "]"
    if isinstance(annotation, type):
        return {"str": "text", "bool": "true | false"}.get(annotation.__name__, annotation.__name__)
    return str(annotation).replace("typing.", "")


def _constraints(info) -> str:
    marks = {"gt": ">", "ge": ">=", "lt": "<", "le": "<="}
    out = []
    for item in info.metadata:
        for name, sign in marks.items():
            value = getattr(item, name, None)
            if value is not None:
                out.append(f"{sign} {value:g}" if isinstance(value, (int, float)) else f"{sign} {value}")
    return ", ".join(out)


def component_keys(model: type) -> list[dict]:
    """The YAML keys of a component (or section) model: key, type, default, units,
    constraints, description — read from the pydantic model, nothing restated."""
    from pydantic_core import PydanticUndefined

    from .quantities import field_quantity

    keys = []
    for name, info in model.model_fields.items():
        if name == "kind":
            continue
        default = None if info.default is PydanticUndefined else info.default
        if isinstance(default, tuple):
            default = list(default)
        q = field_quantity(model, name)
        description = info.description or ""
        if q.units and description.startswith(q.units):  # "s, controller period": the units have a column
            description = description[len(q.units):].lstrip(",;: ")
        keys.append({"key": name, "type": _type_text(info.annotation), "default": default,
                     "required": info.is_required(), "units": "" if q.units == "1" else q.units,
                     "constraints": _constraints(info), "description": description})
    return keys


def _families() -> dict:
    """Family name (``update_rule`` for "update rule") -> (registry, default section):
    the scenario's component sections first, then every other registry (basis
    parts, update rules, ...) in the order they were created."""
    from .config import COMPONENTS
    from .registry import FAMILIES

    out = {name: (registry, default) for name, (registry, default) in COMPONENTS.items()}
    listed = {id(registry) for registry, _ in out.values()}
    for family, registry in FAMILIES.items():
        if id(registry) not in listed:
            out[family.replace(" ", "_")] = (registry, None)
    return out


def families() -> list[str]:
    return list(_families())


def components(family: Optional[str] = None) -> dict[str, list[dict]]:
    """Every registered component, by family (``plant``, ``actuator``, ``command``,
    ``disturbance``, ``noise``, ``controller`` and the parts registries add): kind,
    title, summary, whether it is the section's default, where it came from
    (``origin``: ``fsmrac``, ``plug-in DIST VERSION`` or ``module NAME``) and its keys.

    >>> from fsmrac_cli import api
    >>> "fsmrac" in [c["kind"] for c in api.components("controller")["controller"]]
    True
    >>> fsmrac = next(c for c in api.components("controller")["controller"] if c["kind"] == "fsmrac")
    >>> gamma = next(k for k in fsmrac["keys"] if k["key"] == "gamma")
    >>> gamma["type"], gamma["default"]
    ('float', 0.2)
    """
    from .errors import ConfigError

    from .errors import short

    known = _families()
    if family is not None:
        family = family.replace(" ", "_").replace("-", "_")
    if family is not None and family not in known:
        import difflib

        close = difflib.get_close_matches(family, list(known), n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise ConfigError(f"fsmrac list {short(family)[1:-1]}: no such component family; {hint}"
                          f"Fix: use one of {', '.join(known)}.")
    out = {}
    for name, (registry, default) in known.items():
        if family is not None and name != family:
            continue
        out[name] = [{"kind": spec.name, "title": spec.config_model.model_config.get("title") or spec.name,
                      "summary": spec.summary, "default": bool(default and default.get("kind") == spec.name),
                      "origin": spec.origin,
                      "keys": component_keys(spec.config_model)}
                     for spec in sorted(registry, key=lambda s: s.name)]
    return out


def scenario_schema() -> dict:
    """JSON Schema (draft 2020-12) of a scenario file: the scenario's own keys and,
    for each component section, any of its registered models (selected by ``kind``).
    For editors: ``fsmrac schema > fsmrac.schema.json``."""
    from pydantic.json_schema import models_json_schema

    from .config import COMPONENTS, Scenario
    from . import __version__

    models = [(Scenario, "validation")] + [(spec.config_model, "validation")
                                           for registry, _ in COMPONENTS.values() for spec in registry]
    refs, top = models_json_schema(models, ref_template="#/$defs/{model}")
    defs = top["$defs"]
    schema = dict(defs.pop(Scenario.__name__))
    properties = dict(schema["properties"])
    for field, (registry, default) in COMPONENTS.items():
        choices = []
        for spec in sorted(registry, key=lambda s: s.name):
            ref = refs[(spec.config_model, "validation")]["$ref"]
            choices.append({"$ref": ref})
        properties[field] = {"anyOf": choices, "description": f"{field} section: kind is one of "
                             + ", ".join(registry.names()) + (f" (default {default['kind']})" if default else "")}
    properties["extends"] = {"type": "string", "description": "scenario file this one extends (relative path)"}
    properties["name"] = {**properties["name"], "description": "run name (default: the file name)"}
    schema["properties"] = properties
    # name defaults to the file name; a file that extends another may leave out every section
    schema["required"] = [r for r in schema.get("required", []) if r not in ("name", *COMPONENTS)]
    defs.pop("ComponentConfig", None)
    return {"$schema": "https://json-schema.org/draft/2020-12/schema",
            "$id": f"fsmrac-scenario-{__version__}.schema.json",
            **schema, "title": "fsmrac scenario file", "$defs": defs}
