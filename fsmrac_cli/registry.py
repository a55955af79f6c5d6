"""Component registries: short YAML names -> small frozen specs.

Each family (plant, actuator, command, disturbance, noise, controller) has one
:class:`Registry`. A component is one config model plus one builder, added by
one ``register`` call in the family's module. Names are looked up, never
imported, so a YAML file cannot instantiate arbitrary code.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Any, Callable, Generic, Iterator, TypeVar

from .errors import UnknownComponentError

T = TypeVar("T")


@dataclass(frozen=True)
class ComponentSpec(Generic[T]):
    """What a registry holds for one component.

    Attributes
    ----------
    name
        The ``kind`` used in YAML.
    config_model
        Pydantic model validating the component's YAML section.
    build
        Callable turning a validated config (and context) into the component.
    summary
        One line for listings and error messages.
    """

    name: str
    config_model: type
    build: Callable[..., T]
    summary: str = ""


#: every registry by family, in creation order: what ``fsmrac list`` shows
FAMILIES: dict[str, "Registry"] = {}


class Registry(Generic[T]):
    """A named family of components with "did you mean" lookups."""

    def __init__(self, family: str) -> None:
        self.family = family
        self._specs: dict[str, ComponentSpec[T]] = {}
        FAMILIES.setdefault(family, self)

    def register(self, name: str, config_model: type, build: Callable[..., T], summary: str = "") -> None:
        if name in self._specs:
            raise ValueError(f"{self.family} component {name!r} is already registered")
        self._specs[name] = ComponentSpec(name, config_model, build, summary)

    def unregister(self, name: str) -> None:
        del self._specs[name]

    def get(self, name: Any) -> ComponentSpec[T]:
        try:
            return self._specs[name]
        except (KeyError, TypeError):
            raise UnknownComponentError(self.unknown_message(name)) from None

    def unknown_message(self, name: Any) -> str:
        known = sorted(self._specs)
        close = difflib.get_close_matches(str(name), known, n=1, cutoff=0.5)
        hint = f"did you mean {close[0]!r}? " if close else ""
        return f"unknown {self.family} kind {name!r}; {hint}known kinds: {', '.join(known)}"

    def names(self) -> list[str]:
        return sorted(self._specs)

    def __contains__(self, name: object) -> bool:
        return name in self._specs

    def __iter__(self) -> Iterator[ComponentSpec[T]]:
        return iter(self._specs.values())
