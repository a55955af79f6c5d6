"""Components from other distributions: the entry-point group ``fsmrac.components``.

A distribution that declares, in its ``pyproject.toml``::

    [project.entry-points."fsmrac.components"]
    my_laws = "my_laws.fsmrac"          # a module: importing it registers
    # or: my_laws = "my_laws:register"  # a callable: called with no arguments

adds plants, actuators, commands, disturbances, noise models, basis parts,
update rules, nominal laws, controllers and analyses with the same
``register`` calls the package makes (docs/plugins.md). :func:`load` runs once
per process, after every component of the package is registered, before any
scenario is validated (``fsmrac_cli.components`` calls it): worker processes of a
sweep load the same plug-ins. A plug-in that fails (import error, an exception,
a name already taken) is reported by name with its error; whatever it had
registered is removed again, and the others and the command go on.
``FSMRAC_NO_PLUGINS=1`` loads none.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, field
from importlib import metadata
from types import ModuleType
from typing import Optional

from . import controllers, plant, signals  # noqa: F401  (the package's components, registered first)
from . import extra_analyses  # noqa: F401  (the analyses registry)
from .registry import FAMILIES, registering_as

GROUP = "fsmrac.components"

#: environment variable: set (to anything but "" or "0") to load no plug-in
DISABLE = "FSMRAC_NO_PLUGINS"
#: set by the process that reported broken plug-ins, so its worker processes do not repeat it
_REPORTED = "FSMRAC_PLUGINS_REPORTED"


@dataclass
class Plugin:
    """One entry point of the group: where it is from and what it registered, or its error."""

    name: str
    value: str
    distribution: str
    version: str
    components: list[tuple[str, str]] = field(default_factory=list)  # (family, kind)
    error: Optional[str] = None

    @property
    def origin(self) -> str:
        return f"plug-in {self.distribution} {self.version}"

    def problem(self) -> str:
        return (f"plug-in {self.name!r} ({self.value}, from {self.distribution} {self.version}) failed to load: "
                f"{self.error}; its components are not available. Fix: repair or uninstall {self.distribution}.")


PLUGINS: list[Plugin] = []
_DONE: list[bool] = []


def _entry_points() -> list:
    seen, out = set(), []
    for point in metadata.entry_points(group=GROUP):
        if (point.name, point.value) not in seen:
            seen.add((point.name, point.value))
            out.append(point)
    return sorted(out, key=lambda p: (p.name, p.value))


def _snapshot() -> dict:
    return {family: (registry, set(registry.names())) for family, registry in FAMILIES.items()}


def _added(before: dict) -> list[tuple[str, str]]:
    out = []
    for family, registry in FAMILIES.items():
        known = before[family][1] if family in before else set()
        out += [(family, name) for name in registry.names() if name not in known]
    return out


def _roll_back(before: dict) -> None:
    """Remove what a failed plug-in registered (and the families it created)."""
    for family, name in _added(before):
        FAMILIES[family].unregister(name)
    for family in [f for f in FAMILIES if f not in before]:
        del FAMILIES[family]


def _load_one(point) -> Plugin:
    dist = getattr(point, "dist", None)
    name = (dist.metadata["Name"] if dist is not None else None) or "an unknown distribution"
    version = (dist.version if dist is not None else None) or "?"
    plugin = Plugin(point.name, point.value, name, version)
    before = _snapshot()
    try:
        with registering_as(plugin.origin):
            target = point.load()
            if callable(target) and not isinstance(target, ModuleType):
                target()
    except (Exception, SystemExit) as exc:  # a broken plug-in never stops the others or the command
        _roll_back(before)
        text = str(exc).strip().replace("\n", " ")
        plugin.error = f"{type(exc).__name__}: {text[:300]}" if text else type(exc).__name__
    else:
        plugin.components = _added(before)
    return plugin


def load(report: bool = True) -> list[Plugin]:
    """Load every plug-in once (later calls return the same list); print one line on stderr
    for each that failed (once per process tree)."""
    if _DONE:
        return PLUGINS
    _DONE.append(True)
    if os.environ.get(DISABLE, "") not in ("", "0"):
        return PLUGINS
    try:
        points = _entry_points()
    except Exception as exc:  # a damaged installation's metadata: no plug-ins, said once
        PLUGINS.append(Plugin("*", GROUP, "the installed distributions", "?",
                              error=f"{type(exc).__name__}: {exc}"))
        points = []
    for point in points:
        PLUGINS.append(_load_one(point))
    broken = [p for p in PLUGINS if p.error]
    if report and broken and not os.environ.get(_REPORTED):
        for plugin in broken:
            print(f"fsmrac: warning: {plugin.problem()}", file=sys.stderr)
        os.environ[_REPORTED] = "1"
    return PLUGINS


def problems() -> list[str]:
    """One line per plug-in that failed to load."""
    return [p.problem() for p in load(report=False) if p.error]
