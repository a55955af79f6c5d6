"""Projection operator (LITERATURE.md section 3), both forms::

    chowdhary (projop.m):  f = (|W|^2 - Wmax^2) / (eps Wmax^2)           f = 1 on |W| = Wmax sqrt(1 + eps)
    lavretsky (Lavretsky & Gibson): f = ((1 + eps) |W|^2 - Wmax^2) / (eps Wmax^2)   f = 1 on |W| = Wmax

    Proj(W, y) = y                                  if f < 0 or grad f' y <= 0
               = y - grad f (grad f' y) f / |grad f|^2 = y - W (W' y) f / |W|^2   otherwise

(``grad f`` is parallel to ``W`` in both forms, so its constants cancel). The
raw rate is the plain law's ``y = gamma beta s``; one update per sample::

    W+ = W + dt Proj(W, y)

then, if the Euler step left the ball ``|W| <= R`` (``R`` the radius where
``f = 1``: an O(dt^2) overshoot along the boundary), ``W+`` is scaled back onto
it. So ``|W| <= R`` at every sample: ``Wmax sqrt(1 + eps)`` (chowdhary) or
``Wmax`` (lavretsky). A bound never reached is the plain law.
"""

from __future__ import annotations

import math
from typing import Literal

from pydantic import ConfigDict, Field

from ..schema import ComponentConfig
from ..simulation.blocks import Block
from .updates import UPDATES, leakage_coefficients


class ProjectionConfig(ComponentConfig):
    """``update: {kind: projection, bound: 7.0, epsilon: 0.1, form: chowdhary | lavretsky}``."""

    model_config = ConfigDict(title="projection")

    kind: Literal["projection"] = "projection"
    bound: float = Field(gt=0, description="Wmax, the weight-norm bound (units of W)")
    epsilon: float = Field(0.1, gt=0, description="tolerance of the boundary layer (1)")
    form: Literal["chowdhary", "lavretsky"] = "chowdhary"

    @property
    def radius(self) -> float:
        """The largest |W| the operator allows."""
        return self.bound * math.sqrt(1.0 + self.epsilon) if self.form == "chowdhary" else self.bound


class Projection(Block):
    locals = ("cs", "tt", "ty", "f", "scale", "keep")

    def __init__(self, config: ProjectionConfig, gamma: float, sample_time: float) -> None:
        self.config = config
        self.a, self.c = leakage_coefficients(gamma, 0.0, "sigma", sample_time)
        self.dt = sample_time
        self.report = {"projection_radius": config.radius}

    def params(self):
        cfg = self.config
        weight = 1.0 if cfg.form == "chowdhary" else 1.0 + cfg.epsilon
        return {"a": self.a, "c": self.c, "fw": weight, "b2": cfg.bound * cfg.bound,
                "eb2": cfg.epsilon * cfg.bound * cfg.bound, "radius": cfg.radius, "radius2": cfg.radius * cfg.radius}

    def code(self):
        return {"sample": (
            "{cs} = {c} * {s}\n"
            "{tt} = 0.0\n"
            "{ty} = 0.0\n"
            "for i in range({W}.shape[0]):\n"
            "    {tt} += {W}[i] * {W}[i]\n"
            "    {ty} += {W}[i] * {beta}[i]\n"
            "{ty} = {ty} * {cs}\n"  # W' (dt y), the sign of grad f' y
            "{f} = ({fw} * {tt} - {b2}) / {eb2}\n"
            "{scale} = 0.0\n"
            "if {f} >= 0.0 and {ty} > 0.0:\n"
            "    {scale} = {ty} * {f} / {tt}\n"
            "{wn2} = 0.0\n"
            "for i in range({W}.shape[0]):\n"
            "    w_new = {a} * {W}[i] + {cs} * {beta}[i]\n"
            "    if {scale} != 0.0:\n"
            "        w_new -= {scale} * {W}[i]\n"
            "    {W}[i] = w_new\n"
            "    {wn2} += w_new * w_new\n"
            "if {wn2} > {radius2}:\n"
            "    {keep} = {radius} / math.sqrt({wn2})\n"
            "    {wn2} = 0.0\n"
            "    for i in range({W}.shape[0]):\n"
            "        {W}[i] *= {keep}\n"
            "        {wn2} += {W}[i] * {W}[i]"
        )}


def build_projection(config: ProjectionConfig, gamma: float, sample_time: float) -> Projection:
    return Projection(config, gamma, sample_time)


UPDATES.register("projection", ProjectionConfig, build_projection,
                 "projection operator, |W| <= bound sqrt(1 + eps) (Chowdhary) or bound (Lavretsky & Gibson)")
