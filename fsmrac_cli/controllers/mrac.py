"""MRAC with the known wing-rock basis (chapter 3), (3.6)-(3.11)."""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field

from .adaptive import AdaptiveConfig, adaptive_law
from .base import BASIS_STATE, CONTROLLERS, ControllerLaw, DesignContext

#: beta(x) of (3.11), measured states.
STATE_BASIS = ("phi", "p", "|phi| p", "|p| p", "p^3")


class MracConfig(AdaptiveConfig):
    """``controller: {kind: mrac, gamma: 10, R: [1000, 0.01]}``; ``sigma`` optional."""

    model_config = ConfigDict(title="MRAC")

    kind: Literal["mrac"] = "mrac"
    gamma: float = Field(10.0, ge=0)


def build_mrac(config: MracConfig, context: DesignContext) -> ControllerLaw:
    return adaptive_law(config, context, BASIS_STATE, STATE_BASIS)


CONTROLLERS.register("mrac", MracConfig, build_mrac, "MRAC with the wing-rock state basis (chapter 3)")
