"""Nominal laws of the adaptive controllers: ``nominal: {kind: ...}``.

Each gives the linear nominal part (a :class:`~.base.LinearNominal`) and the
Lyapunov matrix ``P`` whose ``PB`` makes ``s = e' P B`` of the update rules.
Both use the 2-state reference model (3.5) of the scenario's ``reference:``
section, ``x_r' = Ar x_r + Br r``, ``Kr = [2 zeta omega, omega^2]``.

- ``ackermann`` (the thesis, (3.19)-(3.21)): ``un = -Kr x + Kr H r``; ``P`` from
  (3.9) ``Ar' P + P Ar + R = 0`` with the law's ``R``.
- ``pd_inversion`` (Chowdhary's set-ups, LITERATURE.md section 2):
  ``nu = nu_rm + Kp (phi_r - phi) + Kd (p_r - p)`` with ``nu_rm = p_r'`` of the
  reference model, approximate inversion with ``L_delta = 1``; ``P`` from
  ``A' P + P A + Q = 0``, ``A = [[-Kd, -Kp], [1, 0]]``
  (:mod:`fsmrac_cli.design.pd_inversion`). ``Kp = omega^2``, ``Kd = 2 zeta omega``
  and ``Q = R`` give the thesis's law exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from pydantic import ConfigDict, Field

from ..design.lyapunov import lyapunov_p
from ..design.models import B_RIGID, ReferenceModel
from ..design.pd_inversion import design_pd_inversion
from ..registry import Registry
from ..schema import ComponentConfig
from .base import LinearNominal


@dataclass(frozen=True)
class NominalDesign:
    """The nominal block, ``P`` and ``PB`` (states ``[p, phi]``), and design numbers to report.
    ``A`` is the error-dynamics matrix ``e' = A e + B (Delta - uad)`` whose Lyapunov matrix is ``P``
    (rules that need it, e.g. the optimal control modification, read it)."""

    block: LinearNominal
    P: np.ndarray
    PB: np.ndarray
    report: dict[str, Any] = field(default_factory=dict)
    A: np.ndarray = field(default_factory=lambda: np.zeros((2, 2)))


class AckermannConfig(ComponentConfig):
    """``nominal: {kind: ackermann}`` (the default): the thesis's law (3.19); ``P`` from the law's ``R``."""

    model_config = ConfigDict(title="Ackermann")

    kind: Literal["ackermann"] = "ackermann"


class PdInversionConfig(ComponentConfig):
    """``nominal: {kind: pd_inversion, Kp: 1.5, Kd: 1.3, Q: [1, 1]}`` (Chowdhary's wing-rock set-ups)."""

    model_config = ConfigDict(title="PD + inversion")

    kind: Literal["pd_inversion"] = "pd_inversion"
    Kp: float = Field(1.5, gt=0, description="1/s^2, roll-angle error gain")
    Kd: float = Field(1.3, gt=0, description="1/s, roll-rate error gain")
    Q: tuple[float, float] = Field((1.0, 1.0), description="diag of Q in A'P + PA + Q = 0, order [p, phi]")


def build_ackermann(config: AckermannConfig, reference: ReferenceModel, r_diag) -> NominalDesign:
    if min(r_diag) <= 0:
        raise ValueError("R must be positive definite")
    p = lyapunov_p(reference.Ar, np.diag(r_diag))
    kr = reference.Kr[0]
    # Kr H: the thesis's "0.26 r" in (3.21) is a typo for 0.16
    block = LinearNominal([kr[0], kr[1], 0.0, 0.0], np.zeros(3), 0.0, float(kr[1]))
    return NominalDesign(block, p, (p @ B_RIGID)[:, 0], {}, np.asarray(reference.Ar, dtype=float))


def build_pd_inversion(config: PdInversionConfig, reference: ReferenceModel, r_diag) -> NominalDesign:
    if min(config.Q) <= 0:
        raise ValueError("nominal.Q must be positive definite")
    design = design_pd_inversion(config.Kp, config.Kd, config.Q)
    kr = reference.Kr[0]
    # nu_rm + Kp (z1 - phi_m) + Kd (z0 - p_m), nu_rm = -Kr z + Kr[1] r, in the LinearNominal form
    block = LinearNominal([config.Kd, config.Kp, 0.0, 0.0], np.array([kr[0] - config.Kd, kr[1] - config.Kp, 0.0]),
                          0.0, float(kr[1]))
    report = {"error_dynamics_A": design.A.tolist(), "error_poles_real": np.real(design.poles).tolist(),
              "error_poles_imag": np.imag(design.poles).tolist(), "Kp": config.Kp, "Kd": config.Kd}
    return NominalDesign(block, design.P, design.PB, report, np.asarray(design.A, dtype=float))


NOMINALS: Registry[NominalDesign] = Registry("nominal")
NOMINALS.register("ackermann", AckermannConfig, build_ackermann, "the thesis's nominal law (3.19), P from (3.9)")
NOMINALS.register("pd_inversion", PdInversionConfig, build_pd_inversion,
                  "PD + approximate inversion (Chowdhary), P from A'P + PA + Q = 0")
