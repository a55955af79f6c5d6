"""Roll-rate sensor noise n(t): zero-mean Gaussian, one draw per controller sample.

The roll angle fed back is the integral of the measured roll rate (2.41), so the
noise reaches it integrated (``feedback_angle: integrated``); ``true`` feeds back
the true angle instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import Field

from ..registry import Registry
from ..schema import ComponentConfig
from ..seeding import generator


@dataclass(frozen=True)
class NoiseModel:
    """``std`` (rad/s) per sample, stream ``seed``, and how the angle is fed back."""

    std: float
    seed: int
    integrate_angle: bool

    def stream(self):
        """A callable ``draw(n) -> ndarray`` of the next n noise samples (rad/s)."""
        if self.std == 0.0:
            return lambda n: np.zeros(n)
        rng = generator(self.seed, "noise")
        return lambda n: self.std * rng.standard_normal(n)


class GaussianNoiseConfig(ComponentConfig):
    """``noise: {kind: gaussian, variance: 1.0e-4, seed: 2}`` ((rad/s)^2 per sample)."""

    kind: Literal["gaussian"] = "gaussian"
    variance: float = Field(1.0e-4, ge=0)
    seed: int = Field(2, ge=0)
    feedback_angle: Literal["integrated", "true"] = "integrated"


class NoNoiseConfig(ComponentConfig):
    kind: Literal["none"] = "none"


def build_gaussian(config: GaussianNoiseConfig) -> NoiseModel:
    return NoiseModel(math.sqrt(config.variance), config.seed, config.feedback_angle == "integrated")


def build_no_noise(config: NoNoiseConfig) -> NoiseModel:
    return NoiseModel(0.0, 0, True)


NOISES: Registry[NoiseModel] = Registry("noise")
NOISES.register("gaussian", GaussianNoiseConfig, build_gaussian, "Gaussian roll-rate noise")
NOISES.register("none", NoNoiseConfig, build_no_noise, "no sensor noise")
