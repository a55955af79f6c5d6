"""Composite MRAC: a filtered-regressor prediction error added to the tracking-error update.

Two forms, selected by ``memory``:

- ``instant`` (Slotine & Li's composite adaptation; Lavretsky's combined/composite MRAC)::

      W' = gamma beta s - gamma_c beta_f eps,     eps = W' beta_f - y

- ``finite_excitation`` (Cho, Shin, Kim & Tsourdos, "Composite model reference adaptive
  control with parameter convergence under finite excitation", IEEE TAC 63(3), 2018; the
  form of their code, ``nhcho91/rlcmrac``, ``FeCmrac``)::

      W'     = gamma beta s - gamma_c (Omega_a W - m_a)
      Omega' = -k Omega + b b',   m' = -k m + b y_n,   b = beta_f / (|beta_f| + eps_n),  y_n = y / (|beta_f| + eps_n)
      k      = k_low + (k_high - k_low) tanh(theta |beta_f'| / (|beta_f| + eps_n)),   beta_f' = (beta - beta_f) / tau
      (Omega_a, m_a) = (Omega, m) whenever lambda_min(Omega) >= lambda_min(Omega_a)  (kept otherwise)

  (an eigenvalue below ``1e-12 trace(Omega)`` counts as 0, the exact value of a rank-deficient
  memory, so rounding never decides whether to save).

``beta_f`` is the regressor through the low-pass ``1 / (tau s + 1)`` and ``y`` the model
error through the same filter. Cho et al. get ``y`` from ``e`` and ``u`` without
differentiating (their state ``z``, exact for their plant without actuator); here the model
error is the roll acceleration not explained by the actuated aileron,
``Delta = p' - L u`` (``L`` the designer's ``control_effectiveness``, ``u`` the actuated
aileron the controller reads), sampled: at sample ``k`` (period ``dt``)::

      Delta^_k   = (p_m,k - p_m,k-1) / dt - L u_k                    (exact for an Euler plant, ideal actuator)

(``u_k`` read at sample ``k``: with an ideal actuator the command held over the sample before
it, so the pair ``(beta_k-1, Delta^_k)`` is exact under Euler; with a servo, first order in dt)::

      y_k        = a y_k-1 + (1 - a) Delta^_k,   beta_f,k = a beta_f,k-1 + (1 - a) beta_k-1,   a = exp(-dt / tau)

The memory is stepped exactly for ``k`` and ``b`` held (``Omega+ = e^(-k dt) Omega + (1 - e^(-k dt)) / k b b'``),
then ``W`` once per sample (Euler in the composite term, the plain step otherwise; the
composite term with the weights before the step). ``gamma_c = 0`` is the plain law, bit
for bit (tested). Records ``composite_error`` (``eps``) and, with the memory,
``composite_min_eig`` (``lambda_min(Omega_a)``). Cost per sample: ``O(n)`` for ``instant``;
``O(n^2)`` plus one symmetric eigenvalue problem of size ``n`` for ``finite_excitation``.

YAML::

    update: {kind: composite, gamma_c: 10.0, tau: 0.001}                              # instant
    update: {kind: composite, gamma_c: 10.0, tau: 0.001, memory: finite_excitation,
             k_low: 1.0, k_high: 10.0, theta: 0.1}                                     # Cho et al. 2018
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field

from ..schema import ComponentConfig
from ..simulation.blocks import Block, Signal
from .updates import UPDATES, leakage_coefficients

HELPER = '''
@njit(cache=True)
def symmetric_min_eig(flat, n):
    """Smallest eigenvalue of the symmetric n x n matrix stored row-major in ``flat``."""
    return np.linalg.eigvalsh(flat.reshape((n, n)))[0]
'''


class CompositeConfig(ComponentConfig):
    """``update: {kind: composite, gamma_c, tau, memory: instant | finite_excitation, ...}``."""

    model_config = ConfigDict(title="composite")

    kind: Literal["composite"] = "composite"
    gamma_c: float = Field(0.0, ge=0, description="composite gain (1/s per unit beta^2); 0 is the plain law")
    tau: float = Field(0.001, gt=0, description="s, time constant of the regressor and model-error filters")
    memory: Literal["instant", "finite_excitation"] = "instant"
    k_low: float = Field(1.0, ge=0, description="1/s, forgetting rate of the memory at rest (finite_excitation)")
    k_high: float = Field(10.0, ge=0, description="1/s, forgetting rate when the regressor moves fast")
    theta: float = Field(0.1, ge=0, description="s, slope of the forgetting rate in |beta_f'| / |beta_f|")
    norm_eps: float = Field(1e-10, gt=0, description="regulariser of the normalisation |beta_f| + eps")
    control_effectiveness: float = Field(1.0, gt=0, description="L, (rad/s^2)/rad, the designer's estimate")


class Composite(Block):
    locals = ("cs", "dhat", "eps", "nf", "nd", "kk", "ek", "ck", "v", "bi")

    #: set by the adaptive law (the basis size) before the layout is built
    n_basis = 0

    def __init__(self, config: CompositeConfig, gamma: float, sample_time: float) -> None:
        self.config = config
        self.a, self.c = leakage_coefficients(gamma, 0.0, "sigma", sample_time)
        self.dt = sample_time
        self.filter_pole = math.exp(-sample_time / config.tau)
        self.report = {"composite_filter_pole": self.filter_pole}

    def helpers(self) -> str:
        return HELPER if self.config.memory == "finite_excitation" else ""

    def structure(self):
        return (self.config.memory,)

    def params(self):
        cfg = self.config
        return {"a": self.a, "c": self.c, "dtgc": self.dt * cfg.gamma_c, "fa": self.filter_pole,
                "fb": 1.0 - self.filter_pole, "inv_dt": 1.0 / self.dt, "L": cfg.control_effectiveness,
                "kl": cfg.k_low, "kd": cfg.k_high - cfg.k_low, "th": cfg.theta, "inv_tau": 1.0 / cfg.tau,
                "neps": cfg.norm_eps}

    def shared_ints(self):
        return {"nb": self.n_basis}

    def states(self):
        return {"started": 0.0, "p_prev": 0.0, "y": 0.0, "err": 0.0,
                "saved": 0.0, "lam": 0.0}

    def vector_states(self):
        nb = self.n_basis
        out = {"bf": np.zeros(nb), "bprev": np.zeros(nb), "grad": np.zeros(nb)}
        if self.config.memory == "finite_excitation":
            out.update({"om": np.zeros(nb * nb), "mm": np.zeros(nb), "oa": np.zeros(nb * nb), "ma": np.zeros(nb),
                        "bn": np.zeros(nb)})
        return out

    def code(self):
        filters = (
            "if {started} != 0.0:\n"
            "    {dhat} = ({p_m} - {p_prev}) * {inv_dt} - {L} * {ail}\n"
            "    {y} = {fa} * {y} + {fb} * {dhat}\n"
            "    for i in range({nb}):\n"
            "        {bf}[i] = {fa} * {bf}[i] + {fb} * {bprev}[i]\n"
            "{eps} = -{y}\n"
            "for i in range({nb}):\n"
            "    {eps} += {W}[i] * {bf}[i]\n"
            "{err} = {eps}\n"
        )
        if self.config.memory == "instant":
            gradient = (
                "for i in range({nb}):\n"
                "    {grad}[i] = {bf}[i] * {eps}\n"
            )
        else:
            gradient = (
                "{nf} = 0.0\n"
                "{nd} = 0.0\n"
                "for i in range({nb}):\n"
                "    {nf} += {bf}[i] * {bf}[i]\n"
                "    {nd} += ({beta}[i] - {bf}[i]) * ({beta}[i] - {bf}[i])\n"
                "{nf} = math.sqrt({nf}) + {neps}\n"
                "{kk} = {kl} + {kd} * math.tanh({th} * math.sqrt({nd}) * {inv_tau} / {nf})\n"
                "{ek} = math.exp(-{kk} * {dt})\n"
                "if {kk} > 0.0:\n"
                "    {ck} = -math.expm1(-{kk} * {dt}) / {kk}\n"
                "else:\n"
                "    {ck} = {dt}\n"
                "for i in range({nb}):\n"
                "    {bn}[i] = {bf}[i] / {nf}\n"
                "for i in range({nb}):\n"
                "    {mm}[i] = {ek} * {mm}[i] + {ck} * {bn}[i] * ({y} / {nf})\n"
                "    for q in range({nb}):\n"
                "        {om}[i * {nb} + q] = {ek} * {om}[i * {nb} + q] + {ck} * {bn}[i] * {bn}[q]\n"
                "{v} = symmetric_min_eig({om}, {nb})\n"
                "{bi} = 0.0\n"
                "for i in range({nb}):\n"
                "    {bi} += {om}[i * {nb} + i]\n"
                "if {v} <= 1e-12 * {bi}:\n"
                "    {v} = 0.0\n"
                "if {v} >= {saved}:\n"
                "    {saved} = {v}\n"
                "    for i in range({nb} * {nb}):\n"
                "        {oa}[i] = {om}[i]\n"
                "    for i in range({nb}):\n"
                "        {ma}[i] = {mm}[i]\n"
                "{lam} = {saved}\n"
                "for i in range({nb}):\n"
                "    {bi} = -{ma}[i]\n"
                "    for q in range({nb}):\n"
                "        {bi} += {oa}[i * {nb} + q] * {W}[q]\n"
                "    {grad}[i] = {bi}\n"
            )
        step = (
            "{cs} = {c} * {s}\n"
            "{wn2} = 0.0\n"
            "for i in range({nb}):\n"
            "    w_new = {a} * {W}[i] + {cs} * {beta}[i]\n"
            "    if {dtgc} != 0.0:\n"
            "        w_new -= {dtgc} * {grad}[i]\n"
            "    {W}[i] = w_new\n"
            "    {wn2} += w_new * w_new\n"
            "{p_prev} = {p_m}\n"
            "for i in range({nb}):\n"
            "    {bprev}[i] = {beta}[i]\n"
            "{started} = 1.0"
        )
        return {"sample": filters + gradient + step}

    def signals(self):
        out = (Signal("composite_error", "rad", "composite prediction error W' beta_f - y", "{err}", 27),)
        if self.config.memory == "finite_excitation":
            out += (Signal("composite_min_eig", "1", "smallest eigenvalue of the saved memory Omega_a", "{lam}", 28),)
        return out


def build_composite(config: CompositeConfig, gamma: float, sample_time: float) -> Composite:
    return Composite(config, gamma, sample_time)


UPDATES.register("composite", CompositeConfig, build_composite,
                 "composite MRAC: filtered prediction error added (Slotine & Li; Cho et al. 2018 finite excitation)")
