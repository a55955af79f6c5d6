"""Library entry points the CLI calls: no science in cli.py, no printing here."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

from .config import Scenario
from .storage import check_writable


@dataclass
class RunOutput:
    result: object
    file: Path
    plots: list[Path] = field(default_factory=list)


def run_scenario(scenario: Scenario, out_dir: Optional[Path] = None, plots: Optional[bool] = None,
                 progress: Optional[Callable[[float], None]] = None) -> RunOutput:
    """Simulate ``scenario`` and write ``<dir>/<name>.h5`` (+ PNGs). Diverged runs are
    written too, with ``status = diverged``, never as a normal result."""
    from .simulation import simulate

    directory = Path(out_dir) if out_dir is not None else scenario.output_dir
    check_writable(directory)
    result = simulate(scenario, progress=progress)
    path = result.save(directory / f"{scenario.name}.h5")
    pngs = result.plot(directory, scenario.name) if (scenario.output.plots if plots is None else plots) else []
    return RunOutput(result, path, pngs)


def design_summary(scenario: Scenario) -> dict:
    """Gains and matrices of the scenario's controller, computed from the config."""
    from .simulation import prepare

    prepared = prepare(scenario)
    law = prepared.law
    summary = {"controller": law.kind, **law.report}
    if law.adaptive:
        summary.update(
            basis=list(law.basis_labels),
            sample_time=scenario.sample_time,
            discrete_leak_factor=law.leak_a,
            discrete_gain=law.leak_c,
        )
    return summary


# ---------------------------------------------------------------------------
# Discoverable components and the scenario schema (fsmrac list, fsmrac schema)
# ---------------------------------------------------------------------------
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


def families() -> list[str]:
    from .config import COMPONENTS

    return list(COMPONENTS)


def components(family: Optional[str] = None) -> dict[str, list[dict]]:
    """Every registered component, by family (``plant``, ``actuator``, ``command``,
    ``disturbance``, ``noise``, ``controller``): kind, title, summary, default and keys.

    >>> from fsmrac_cli import api
    >>> [c["kind"] for c in api.components("controller")["controller"]]
    ['fsmrac', 'mfc', 'mrac']
    >>> gamma = next(k for k in api.components("controller")["controller"][0]["keys"] if k["key"] == "gamma")
    >>> gamma["type"], gamma["default"]
    ('float', 0.2)
    """
    from .config import COMPONENTS
    from .errors import ConfigError

    if family is not None and family not in COMPONENTS:
        import difflib

        close = difflib.get_close_matches(family, list(COMPONENTS), n=1)
        hint = f"did you mean {close[0]!r}? " if close else ""
        raise ConfigError(f"fsmrac list {family}: no such component family; {hint}"
                          f"Fix: use one of {', '.join(COMPONENTS)}.")
    out = {}
    for name, (registry, default) in COMPONENTS.items():
        if family is not None and name != family:
            continue
        out[name] = [{"kind": spec.name, "title": spec.config_model.model_config.get("title") or spec.name,
                      "summary": spec.summary, "default": bool(default and default.get("kind") == spec.name),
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
