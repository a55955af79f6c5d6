"""MRAC with the known wing-rock basis (chapter 3), (3.6)-(3.11): a preset of
:mod:`.adaptive` with ``basis: [state]``."""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field, PositiveFloat

from ..schema import ComponentConfig
from .adaptive import AdaptiveConfig, AdaptiveLaw, build_adaptive, leakage_label
from .base import CONTROLLERS, DesignContext

#: beta(x) of (3.11), measured states.
STATE_BASIS = ("phi", "p", "|phi| p", "|p| p", "p^3")


class MracConfig(ComponentConfig):
    """``controller: {kind: mrac, gamma: 10, R: [1000, 0.01]}``; ``sigma`` optional."""

    model_config = ConfigDict(title="MRAC")

    kind: Literal["mrac"] = "mrac"
    gamma: float = Field(10.0, ge=0, description="learning rate, Gamma = gamma I")
    sigma: float = Field(0.0, ge=0, description="sigma-modification (4.29)")
    leakage: Literal["gamma_sigma", "sigma"] = "gamma_sigma"
    R: tuple[PositiveFloat, PositiveFloat] = Field((1000.0, 0.01), description="diag(R) of (3.9), positive definite")

    def label(self) -> str:
        return leakage_label(super().label(), self.sigma, self.leakage)

    def general(self) -> AdaptiveConfig:
        return AdaptiveConfig(basis=("state",), gamma=self.gamma, R=self.R,
                              update={"kind": "sigma", "sigma": self.sigma, "leakage": self.leakage})


def build_mrac(config: MracConfig, context: DesignContext) -> AdaptiveLaw:
    return build_adaptive(config.general(), context, "mrac")


CONTROLLERS.register("mrac", MracConfig, build_mrac, "MRAC with the wing-rock state basis (chapter 3)")
