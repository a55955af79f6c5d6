"""Optimal control modification (Nguyen, "Optimal control modification for robust adaptive
control with large adaptive gain", Systems & Control Letters 61, 2012), an update rule.

Nguyen writes, with ``e_N = x_m - x`` and ``u = ... - Theta' Phi(x)``::

    Theta' = -Gamma Phi(x) [e_N' P - nu Phi(x)' Theta B' P A_m^-1] B

In this package's signs (``e = x_m - x_r = -e_N``, ``s = e' P B``, ``uad = W' beta``)::

    W' = gamma beta (s + nu c W' beta),     c = B' P A^-1 B   (a scalar, < 0 for Hurwitz A)

``A`` is the error-dynamics matrix of the nominal law (``Ar`` for ``ackermann``, the PD
loop for ``pd_inversion``) and ``P`` its Lyapunov matrix: the modification damps ``W``
along the basis, at the rate ``lam = -gamma nu c |beta|^2`` (1/s). With ``beta`` and ``s``
held over the sample the ODE is linear in ``W`` with the rank-one matrix
``-lam beta beta' / |beta|^2`` and is stepped exactly::

    W+ = W + q beta,   q = (a - 1) (W' beta) / |beta|^2 + gamma s (1 - a) / lam,   a = exp(-lam dt)

(``q = gamma dt s`` when ``lam = 0``). ``nu = 0`` is the plain law, bit for bit (tested).

YAML: ``update: {kind: optimal_modification, nu: 0.1}``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field

from ..design.models import B_RIGID
from ..schema import ComponentConfig
from ..simulation.blocks import Block
from .updates import LEAKY_STEP, UPDATES, leakage_coefficients


class OptimalModificationConfig(ComponentConfig):
    """``update: {kind: optimal_modification, nu: 0.1}``."""

    model_config = ConfigDict(title="OCM")

    kind: Literal["optimal_modification"] = "optimal_modification"
    nu: float = Field(0.0, ge=0, description="modification weight nu (1); 0 is the plain law")


def ocm_coefficient(a: np.ndarray, p: np.ndarray) -> float:
    """``c = B' P A^-1 B`` (s, for B = [1, 0]'): negative for a Hurwitz ``A`` and ``P > 0``."""
    return float((B_RIGID.T @ p @ np.linalg.solve(a, B_RIGID))[0, 0])


class OptimalModification(Block):
    locals = ("cs", "bb", "wb", "lam")

    def __init__(self, config: OptimalModificationConfig, gamma: float, sample_time: float) -> None:
        self.config, self.gamma = config, float(gamma)
        _, self.c = leakage_coefficients(gamma, 0.0, "sigma", sample_time)
        self.coefficient = 0.0
        self.report = {}

    def bind_error_model(self, a, p, pb) -> None:
        """Called by the adaptive law with its error dynamics ``A`` and Lyapunov matrix ``P``."""
        self.coefficient = ocm_coefficient(np.asarray(a, float), np.asarray(p, float))
        self.report = {"ocm_coefficient_BPAinvB": self.coefficient,
                       "ocm_rate_per_unit_beta2": -self.gamma * self.config.nu * self.coefficient}

    def params(self):
        return {"a": 1.0, "c": self.c, "gamma": self.gamma, "g": -self.gamma * self.config.nu * self.coefficient}

    def code(self):
        return {"sample": (
            "{cs} = {c} * {s}\n"
            "if {g} != 0.0:\n"
            "    {bb} = 0.0\n"
            "    {wb} = 0.0\n"
            "    for i in range({W}.shape[0]):\n"
            "        {bb} += {beta}[i] * {beta}[i]\n"
            "        {wb} += {W}[i] * {beta}[i]\n"
            "    {lam} = {g} * {bb}\n"
            "    if {lam} > 0.0:\n"
            "        {cs} = math.expm1(-{lam} * {dt}) * {wb} / {bb} - {gamma} * {s} * math.expm1(-{lam} * {dt}) / {lam}\n"
            + LEAKY_STEP
        )}


def build_optimal_modification(config: OptimalModificationConfig, gamma: float,
                               sample_time: float) -> OptimalModification:
    return OptimalModification(config, gamma, sample_time)


UPDATES.register("optimal_modification", OptimalModificationConfig, build_optimal_modification,
                 "optimal control modification W' = gamma beta (s + nu B'PA^-1B W' beta) (Nguyen 2012)")
