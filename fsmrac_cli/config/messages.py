"""Validation errors as messages: each names the file, the field path, the value and the fix."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

from pydantic import BaseModel

from ..errors import MAX_SHOWN, short


def _dotted(loc) -> str:
    out = ""
    for part in loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _fix(error: dict, model: Optional[type], field: str) -> str:
    kind, ctx = error["type"], error.get("ctx", {})
    if kind == "missing":
        return f"add '{field}' (see docs/scenarios.md)"
    if kind == "extra_forbidden":
        allowed = ", ".join(sorted(model.model_fields)) if model is not None else "see docs/scenarios.md"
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
        return "give the list with the documented number of entries (see docs/scenarios.md)"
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
    return "see docs/scenarios.md"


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


def messages(errors: list, source: Path, prefix: tuple, model: Optional[type]) -> list[str]:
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
