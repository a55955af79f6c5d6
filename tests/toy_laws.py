"""Controller laws defined outside the package, registered by the tests that use them:
the proof that a law is one module plus one ``register`` line."""

from __future__ import annotations

import contextlib
from typing import Literal

import numpy as np

from fsmrac_cli.controllers import CONTROLLERS
from fsmrac_cli.controllers.base import ControllerLaw, ReferenceModel
from fsmrac_cli.design.models import adaptive_reference_model, with_angle_integral, zoh_discretise
from fsmrac_cli.schema import ComponentConfig
from fsmrac_cli.simulation.blocks import Signal


class ToyPdConfig(ComponentConfig):
    """``controller: {kind: toy_pd, kp: 4.0, kd: 3.0}``."""

    kind: Literal["toy_pd"] = "toy_pd"
    kp: float = 4.0
    kd: float = 3.0


class ToyPd(ControllerLaw):
    """``uc = kp (r - phi_m) - kd p_m``, holds its tracking error as a state and records it."""

    def __init__(self, config, context):
        model = adaptive_reference_model(context.reference_omega, context.reference_zeta)
        a, b = with_angle_integral(model.Ar, model.Br)
        ref_a, ref_b = zoh_discretise(a, b, context.plant_step)
        super().__init__("toy_pd", ReferenceModel(ref_a, ref_b[:, 0]), None, {"kp": config.kp, "kd": config.kd})
        self.kp, self.kd = config.kp, config.kd

    def params(self):
        return {"kp": self.kp, "kd": self.kd}

    def states(self):
        return {**super().states(), "error": 0.0}

    def sample_end(self):
        return "{error} = {r} - {phi_m}\n{uc} = {kp} * {error} - {kd} * {p_m}"

    def signals(self):
        return super().signals() + (Signal("toy_error", "rad", "toy law tracking error r - phi_m", "{error}"),)


class ConstantConfig(ComponentConfig):
    kind: Literal["toy_constant"] = "toy_constant"
    value: float = 0.3


class Constant(ControllerLaw):
    """``uc = value`` (rad): an open loop, for integrator tests."""

    def __init__(self, config, context):
        super().__init__("toy_constant", ReferenceModel(np.zeros((1, 1)), np.zeros(1)), None, {})
        self.value = config.value

    def params(self):
        return {"value": self.value}

    def sample_end(self):
        return "{uc} = {value}"


@contextlib.contextmanager
def registered():
    """Register the toy laws for the duration of a test."""
    CONTROLLERS.register("toy_pd", ToyPdConfig, ToyPd, "toy PD law (tests)")
    CONTROLLERS.register("toy_constant", ConstantConfig, Constant, "constant aileron command (tests)")
    try:
        yield
    finally:
        CONTROLLERS.unregister("toy_pd")
        CONTROLLERS.unregister("toy_constant")
