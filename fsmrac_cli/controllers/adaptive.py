"""Shared design of the two adaptive controllers (chapters 3 and 4)."""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import Field, PositiveFloat

from ..design.lyapunov import lyapunov_p
from ..design.models import B_RIGID, adaptive_reference_model, with_angle_integral, zoh_discretise
from ..schema import ComponentConfig
from .base import ControllerLaw, DesignContext, leakage_coefficients, matrix_report


class AdaptiveConfig(ComponentConfig):
    """Fields common to MRAC and FS-MRAC."""

    gamma: float = Field(ge=0, description="learning rate, Gamma = gamma I")
    sigma: float = Field(0.0, ge=0, description="sigma-modification (4.29)")
    leakage: Literal["gamma_sigma", "sigma"] = "gamma_sigma"
    R: tuple[PositiveFloat, PositiveFloat] = Field((1000.0, 0.01), description="diag(R) of (3.9), positive definite")

    def label(self) -> str:
        """``"FS-MRAC (σ leakage)"``: the title, and which leakage (4.29) when there is any."""
        title = super().label()
        if self.sigma <= 0:
            return title
        return f"{title} ({'σ' if self.leakage == 'sigma' else 'γσ'} leakage)"


def adaptive_law(config: AdaptiveConfig, context: DesignContext, basis: int, labels, **extra) -> ControllerLaw:
    """Nominal law (3.19), reference model (3.5), ``P`` (3.9) and the update (4.29)."""
    if min(config.R) <= 0:
        raise ValueError("R must be positive definite")
    reference = adaptive_reference_model(context.reference_omega, context.reference_zeta)
    p = lyapunov_p(reference.Ar, np.diag(config.R))
    pb = (p @ B_RIGID)[:, 0]
    a_aug, b_aug = with_angle_integral(reference.Ar, reference.Br)
    ref_a, ref_b = zoh_discretise(a_aug, b_aug, context.plant_step)
    leak_a, leak_c = leakage_coefficients(config.gamma, config.sigma, config.leakage, context.sample_time)
    kr = reference.Kr[0]
    report = matrix_report(
        Kr=reference.Kr, Ar=reference.Ar, Br=reference.Br, P=p, PB=pb,
        reference_input_gain=float(kr[1]),
        leakage_rate=float(config.gamma * config.sigma if config.leakage == "gamma_sigma" else config.sigma),
    )
    return ControllerLaw(
        kind=config.kind,
        ref_A=ref_a,
        ref_B=ref_b[:, 0],
        k_plant=np.array([kr[0], kr[1], 0.0, 0.0]),
        k_ref=np.zeros(3),
        k_int=0.0,
        k_cmd=float(kr[1]),  # Kr H: the thesis's "0.26 r" in (3.21) is a typo for 0.16
        basis=basis,
        basis_labels=tuple(labels),
        leak_a=leak_a,
        leak_c=leak_c,
        pb=pb,
        report=report,
        **extra,
    )
