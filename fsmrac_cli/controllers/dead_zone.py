"""Dead zone (LITERATURE.md section 3): no adaptation while ``|s|`` (or ``|e|``) is
below a threshold; above it the plain update ``W+ = W + gamma dt beta s`` (the
exact step of (4.29) with no leakage, :mod:`.updates`). A threshold of 0 is the
plain law (tests check the trace is the same)."""

from __future__ import annotations

from typing import Literal

from pydantic import ConfigDict, Field

from ..schema import ComponentConfig
from ..simulation.blocks import Block
from .updates import ERROR_SIZE, UPDATES, leakage_coefficients


class DeadZoneConfig(ComponentConfig):
    """``update: {kind: dead_zone, threshold: 0.01, on: s | error}`` (threshold in the units of s or |e|)."""

    model_config = ConfigDict(title="dead zone")

    kind: Literal["dead_zone"] = "dead_zone"
    threshold: float = Field(0.0, ge=0, description="no adaptation while |s| (or |e|) < threshold")
    on: Literal["s", "error"] = Field("s", description="|s| = |e'PB| or |e| = |x_m - x_r| (rad, rad/s)")


class DeadZone(Block):
    locals = ("cs", "size")

    def __init__(self, config: DeadZoneConfig, gamma: float, sample_time: float) -> None:
        self.config = config
        self.a, self.c = leakage_coefficients(gamma, 0.0, "sigma", sample_time)

    def structure(self):
        return (self.config.on,)

    def params(self):
        return {"a": self.a, "c": self.c, "threshold": self.config.threshold}

    def code(self):
        if self.config.on == "s":
            size = "{size} = abs({s})"
        else:
            size = ERROR_SIZE
        return {"sample": (
            size + "\n"
            "{cs} = {c} * {s}\n"
            "{wn2} = 0.0\n"
            "for i in range({W}.shape[0]):\n"
            "    if {size} < {threshold}:\n"
            "        w_new = {W}[i]\n"
            "    else:\n"
            "        w_new = {a} * {W}[i] + {cs} * {beta}[i]\n"
            "    {W}[i] = w_new\n"
            "    {wn2} += w_new * w_new"
        )}


def build_dead_zone(config: DeadZoneConfig, gamma: float, sample_time: float) -> DeadZone:
    return DeadZone(config, gamma, sample_time)


UPDATES.register("dead_zone", DeadZoneConfig, build_dead_zone, "no adaptation while |s| (or |e|) is below a threshold")
