"""The adaptive law of chapters 3 and 4: nominal law (3.19), reference model (3.5),
``P`` (3.9), ``uad = W' beta`` with a basis made of parts (:mod:`.bases`) and an
update rule (:mod:`.updates`)::

    controller: {kind: adaptive, basis: [state, {kind: fourier, N: 10, T: 200}],
                 gamma: 0.2, R: [1000, 0.01], update: {kind: sigma, sigma: 100, leakage: sigma}}

``kind: mrac`` (basis ``[state]``, chapter 3) and ``kind: fsmrac`` (basis
``[fourier]``, chapter 4) are presets of it (:mod:`.mrac`, :mod:`.fsmrac`).
"""

from __future__ import annotations

from typing import Any, Literal, Optional

import numpy as np
from pydantic import Field, PositiveFloat, field_validator, model_validator

from ..design.lyapunov import lyapunov_p
from ..design.models import B_RIGID, adaptive_reference_model, with_angle_integral, zoh_discretise
from ..schema import ComponentConfig
from ..simulation.blocks import Bound
from .bases import BASES
from .base import CONTROLLERS, ControllerLaw, DesignContext, LinearNominal, ReferenceModel, matrix_report
from .closed_loop_reference import ClosedLoopReference, ClosedLoopReferenceConfig
from .hedging import Hedging, HedgingConfig
from .nominal import NOMINALS
from .updates import UPDATES, leakage_rate


def _component(registry, value, where: str, default_kind=None):
    """A nested ``kind`` section (or a bare kind name) validated by its registry."""
    if isinstance(value, ComponentConfig):
        return value
    if isinstance(value, str):
        value = {"kind": value}
    if isinstance(value, dict) and default_kind is not None:
        value = {"kind": default_kind, **value}
    if not isinstance(value, dict):
        raise ValueError(f"{where}: expected a kind name or a section with a kind, got {value!r}; "
                         f"fix: use one of {', '.join(registry.names())}")
    if value.get("kind") not in registry:
        raise ValueError(f"{where}: {registry.unknown_message(value.get('kind'))}; fix: use one of the known kinds")
    from pydantic import ValidationError

    try:
        return registry.get(value["kind"]).config_model.model_validate(value)
    except ValidationError as exc:
        first = exc.errors()[0]
        field = ".".join(str(p) for p in first["loc"])
        place = f"{where}.{field}" if field else where
        message = first["msg"].removeprefix("Value error, ")
        if "; fix:" in message:  # a component's own validator names its fix
            raise ValueError(f"{place}: {message}") from None
        raise ValueError(f"{place}: {message}, got {first.get('input')!r}; "
                         "fix: see docs/scenarios.md") from None


class AdaptiveConfig(ComponentConfig):
    """``controller: {kind: adaptive, basis: [...], gamma, R, update: {...}}``."""

    kind: Literal["adaptive"] = "adaptive"
    basis: tuple[Any, ...] = Field(("state",), validate_default=True, description="parts: state, fourier, bias, rbf")
    gamma: float = Field(ge=0, description="learning rate, Gamma = gamma I")
    R: tuple[PositiveFloat, PositiveFloat] = Field((1000.0, 0.01), description="diag(R) of (3.9), positive definite")
    update: Any = Field({"kind": "sigma"}, validate_default=True,
                        description="update rule: sigma, e_modification, projection, dead_zone, concurrent_learning")
    nominal: Any = Field({"kind": "ackermann"}, validate_default=True, description="nominal law: ackermann, pd_inversion")
    hedging: Optional[HedgingConfig] = Field(None, description="pseudo-control hedging (absent: none)")
    closed_loop_reference: Optional[ClosedLoopReferenceConfig] = Field(
        None, description="closed-loop reference model, error feedback gain l (absent: open loop)")

    @model_validator(mode="after")
    def _one_reference(self):
        if self.hedging is not None and self.closed_loop_reference is not None:
            raise ValueError("hedging, closed_loop_reference: both rewrite the law's reference model; "
                             "fix: use one of them")
        return self

    @field_validator("basis", mode="before")
    @classmethod
    def _parts(cls, value):
        if isinstance(value, (str, dict)):
            value = [value]
        if not value:
            raise ValueError("basis: empty; fix: give at least one part, e.g. basis: [state]")
        return tuple(_component(BASES, part, f"basis[{i}]") for i, part in enumerate(value))

    @field_validator("update", mode="before")
    @classmethod
    def _update(cls, value):
        return _component(UPDATES, value, "update", default_kind="sigma")

    @field_validator("nominal", mode="before")
    @classmethod
    def _nominal(cls, value):
        return _component(NOMINALS, value, "nominal", default_kind="ackermann")

    def general(self) -> "AdaptiveConfig":
        return self

    def label(self) -> str:
        """``"adaptive [state + fourier] (σ leakage)"``: the parts, and the leakage when there is any."""
        title = f"{super().label()} [{' + '.join(part.kind for part in self.basis)}]"
        return leakage_label(title, getattr(self.update, "sigma", 0.0), getattr(self.update, "leakage", ""))


