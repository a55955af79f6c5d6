"""Control actuator system (CAS), second order, (2.6) and (4.45).

``u'' = -wc^2 u - 2 zc wc u' + wc^2 uc``: states ``[u, u']`` (rad, rad/s).
Position and rate limits and the command delay: :mod:`fsmrac_cli.plant.limits`.

``actuator: {kind: ideal}``: no dynamics, the aileron is the held command,
``u = uc`` (``u' = 0``), as the published wing-rock codes (LITERATURE.md
section 2) apply the pseudo-control directly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Optional

import numpy as np
from pydantic import Field

from ..registry import Registry
from ..schema import ComponentConfig
from .actuator_block import ActuatorBlock, IdealActuatorBlock
from .limits import LimitedActuatorBlock


@dataclass(frozen=True)
class ActuatorModel:
    """Natural frequency ``omega`` (rad/s) and damping ratio ``zeta``; optional position
    limit ``limit`` (rad), rate limit ``rate_limit`` (rad/s) and command transport delay
    (whole plant steps), see :mod:`fsmrac_cli.plant.limits`."""

    omega: float
    zeta: float
    limit: float = math.inf
    rate_limit: float = math.inf
    command_delay_steps: int = 0

    #: the aileron equals the command (no dynamics): :class:`IdealActuatorModel`
    ideal = False

    @property
    def limited(self) -> bool:
        return math.isfinite(self.limit) or math.isfinite(self.rate_limit) or self.command_delay_steps > 0

    def matrices(self) -> tuple[np.ndarray, np.ndarray]:
        """``(Ac, Bc)`` of (2.6)."""
        w, z = self.omega, self.zeta
        return np.array([[0.0, 1.0], [-w * w, -2.0 * z * w]]), np.array([[0.0], [w * w]])

    def kernel_block(self) -> ActuatorBlock:
        if self.limited:
            return LimitedActuatorBlock(self)
        return ActuatorBlock(self)


@dataclass(frozen=True)
class IdealActuatorModel(ActuatorModel):
    """``u = uc``: no state, no dynamics. ``omega`` is infinite (a design that needs the
    servo's poles, the MFC's, refuses it with a message)."""

    omega: float = math.inf
    zeta: float = 1.0
    ideal = True

    def matrices(self):
        raise ValueError("actuator: kind ideal has no dynamics (no matrices); fix: use kind second_order")

    def kernel_block(self) -> IdealActuatorBlock:
        if self.limited:
            raise ValueError("actuator: kind ideal takes no limits and no command delay; "
                             "fix: use kind second_order for a limited or delayed servo")
        return IdealActuatorBlock(self)


class IdealActuatorConfig(ComponentConfig):
    """``actuator: {kind: ideal}``: the aileron equals the command (no dynamics)."""

    kind: Literal["ideal"] = "ideal"

    def preflight(self, scenario) -> list[str]:
        if getattr(scenario.delay, "command", 0.0) > 0.0:
            return ["kind: an ideal actuator takes no command delay; fix: use kind second_order with delay.command, "
                    "or delay.command: 0"]
        return []


class SecondOrderActuatorConfig(ComponentConfig):
    """``actuator: {kind: second_order, omega: 50.0, zeta: 0.7}`` (rad/s, -)."""

    kind: Literal["second_order"] = "second_order"
    omega: float = Field(50.0, gt=0, description="rad/s, natural frequency",
                         json_schema_extra={"units": "rad/s", "symbol": "ω_c"})
    zeta: float = Field(0.7, gt=0, description="damping ratio", json_schema_extra={"units": "1", "symbol": "ζ_c"})
    limit_deg: Optional[float] = Field(None, gt=0, description="deg, position limit |u| <= limit; none = no limit",
                                       json_schema_extra={"units": "deg", "symbol": "u_max"})
    rate_limit_deg_s: Optional[float] = Field(None, gt=0, description="deg/s, rate limit |u'| <= limit; none = no limit",
                                              json_schema_extra={"units": "deg/s", "symbol": "u'_max"})

    def preflight(self, scenario) -> list[str]:
        """Classic RK4 is stable on a real pole only for |lambda h| < 2.78: the fastest pole
        of (2.6), ``omega (zeta + sqrt(zeta^2 - 1))`` (or ``omega`` if underdamped), must allow the plant step."""
        fastest = self.omega * (self.zeta + math.sqrt((self.zeta - 1.0) * (self.zeta + 1.0)) if self.zeta > 1.0 else 1.0)
        if not fastest * scenario.plant_step < 2.5:
            return [f"omega: the actuator's fastest pole ({fastest:.4g} rad/s, omega and zeta) times plant_step "
                    f"({scenario.plant_step:g} s) is {fastest * scenario.plant_step:.3g}, beyond RK4's stable 2.5; "
                    f"fix: lower actuator.omega or actuator.zeta, or plant_step below {2.5 / fastest:.3g} s"]
        return []


def build_second_order(config: SecondOrderActuatorConfig) -> ActuatorModel:
    return ActuatorModel(
        config.omega, config.zeta,
        math.radians(config.limit_deg) if config.limit_deg is not None else math.inf,
        math.radians(config.rate_limit_deg_s) if config.rate_limit_deg_s is not None else math.inf,
    )


ACTUATORS: Registry[ActuatorModel] = Registry("actuator")
def build_ideal(config: IdealActuatorConfig) -> ActuatorModel:
    return IdealActuatorModel()


ACTUATORS.register("second_order", SecondOrderActuatorConfig, build_second_order, "second-order aileron actuator (2.6)")
ACTUATORS.register("ideal", IdealActuatorConfig, build_ideal, "ideal actuator: the aileron equals the command")
