"""Weight update rules of the adaptive laws: one block each, selected by ``update: {kind: ...}``.

sigma-modification (4.29) ``W' = -lambda W + gamma beta s`` with ``s = e' P B`` and
``e = [p_m, phi_m] - [p_r, phi_r]``, discretised exactly for the linear leakage
with ``beta s`` held over the sample::

    W+ = a W + c beta s,   a = exp(-lambda dt),   c = gamma (1 - a) / lambda  (c = gamma dt if lambda = 0)

``lambda = gamma sigma`` for ``leakage: gamma_sigma`` (4.29 as written) and
``lambda = sigma`` for ``leakage: sigma``. Next rules (e-modification,
projection, dead zone, concurrent learning) are one block and one register
line each here or in their own module (README, "Adding a component").
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import Field

from ..registry import Registry
from ..schema import ComponentConfig
from ..simulation.blocks import Block


#: Template of the leaky weight step ``W+ = a W + cs beta`` and ``wn2 = |W+|^2`` (watched by the
#: divergence check), shared by the rules whose step has this form (sigma, e-modification).
LEAKY_STEP = (
    "{wn2} = 0.0\n"
    "for i in range({W}.shape[0]):\n"
    "    w_new = {a} * {W}[i] + {cs} * {beta}[i]\n"
    "    {W}[i] = w_new\n"
    "    {wn2} += w_new * w_new"
)
#: Template of ``size = |e| = |x_m - x_r|`` (rad, rad/s), for rules that act on the tracking error.
ERROR_SIZE = "{size} = math.sqrt(({p_m} - {z}[0]) * ({p_m} - {z}[0]) + ({phi_m} - {z}[1]) * ({phi_m} - {z}[1]))"


def leakage_rate(gamma: float, sigma: float, leakage: str) -> float:
    """lambda of (4.29): ``gamma sigma`` as written, or ``sigma``."""
    return gamma * sigma if leakage == "gamma_sigma" else sigma


def leakage_coefficients(gamma: float, sigma: float, leakage: str, sample_time: float) -> tuple[float, float]:
    """``(a, c)`` of the exact update above for ``Gamma = gamma I``."""
    rate = leakage_rate(gamma, sigma, leakage)
    a = math.exp(-rate * sample_time)
    c = gamma * (1.0 - a) / rate if rate > 0.0 else gamma * sample_time
    return a, c


class SigmaConfig(ComponentConfig):
    """``update: {kind: sigma, sigma: 100, leakage: sigma | gamma_sigma}`` (4.29)."""

    kind: Literal["sigma"] = "sigma"
    sigma: float = Field(0.0, ge=0, description="sigma-modification (4.29)")
    leakage: Literal["gamma_sigma", "sigma"] = "gamma_sigma"


class SigmaModification(Block):
    """The exact-leakage update above; also sets ``wn2 = |W+|^2`` (watched by the divergence check)."""

    locals = ("cs",)

    def __init__(self, config: SigmaConfig, gamma: float, sample_time: float) -> None:
        self.config, self.gamma = config, gamma
        self.a, self.c = leakage_coefficients(gamma, config.sigma, config.leakage, sample_time)

    @property
    def rate(self) -> float:
        return leakage_rate(self.gamma, self.config.sigma, self.config.leakage)

    def params(self):
        return {"a": self.a, "c": self.c}

    def code(self):
        return {"sample": (
            "{cs} = {c} * {s}\n" + LEAKY_STEP
        )}


def build_sigma(config: SigmaConfig, gamma: float, sample_time: float) -> SigmaModification:
    return SigmaModification(config, gamma, sample_time)


UPDATES: Registry[Block] = Registry("update rule")
UPDATES.register("sigma", SigmaConfig, build_sigma, "sigma-modification with exact leakage (4.29)")