def leakage_label(title: str, sigma: float, leakage: str) -> str:
    """``"FS-MRAC (σ leakage)"``: the title, and which leakage (4.29) when there is any."""
    if sigma <= 0:
        return title
    return f"{title} ({'σ' if leakage == 'sigma' else 'γσ'} leakage)"


class AdaptiveLaw(ControllerLaw):
    """``uad = W' beta``; weights ``W`` and basis ``beta`` are per-run vector states."""

    adaptive = True

    def __init__(self, kind, reference, nominal, parts, update, pb, gamma, r_diag, report) -> None:
        super().__init__(kind, reference, nominal, report)
        self.basis_parts = list(parts)
        offset = 0
        for part in self.basis_parts:
            part.offset = offset
            offset += part.size
        self.update = update
        update.n_basis = offset
        self.pb = np.asarray(pb, dtype=float)
        self.gamma = float(gamma)
        self.r_diag = tuple(r_diag)
        self.basis_labels = tuple(label for part in self.basis_parts for label in part.labels)

    # historical attributes (reports, tests)
    @property
    def leak_a(self) -> float:
        return self.update.a

    @property
    def leak_c(self) -> float:
        return self.update.c

    @property
    def k_cmd(self) -> float:
        return self.nominal.k_cmd

    def linearisation(self):
        norm2 = [part.norm2_at_zero_state() for part in self.basis_parts]
        if any(n is None for n in norm2) or sum(norm2) == 0.0:
            return None
        sigma = getattr(self.update.config, "sigma", None)
        if sigma is None:
            return None
        return {"basis_norm2": float(sum(norm2)), "gamma": self.gamma, "R": self.r_diag,
                "rates": {form: leakage_rate(self.gamma, sigma, form) for form in ("gamma_sigma", "sigma")}}

    def params(self):
        return {"pb0": float(self.pb[0]), "pb1": float(self.pb[1])}

    def states(self):
        return {**super().states(), "s": 0.0, "wn2": 0.0}

    def vector_states(self):
        return {"W": np.zeros(self.n_basis), "beta": np.zeros(self.n_basis)}

    def code(self):
        return {"sample": "{s} = ({p_m} - {z}[0]) * {pb0} + ({phi_m} - {z}[1]) * {pb1}\n{uad} = 0.0"}

    #: parts between the nominal part and the basis (pseudo-control hedging, :mod:`.hedging`)
    modifiers: tuple = ()

    def parts(self):
        return [self.nominal, *self.modifiers, *self.basis_parts, self.update]

    def provides(self):
        return {**super().provides(), "W": "W", "beta": "beta", "s": "s", "wn2": "wn2"}

    def bounds(self):
        return (Bound("{wn2} <= {lim_w2}", "|W| > simulation.max_weight_norm (or not finite)"),)

    def recorded_vector(self):
        return ("W", self.basis_labels, "rad", "adaptive weights W (" + ", ".join(self.basis_labels) + ")")


def build_adaptive(config: AdaptiveConfig, context: DesignContext, kind: str = "adaptive") -> AdaptiveLaw:
    """Nominal law (3.19), reference model (3.5), ``P`` (3.9), basis parts and update rule."""
    reference = adaptive_reference_model(context.reference_omega, context.reference_zeta)
    design = NOMINALS.get(config.nominal.kind).build(config.nominal, reference, config.R)
    p, pb = design.P, design.PB
    a_aug, b_aug = with_angle_integral(reference.Ar, reference.Br)
    ref_a, ref_b = zoh_discretise(a_aug, b_aug, context.plant_step)
    update = UPDATES.get(config.update.kind).build(config.update, config.gamma, context.sample_time)
    bind = getattr(update, "bind_error_model", None)
    if bind is not None:  # rules that need the error dynamics (optimal control modification, composite)
        bind(design.A, p, pb)
    parts = [BASES.get(part.kind).build(part) for part in config.basis]
    for part in parts:   # parts that need the sample time (the GP's data window)
        bind_time = getattr(part, "bind_sample_time", None)
        if bind_time is not None:
            bind_time(context.sample_time)
    kr = reference.Kr[0]
    report = matrix_report(
        Kr=reference.Kr, Ar=reference.Ar, Br=reference.Br, P=p, PB=pb,
        reference_input_gain=float(kr[1]),
        leakage_rate=float(getattr(update, "rate", float("nan"))),
        **design.report, **getattr(update, "report", {}),
    )
    nominal = design.block
    law = AdaptiveLaw(kind, ReferenceModel(ref_a, ref_b[:, 0], context.initial_state), nominal, parts, update, pb, config.gamma,
                      config.R, report)
    if config.closed_loop_reference is not None:
        law.modifiers = (ClosedLoopReference(config.closed_loop_reference, reference.Ar, pb, nominal.k_ref,
                                             context.plant_step),)
    if config.hedging is not None:
        law.modifiers = (Hedging(config.hedging, reference.Ar, reference.Br, pb, nominal.k_ref, context.plant_step,
                                 context.initial_state),)
    return law


CONTROLLERS.register("adaptive", AdaptiveConfig, build_adaptive,
                     "adaptive law with a basis of parts and an update rule (chapters 3, 4)")
