"""LQR model-following controller (chapter 2): ``uc = -K xs`` (2.28)."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import ConfigDict, field_validator

from ..design.mfc import design_mfc
from ..design.models import with_angle_integral, zoh_discretise
from ..schema import ComponentConfig
from .base import CONTROLLERS, ControllerLaw, DesignContext, LinearNominal, ReferenceModel, matrix_report


class MfcConfig(ComponentConfig):
    """``controller: {kind: mfc, Qz: [0.1, 100, 1, 1, 1000, 1]}``, weights of z (2.20)."""

    model_config = ConfigDict(title="MFC")

    kind: Literal["mfc"] = "mfc"
    Qz: tuple[float, float, float, float, float, float] = (0.1, 100.0, 1.0, 1.0, 1000.0, 1.0)

    @field_validator("Qz")
    @classmethod
    def _weights(cls, value):
        if min(value) < 0 or value[5] <= 0 or max(value) > 1e12:
            raise ValueError("weights must be >= 0, at most 1e12 (the Riccati solver overflows beyond), "
                             "and the last (on uc) > 0")
        return value


class MfcLaw(ControllerLaw):
    """The MFC: only the linear nominal part (no adaptation)."""

    uses_mfc_design = True


def build_mfc(config: MfcConfig, context: DesignContext) -> ControllerLaw:
    actuator = context.actuator
    if actuator.ideal:
        raise ValueError("controller: kind mfc is designed with the servo's poles (2.6), and an ideal actuator has "
                         "none; fix: use actuator: {kind: second_order}")
    design = design_mfc(actuator.omega, actuator.zeta, context.reference_omega, context.reference_zeta, config.Qz)
    k = design.K[0]
    a_aug, b_aug = with_angle_integral(design.reference.Ar, design.reference.Br)
    ref_a, ref_b = zoh_discretise(a_aug, b_aug, context.plant_step)
    # xi = ∫(phi_r - phi_m) = z[4] - S: gains on z are K[4:8] and K[8]; S enters with +K[8].
    report = matrix_report(
        Kr=design.reference.Kr, Ar=design.reference.Ar, Br=design.reference.Br, K=design.K,
        closed_loop_poles_real=np.real(design.closed_loop_poles), closed_loop_poles_imag=np.imag(design.closed_loop_poles),
    )
    nominal = LinearNominal(k[:4], np.concatenate([k[4:8], [k[8]]]), float(k[8]), 0.0)
    return MfcLaw("mfc", ReferenceModel(ref_a, ref_b[:, 0], context.initial_state), nominal, report)


CONTROLLERS.register("mfc", MfcConfig, build_mfc, "LQR model-following control (chapter 2)")
