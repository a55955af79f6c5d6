"""Fourier-series MRAC (chapter 4): basis (4.38), update (4.29); a preset of
:mod:`.adaptive` with ``basis: [{kind: fourier, N, T}]``."""

from __future__ import annotations

import math
from typing import Literal

from pydantic import ConfigDict, Field, PositiveFloat

from ..schema import ComponentConfig
from .adaptive import AdaptiveConfig, AdaptiveLaw, build_adaptive, leakage_label
from .bases import fourier_basis_labels  # noqa: F401  (historical import place)
from .base import CONTROLLERS, DesignContext


class FsmracConfig(ComponentConfig):
    """``controller: {kind: fsmrac, N: 10, T: 200, gamma: 0.2, sigma: 100, leakage: ..., R: [...]}``."""

    model_config = ConfigDict(title="FS-MRAC")

    kind: Literal["fsmrac"] = "fsmrac"
    gamma: float = Field(0.2, ge=0, description="learning rate, Gamma = gamma I")
    sigma: float = Field(100.0, ge=0, description="sigma-modification (4.29)")
    leakage: Literal["gamma_sigma", "sigma"] = "gamma_sigma"
    R: tuple[PositiveFloat, PositiveFloat] = Field((1000.0, 0.01), description="diag(R) of (3.9), positive definite")
    N: int = Field(10, ge=1, le=500)
    T: float = Field(200.0, gt=0, description="s, period of the longest harmonic")

    def label(self) -> str:
        return leakage_label(super().label(), self.sigma, self.leakage)

    def general(self) -> AdaptiveConfig:
        return AdaptiveConfig(basis=({"kind": "fourier", "N": self.N, "T": self.T},), gamma=self.gamma, R=self.R,
                              update={"kind": "sigma", "sigma": self.sigma, "leakage": self.leakage})

    def preflight(self, scenario) -> list[str]:
        """The highest harmonic N 2 pi / T of (4.38) must lie below the controller's Nyquist frequency."""
        highest, nyquist = self.N * 2.0 * math.pi / self.T, math.pi / scenario.sample_time
        if not highest < nyquist:
            return [f"T: the highest harmonic N 2 pi / T = {highest:.4g} rad/s is not below the controller's Nyquist "
                    f"frequency pi / sample_time = {nyquist:.4g} rad/s; fix: raise T above "
                    f"{2 * self.N * scenario.sample_time:.3g} s, lower N or sample_time"]
        return []


def build_fsmrac(config: FsmracConfig, context: DesignContext) -> AdaptiveLaw:
    return build_adaptive(config.general(), context, "fsmrac")


CONTROLLERS.register("fsmrac", FsmracConfig, build_fsmrac, "Fourier-series MRAC with sigma-modification (chapter 4)")
