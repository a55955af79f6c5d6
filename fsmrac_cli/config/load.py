"""A scenario from a file or a mapping: read, ``extends:`` resolved, overrides applied, every
component kind looked up in its registry, the whole validated, then the checks before a run
(:func:`fsmrac_cli.running.preflight.preflight`). One :class:`ConfigError` lists every problem."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

from pydantic import ValidationError

from ..components import COMPONENTS
from ..errors import ConfigError, UnknownComponentError, short
from ..running.preflight import preflight
from ..schema import ComponentConfig
from .messages import messages
from .model import Scenario
from .overrides import apply_overrides, read_resolved


def validate_scenario(data: dict, source: Path, sections: Optional[dict] = None) -> Scenario:
    """Validate a raw mapping; raise one :class:`ConfigError` listing every problem.

    ``sections``: a memo of the component sections validated so far, by their mapping (the very
    object: a sweep's runs share the mappings of the sections no axis or seed changes), so that
    each is validated once. A section's validation reads its mapping alone, so a mapping met again
    gives the same model; the whole scenario's rules and the checks before a run are made anew."""
    data = dict(data)
    problems: list[str] = []
    data.setdefault("name", source.stem)
    for field, (registry, default) in COMPONENTS.items():
        raw = given = data.get(field, default)
        known = sections.get((field, id(given))) if sections is not None else None
        if known is not None and known[0] is given:
            data[field] = known[1]
            continue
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
            if sections is not None:  # the mapping is kept with its model, so its id stays its own
                sections[(field, id(given))] = (given, data[field])
        except ValidationError as exc:
            problems.extend(messages(exc.errors(), source, (field,), spec.config_model))
            data.pop(field, None)
    try:
        scenario = Scenario.model_validate(data)
    except ValidationError as exc:
        # a component that failed above is absent here: do not report it twice
        failed = {field for field in COMPONENTS if not isinstance(data.get(field), ComponentConfig)}
        kept = [e for e in exc.errors() if not (e["loc"] and e["loc"][0] in failed and problems)]
        if kept:
            problems.extend(messages(kept, source, (), Scenario))
    else:
        if not problems:
            problems = preflight(scenario, source)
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
