"""Names and units of what the tool records, stores and sweeps: one place that
turns declarations into axis labels, legends, file attributes and listings.

Nothing here is a parallel list. The sources are

* record signals and metrics: :data:`~fsmrac_cli.simulation.recorded.SIGNALS` and
  :data:`~fsmrac_cli.simulation.recorded.METRICS` (name -> units, long name);
* config keys: the pydantic models — the scenario's own fields and, for a
  component section, the model its registry holds for the section's ``kind``.
  A field's units are ``json_schema_extra={"units": ...}`` when declared, else
  the unit its name ends in (``_deg``, ``_hz``), else the unit its description
  starts with (the project's "units in names or docs" rule: ``"s, controller
  period"``). A ``symbol`` there (``"ω_c"``) names it in labels.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from typing import Any, Iterable, Optional

from .components import COMPONENTS
from .config import Scenario
from .simulation.recorded import METRICS, SIGNALS

#: units a description may start with ("s, fixed RK4 step"), longest first.
_UNITS = ("rad/s^2", "rad/s", "rad", "deg/s", "deg", "Hz", "dB", "ms", "s")
#: name suffix -> units
#: (compound suffixes first: "rate_limit_deg_s" is deg/s, not s)
_SUFFIXES = {"_deg_s": "deg/s", "_ft_s": "ft/s", "_deg": "deg", "_ft": "ft", "_hz": "Hz", "_db": "dB", "_s": "s"}
#: plain-word names of Greek-letter fields
_GREEK = {"omega": "ω", "zeta": "ζ", "gamma": "γ", "sigma": "σ", "lambda": "λ", "alpha": "α", "beta": "β"}


@dataclass(frozen=True)
class Quantity:
    """A named physical quantity: ``label()`` gives ``"actuator ω_c (rad/s)"``."""

    key: str
    name: str
    units: str = ""
    description: str = ""

    def scale(self, values: Iterable[float] = ()) -> tuple[str, float]:
        """Display units and the factor from the stored (SI) values: seconds below
        0.1 s are shown in ms, below 0.1 ms in µs."""
        finite = [abs(float(v)) for v in values if isinstance(v, (int, float)) and math.isfinite(float(v))]
        if self.units == "s" and finite and 0 < max(finite) < 0.1:
            return ("ms", 1e3) if max(finite) >= 1e-4 else ("µs", 1e6)
        return self.units, 1.0

    def label(self, values: Iterable[float] = ()) -> str:
        units, _ = self.scale(values)
        return f"{self.name} ({units})" if units and units != "1" else self.name

    def text(self, value: Any, values: Iterable[float] = ()) -> str:
        """``"sample time = 1 ms"``: one value in display units."""
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            units, factor = self.scale(values or [value])
            return f"{self.name} = {float(value) * factor:g}" + (f" {units}" if units and units != "1" else "")
        return f"{self.name} = {value}"


def _units_of(name: str, info) -> str:
    extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
    if extra.get("units"):
        return str(extra["units"])
    for suffix, units in _SUFFIXES.items():
        if name.endswith(suffix):
            return units
    text = (info.description or "").strip()
    for units in _UNITS:
        if text == units or re.match(rf"^{re.escape(units)}[,;: ]", text):
            return units
    return ""


def _words(name: str, info) -> str:
    extra = info.json_schema_extra if isinstance(info.json_schema_extra, dict) else {}
    if extra.get("symbol"):
        return str(extra["symbol"])
    if info.title:
        return info.title
    for suffix in _SUFFIXES:
        if name.endswith(suffix):
            name = name[: -len(suffix)]
            break
    return _GREEK.get(name, name.replace("_", " "))


def field_quantity(model: type, name: str, section: str = "", key: Optional[str] = None) -> Quantity:
    """The quantity of field ``name`` of a pydantic ``model``."""
    info = model.model_fields[name]
    words = _words(name, info)
    return Quantity(key or name, f"{section} {words}".strip(), _units_of(name, info), info.description or "")


def _section_model(scenario, section: str):
    """The config model of a top-level section of ``scenario`` (component sections
    through their registry, by the scenario's kind)."""

    if section in COMPONENTS:
        registry = COMPONENTS[section][0]
        kind = getattr(getattr(scenario, section, None), "kind", None)
        if kind is not None and kind in registry:
            return registry.get(kind).config_model
        return None
    info = Scenario.model_fields.get(section)
    annotation = getattr(info, "annotation", None)
    import typing

    for candidate in (annotation, *typing.get_args(annotation)):
        if isinstance(candidate, type) and hasattr(candidate, "model_fields"):
            return candidate
    return None


def key_quantity(key: str, scenario=None) -> Quantity:
    """The quantity of a dotted scenario key (``"actuator.omega"``, ``"sample_time"``);
    a key the models do not declare keeps its own name."""

    parts = key.split(".")
    try:
        if len(parts) == 1:
            return field_quantity(Scenario, parts[0], key=key)
        model = _section_model(scenario, parts[0])
        if model is not None and len(parts) == 2 and parts[1] in model.model_fields:
            return field_quantity(model, parts[1], section=parts[0].replace("_", " "), key=key)
    except KeyError:
        pass
    return Quantity(key, key.replace(".", " ").replace("_", " "))


def signal_quantity(name: str) -> Quantity:
    """A record signal from :data:`~fsmrac_cli.simulation.recorded.SIGNALS`."""

    units, long_name = SIGNALS[name]
    return Quantity(name, long_name, units, long_name)


def metric_quantity(name: str) -> Quantity:
    """A run metric from the declared list (:data:`~fsmrac_cli.simulation.recorded.METRICS`)."""

    units, long_name = METRICS.get(name, ("", name.replace("_", " ")))
    return Quantity(name, long_name, units, long_name)


def component_words(config) -> str:
    """Words for a component section in legends (``"FS-MRAC (σ leakage)"``): the
    section's own ``label()``, else its model's title, else its kind."""
    label = getattr(config, "label", None)
    if callable(label):
        return label()
    return str(getattr(config, "kind", config))


def point_words(key: str, value: Any, scenario=None, values: Iterable[float] = ()) -> str:
    """One sweep-axis value in words: a component section by its label, a number
    with its quantity (``"sample time = 1 ms"``)."""

    if key in COMPONENTS and scenario is not None:
        return component_words(getattr(scenario, key))
    return key_quantity(key, scenario).text(value, values)
