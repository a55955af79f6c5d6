"""Slender delta wing in roll with wing rock, (2.1)-(2.5).

States ``[p, phi]`` (roll rate, rad/s; roll angle, rad)::

    p'   = u + delta_wr(p, phi) + delta_ex(t)
    phi' = p
    delta_wr = a1 phi + a2 p + a3 |phi| p + a4 |p| p + a5 p^3        (2.4)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Optional, Union

import numpy as np
from pydantic import field_validator

from ..registry import Registry
from ..schema import ComponentConfig, deg

THESIS_WING_ROCK = (0.1414, 0.5504, -0.0624, 0.0095, 0.0215)


@dataclass(frozen=True)
class PlantModel:
    """Runtime plant parameters.

    Attributes
    ----------
    wing_rock
        ``[a1..a5]`` of (2.4), SI units (rad, rad/s); zeros switch wing rock off.
    initial_state
        ``[p0, phi0]`` in rad/s and rad.
    """

    wing_rock: np.ndarray
    initial_state: np.ndarray

    @property
    def has_wing_rock(self) -> bool:
        return bool(np.any(self.wing_rock != 0.0))


def wing_rock_moment(roll_rate, roll_angle, coefficients):
    """delta_wr of (2.4) for arrays or scalars (rad/s, rad) -> rad/s^2."""
    a1, a2, a3, a4, a5 = coefficients
    p, phi = roll_rate, roll_angle
    return a1 * phi + a2 * p + a3 * np.abs(phi) * p + a4 * np.abs(p) * p + a5 * p**3


class DeltaWingRollConfig(ComponentConfig):
    """``plant: {kind: delta_wing_roll, wing_rock: [a1..a5] | none}``."""

    kind: Literal["delta_wing_roll"] = "delta_wing_roll"
    wing_rock: Optional[Union[tuple[float, float, float, float, float], Literal["none"]]] = THESIS_WING_ROCK
    initial_roll_rate_deg: float = 0.0
    initial_roll_angle_deg: float = 0.0

    @field_validator("wing_rock", mode="before")
    @classmethod
    def _none_is_zeros(cls, value):
        if value is None or (isinstance(value, str) and value.lower() == "none"):
            return (0.0,) * 5
        return value


def build_delta_wing(config: DeltaWingRollConfig) -> PlantModel:
    return PlantModel(
        wing_rock=np.asarray(config.wing_rock, dtype=float),
        initial_state=np.array([deg(config.initial_roll_rate_deg), deg(config.initial_roll_angle_deg)]),
    )


PLANTS: Registry[PlantModel] = Registry("plant")
PLANTS.register("delta_wing_roll", DeltaWingRollConfig, build_delta_wing, "slender delta wing in roll, wing rock (2.4)")
