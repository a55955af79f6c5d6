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

    def label(self) -> str:
        """Words for legends and listings: the model's ``title`` (``model_config``), else the kind."""
        return self.model_config.get("title") or self.kind


def deg(value_deg: float) -> float:
    """Degrees -> radians (degrees exist only at the edges: YAML, plots, reports)."""
    return value_deg * math.pi / 180.0
