"""Component registries: short YAML names -> small frozen specs.

Each family (plant, actuator, command, disturbance, noise, controller) has one
:class:`Registry`. A component is one config model plus one builder, added by
one ``register`` call in the family's module. Names are looked up, never
imported, so a YAML file cannot instantiate arbitrary code.

Installed distributions add components with the same ``register`` calls through
the entry-point group ``fsmrac.components`` (:mod:`fsmrac_cli.plugins`); every
spec records where it came from (:attr:`ComponentSpec.origin`).
"""

from __future__ import annotations

import contextlib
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
    origin
        Where it came from: :data:`PACKAGE`, ``"plug-in DIST VERSION"`` (an entry point of an
        installed distribution) or ``"module NAME"`` (registered by code outside both).
    """

    name: str
    config_model: type
    build: Callable[..., T]
    summary: str = ""
    origin: str = ""


#: origin of the package's own components
PACKAGE = "fsmrac"

#: origin of what is registered now (set while a plug-in loads)
_ORIGINS: list[str] = []


@contextlib.contextmanager
def registering_as(origin: str):
    """Components registered inside this block (except the package's own) come from ``origin``."""
    _ORIGINS.append(origin)
    try:
        yield
    finally:
        _ORIGINS.pop()


def origin_of(config_model: type) -> str:
    """The origin of a component registered now, from its config model's module."""
    module = getattr(config_model, "__module__", "") or ""
    if module == "fsmrac_cli" or module.startswith("fsmrac_cli."):
        return PACKAGE  # a package module imported while a plug-in loads is still the package
    return _ORIGINS[-1] if _ORIGINS else f"module {module}"


#: every registry by family, in creation order: what ``fsmrac list`` shows
FAMILIES: dict[str, "Registry"] = {}
#: changes of any registry so far (a kind registered or unregistered): what caches of the
#: registries' contents key on (engine.code_identity)
CHANGES = [0]


class Registry(Generic[T]):
    """A named family of components with "did you mean" lookups."""

    def __init__(self, family: str) -> None:
        self.family = family
        self._specs: dict[str, ComponentSpec[T]] = {}
        FAMILIES.setdefault(family, self)

    def register(self, name: str, config_model: type, build: Callable[..., T], summary: str = "") -> None:
        if name in self._specs:
            raise ValueError(f"{self.family} component {name!r} is already registered "
                             f"(by {self._specs[name].origin})")
        self._specs[name] = ComponentSpec(name, config_model, build, summary, origin_of(config_model))
        CHANGES[0] += 1

    def unregister(self, name: str) -> None:
        del self._specs[name]
        CHANGES[0] += 1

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
