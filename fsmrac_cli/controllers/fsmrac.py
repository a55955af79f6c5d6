"""Fourier-series MRAC (chapter 4): basis (4.38), update (4.29).

``beta(t) = [1, cos(k w0 t) (k = 1..N), sin(k w0 t) (k = 1..N)]``, ``w0 = 2 pi / T``.
The kernel generates the harmonics by recurrence from one rotation per sample.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import ConfigDict, Field

from .adaptive import AdaptiveConfig, adaptive_law
from .base import BASIS_FOURIER, CONTROLLERS, ControllerLaw, DesignContext


def fourier_basis_labels(n: int) -> tuple[str, ...]:
    return ("1",) + tuple(f"cos{k}" for k in range(1, n + 1)) + tuple(f"sin{k}" for k in range(1, n + 1))


class FsmracConfig(AdaptiveConfig):
    """``controller: {kind: fsmrac, N: 10, T: 200, gamma: 0.2, sigma: 100, leakage: ..., R: [...]}``."""

    model_config = ConfigDict(title="FS-MRAC")

    kind: Literal["fsmrac"] = "fsmrac"
    N: int = Field(10, ge=1, le=500)
    T: float = Field(200.0, gt=0, description="s, period of the longest harmonic")
    gamma: float = Field(0.2, ge=0)
    sigma: float = Field(100.0, ge=0)

    def preflight(self, scenario) -> list[str]:
        """The highest harmonic N 2 pi / T of (4.38) must lie below the controller's Nyquist frequency."""
        highest, nyquist = self.N * 2.0 * math.pi / self.T, math.pi / scenario.sample_time
        if not highest < nyquist:
            return [f"T: the highest harmonic N 2 pi / T = {highest:.4g} rad/s is not below the controller's Nyquist "
                    f"frequency pi / sample_time = {nyquist:.4g} rad/s; fix: raise T above "
                    f"{2 * self.N * scenario.sample_time:.3g} s, lower N or sample_time"]
        return []


def build_fsmrac(config: FsmracConfig, context: DesignContext) -> ControllerLaw:
    return adaptive_law(
        config, context, BASIS_FOURIER, fourier_basis_labels(config.N),
        omega0=2.0 * math.pi / config.T, n_harmonics=config.N,
    )


CONTROLLERS.register("fsmrac", FsmracConfig, build_fsmrac, "Fourier-series MRAC with sigma-modification (chapter 4)")
