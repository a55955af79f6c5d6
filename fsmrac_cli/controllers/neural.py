"""Single-hidden-layer neural network as a basis part, both layers adapted (Lewis, Yesildirek
& Liu, "Multilayer neural-net robot controller with guaranteed tracking performance", IEEE
TNN 7(2), 1996; Calise & Rysdyk, "Nonlinear adaptive flight control using neural networks",
IEEE CSM 18(6), 1998)::

    uad = W' [1, sigma(V' x)],      x = [1, inputs...]  (bias, then the measured-state terms)

Lewis et al.'s updates with the training signal ``r = s = e' P B`` (Calise & Rysdyk's MRAC
form, in this package's signs ``e = x_m - x_r``, ``uc = u_nom - uad``)::

    W' = gamma   ((sigma - sigma' V' x) s - kappa_W m W)         (the law's update rule)
    V' = gamma_v (x s (W' sigma')      - kappa   m V)          (this part)

``sigma'`` the diagonal of activation slopes at ``V' x``; ``m = |s|`` or ``|e|``
(e-modification, ``v_modification: e_modification``, ``on: s | error``) or ``1``
(sigma-modification, ``v_modification: sigma``). This part fills the basis with the
regressor of ``W``, ``beta = [1, sigma - sigma' V' x]`` (Lewis's Taylor-corrected term), adds
``W' [1, sigma]`` to ``uad``, and steps ``V`` once per sample (Euler, with ``s`` and the
weights before the step); the outer weights follow the adaptive law's ``update:`` rule, so
``update: {kind: e_modification, sigma_e: kappa_W, on: error}`` is Lewis's ``kappa ||r|| W``
and ``{kind: sigma}`` the sigma-modification. ``V`` starts at ``v_init`` times a seeded
standard normal (a zero ``V`` makes every hidden unit the same). No existing law is a
special case bit for bit (``gamma_v = 0`` is a fixed random-feature basis).

YAML (one part of ``basis:``)::

    basis: [{kind: neural, hidden: 10, inputs: [phi, p], activation: sigmoid, gamma_v: 1.0,
             v_modification: e_modification, kappa: 0.1, on: error, v_init: 0.1, seed: 0}]
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from pydantic import ConfigDict, Field, field_validator

from ..plant.delta_wing import term_expr
from ..schema import ComponentConfig
from ..simulation.blocks import Bound, Signal
from .bases import BASES, BasisPart, known_terms
from .updates import ERROR_SIZE

#: activation -> (sigma(z), slope from sigma) as template text in {z} and {sg}
ACTIVATIONS = {
    "sigmoid": ("1.0 / (1.0 + math.exp(-{z}))", "{sg} * (1.0 - {sg})"),
    "tanh": ("math.tanh({z})", "1.0 - {sg} * {sg}"),
}


class NeuralConfig(ComponentConfig):
    """``{kind: neural, hidden, inputs, activation, gamma_v, v_modification, kappa, on, v_init, seed}``."""

    model_config = ConfigDict(title="SHL neural network")

    kind: Literal["neural"] = "neural"
    hidden: int = Field(10, ge=1, le=200, description="hidden units")
    inputs: tuple[str, ...] = Field(("phi", "p"), description="network inputs (plant terms), after a bias 1")
    activation: Literal["sigmoid", "tanh"] = "sigmoid"
    gamma_v: float = Field(1.0, ge=0, description="learning rate of the hidden layer V")
    v_modification: Literal["e_modification", "sigma"] = "e_modification"
    kappa: float = Field(0.0, ge=0, description="modification gain of V (1)")
    on: Literal["s", "error"] = Field("error", description="e-modification size |s| or |e| (Lewis's ||r||)")
    v_init: float = Field(0.1, ge=0, description="scale of the seeded normal initial V")
    seed: int = Field(0, ge=0, description="seed of the initial V")

    @field_validator("inputs")
    @classmethod
    def _known(cls, value):
        return known_terms(value, "input terms")


def initial_hidden_weights(config: NeuralConfig) -> np.ndarray:
    """``V0``, shape ``(1 + len(inputs), hidden)``: ``v_init`` times a seeded standard normal."""
    rng = np.random.default_rng(config.seed)
    return config.v_init * rng.standard_normal((1 + len(config.inputs), config.hidden))


class NeuralBasis(BasisPart):
    locals = ("zz", "sg", "ds", "sz", "size", "mm", "gs")

    def __init__(self, config: NeuralConfig) -> None:
        self.config = config
        self.labels = ("1",) + tuple(f"h{i + 1}" for i in range(config.hidden))
        self.v0 = initial_hidden_weights(config)

    def structure(self):
        c = self.config
        return (c.inputs, c.activation, c.v_modification, c.on)

    def shared_ints(self):
        return {"off": self.offset, "nh": self.config.hidden, "ni": 1 + len(self.config.inputs)}

    def params(self):
        return {"gv": self.config.gamma_v, "kap": self.config.kappa}

    def vector_states(self):
        n_in, n_h = self.v0.shape
        return {"V": self.v0.ravel().copy(), "xin": np.zeros(n_in), "slope": np.zeros(n_h)}

    def states(self):
        return {"vn2": float(np.sum(self.v0 * self.v0))}

    def code(self):
        value, slope = ACTIVATIONS[self.config.activation]
        inputs = ["{xin}[0] = 1.0"] + [f"{{xin}}[{i + 1}] = " + term_expr(t, "{phi_m}", "{p_m}")
                                       for i, t in enumerate(self.config.inputs)]
        if self.config.v_modification == "sigma":
            size = "{mm} = 1.0"
        elif self.config.on == "s":
            size = "{mm} = abs({s})"
        else:
            size = ERROR_SIZE + "\n{mm} = {size}"
        return {"sample": "\n".join(inputs) + "\n" + (
            "{beta}[{off}] = 1.0\n"
            "{uad} += {W}[{off}]\n"
            "for q in range({nh}):\n"
            "    {zz} = 0.0\n"
            "    for i in range({ni}):\n"
            "        {zz} += {V}[i * {nh} + q] * {xin}[i]\n"
            "    {sg} = " + value.format(z="{zz}") + "\n"
            "    {ds} = " + slope.format(sg="{sg}") + "\n"
            "    {slope}[q] = {ds}\n"
            "    {beta}[{off} + 1 + q] = {sg} - {ds} * {zz}\n"
            "    {uad} += {W}[{off} + 1 + q] * {sg}\n"
            + size + "\n"
            "{vn2} = 0.0\n"
            "for q in range({nh}):\n"
            "    {gs} = {s} * {W}[{off} + 1 + q] * {slope}[q]\n"
            "    for i in range({ni}):\n"
            "        {sz} = {V}[i * {nh} + q] + {dt} * {gv} * ({xin}[i] * {gs} - {kap} * {mm} * {V}[i * {nh} + q])\n"
            "        {V}[i * {nh} + q] = {sz}\n"
            "        {vn2} += {sz} * {sz}"
        )}

    def bounds(self):
        return (Bound("{vn2} <= {lim_w2}", "|V| > simulation.max_weight_norm (or not finite)"),)

    def signals(self):
        return (Signal("hidden_weight_norm", "1", "norm of the hidden-layer weights V", "math.sqrt({vn2})", 29),)


BASES.register("neural", NeuralConfig, NeuralBasis,
               "single-hidden-layer network, both layers adapted (Lewis et al. 1996; Calise & Rysdyk 1998)")
