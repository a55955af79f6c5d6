"""Base of every typed config model: frozen, unknown keys rejected, numbers strict.

Numbers are strict in every section: ``true``, ``false`` and quoted text are not
numbers, NaN is never a value and neither is an infinity, and a whole number
must fit in 64 bits. A component may add checks that need the whole scenario
(:meth:`ComponentConfig.preflight`) and declare what it tabulates before the
run (:meth:`ComponentConfig.table_samples`, for the memory estimate).
"""

from __future__ import annotations

import math
import types
import typing
from typing import Any, Literal, Union

from pydantic import BaseModel, ConfigDict, field_validator
from pydantic_core import PydanticCustomError

#: Whole numbers must fit in a signed 64-bit integer (numba, HDF5 attributes).
INT_LIMIT = 2**63

_OTHER = object()  # "not this type", but not a number problem either


#: an annotation's (origin, args), kept: every numeric field of every section asks at each validation
_PARTS: dict = {}


def _parts(annotation: Any) -> tuple:
    try:
        return _PARTS[annotation]
    except KeyError:
        return _PARTS.setdefault(annotation, (typing.get_origin(annotation), typing.get_args(annotation)))
    except TypeError:  # an unhashable annotation (metadata without a hash)
        return typing.get_origin(annotation), typing.get_args(annotation)


def _number_problem(value: Any, annotation: Any):
    """None if ``value`` may go on to pydantic for ``annotation``; a text if it is a
    non-number given for a number; ``_OTHER`` if it does not fit for another reason."""
    if annotation is float or annotation is int:  # most fields: asked first
        return _plain_number_problem(value, annotation)
    origin, args = _parts(annotation)
    if origin is typing.Annotated:
        return _number_problem(value, args[0])
    if annotation is type(None):
        return None if value is None else _OTHER
    if origin is Literal:
        return None if value in args else _OTHER
    if origin in (Union, types.UnionType):
        problems = [_number_problem(value, a) for a in args]
        if any(p is None for p in problems):
            return None
        return next((p for p in problems if isinstance(p, str)), _OTHER)
    if origin is tuple and isinstance(value, (list, tuple)):
        items = [args[0]] * len(value) if len(args) == 2 and args[1] is Ellipsis else args
        for item, item_type in zip(value, items):
            problem = _number_problem(item, item_type)
            if isinstance(problem, str):
                return problem
        return None
    return None


def _plain_number_problem(value: Any, annotation: type):
    """:func:`_number_problem` for ``float`` or ``int`` itself."""
    if isinstance(value, bool):
        return "not true or false"
    if isinstance(value, (str, bytes)):
        return "not text"
    if annotation is int and isinstance(value, (int, float)) and math.isfinite(value) and abs(value) >= INT_LIMIT:
        return "a whole number within ±2**63"
    return None


class Section(BaseModel):
    """A frozen YAML section; unknown keys are errors, not silently ignored."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    @field_validator("*", mode="before")
    @classmethod
    def _strict_numbers(cls, value, info):
        field = cls.model_fields.get(info.field_name)
        problem = _number_problem(value, field.annotation) if field is not None else None
        if isinstance(problem, str):
            if problem.startswith("a whole"):
                raise PydanticCustomError("int_range", "input should be {problem}", {"problem": problem})
            raise PydanticCustomError("number_strict", "input should be a number, {problem}", {"problem": problem})
        return value


class ComponentConfig(Section):
    """A section selected by ``kind`` from a family registry."""

    kind: str

    def preflight(self, scenario) -> list[str]:
        """Problems only the whole scenario shows (e.g. a frequency against the sample
        time), each ``"field: what is wrong; fix: what to do"``, field relative to the section."""
        return []

    def table_samples(self, duration: float) -> float:
        """Float64 samples this component tabulates before a run of ``duration`` s
        (the memory estimate counts three copies: draw, filter, scale)."""
        return 0.0

    table_fields: typing.ClassVar[tuple[str, ...]] = ()  # the fields that set table_samples
    #: groups of keys a section gives one of (e.g. ``preset`` or ``wing_rock``): an override
    #: (``--set``, a sweep axis) that sets one removes the others the file gave
    alternatives: typing.ClassVar[tuple[tuple[str, ...], ...]] = ()

    def label(self) -> str:
        """Words for legends and listings: the model's ``title`` (``model_config``), else the kind."""
        return self.model_config.get("title") or self.kind


def deg(value_deg: float) -> float:
    """Degrees -> radians (degrees exist only at the edges: YAML, plots, reports)."""
    return value_deg * math.pi / 180.0


__all__ = ["INT_LIMIT", "Section", "ComponentConfig", "deg"]
