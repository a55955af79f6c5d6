"""Base of every typed config model: frozen, unknown keys rejected."""

from __future__ import annotations

import math

from pydantic import BaseModel, ConfigDict


class Section(BaseModel):
    """A frozen YAML section; unknown keys are errors, not silently ignored."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class ComponentConfig(Section):
    """A section selected by ``kind`` from a family registry."""

    kind: str


def deg(value_deg: float) -> float:
    """Degrees -> radians (degrees exist only at the edges: YAML, plots, reports)."""
    return value_deg * math.pi / 180.0
