"""e-modification (Narendra & Annaswamy; LITERATURE.md section 3)::

    W' = gamma (beta s - sigma_e |s| W)        (on: s, the default)
    W' = gamma (beta s - sigma_e |e| W)        (on: error; Chowdhary's variant, |e| = |x_m - x_r|)

stepped exactly with ``beta s`` and the leakage rate ``lam = gamma sigma_e |s|``
held over the sample (the discretisation of (4.29) in :mod:`.updates`, with a
rate recomputed every sample)::

    W+ = a W + c beta s,   a = exp(-lam dt),   c = gamma (1 - a) / lam   (gamma dt if lam = 0)

``sigma_e = 0`` is the plain law (tests check the trace is the same).
"""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field

from ..schema import ComponentConfig
from ..simulation.blocks import Block
from .updates import ERROR_SIZE, LEAKY_STEP, UPDATES


class EModificationConfig(ComponentConfig):
    """``update: {kind: e_modification, sigma_e: 0.5, on: s | error}``."""

    model_config = ConfigDict(title="e-mod")

    kind: Literal["e_modification"] = "e_modification"
    sigma_e: float = Field(0.0, ge=0, description="e-modification gain (1)")
    on: Literal["s", "error"] = Field("s", description="leak with |s| = |e'PB| or with |e| (Chowdhary's code)")


class EModification(Block):
    locals = ("lam", "a", "c", "cs", "size")

    def __init__(self, config: EModificationConfig, gamma: float, sample_time: float) -> None:
        self.config, self.gamma = config, float(gamma)
        self.gamma_dt = self.gamma * sample_time
        #: the step's coefficients at s = 0 (for ``fsmrac design``); they change with |s| every sample
        self.a, self.c = 1.0, self.gamma_dt
        self.report = {"leakage_rate_per_unit_error": self.gamma * config.sigma_e}

    def structure(self):
        return (self.config.on,)

    def params(self):
        return {"gamma": self.gamma, "gs": self.gamma * self.config.sigma_e, "gamma_dt": self.gamma_dt}

    def code(self):
        if self.config.on == "s":
            size = "{size} = abs({s})"
        else:
            size = ERROR_SIZE
        return {"sample": (
            size + "\n"
            "{lam} = {gs} * {size}\n"
            "{a} = math.exp(-{lam} * {dt})\n"
            "if {lam} > 0.0:\n"
            "    {c} = {gamma} * (1.0 - {a}) / {lam}\n"
            "else:\n"
            "    {c} = {gamma_dt}\n"
            "{cs} = {c} * {s}\n" + LEAKY_STEP
        )}


def build_e_modification(config: EModificationConfig, gamma: float, sample_time: float) -> EModification:
    return EModification(config, gamma, sample_time)


UPDATES.register("e_modification", EModificationConfig, build_e_modification,
                 "e-modification W' = gamma (beta s - sigma_e |s| W) (Narendra & Annaswamy)")
