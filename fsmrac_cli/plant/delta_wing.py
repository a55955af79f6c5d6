"""Slender delta wing in roll with wing rock, (2.1)-(2.5).

States ``[p, phi]`` (roll rate, rad/s; roll angle, rad)::

    p'   = L_delta u + Delta(phi, p) + delta_ex(t)
    phi' = p
    Delta(phi, p) = sum_i w_i beta_i(phi, p)                     (2.4), general form

The thesis basis (2.4) is ``[phi, p, |phi| p, |p| p, p^3]`` with ``[a1..a5]``;
other models (LITERATURE.md section 2) use other terms of :data:`TERMS`.
``L_delta`` (``control_effectiveness``, 1/s^2 per rad; 1 in the thesis) scales
the aileron. This module is the one source of the formula: the compiled
kernel, the peers and the analyses all use :data:`TERMS` through
:meth:`PlantModel.moment` or :meth:`PlantModel.kernel_block`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Optional, Union

import numpy as np
from pydantic import Field, field_validator, model_serializer, model_validator
from pydantic_core import PydanticCustomError

from ..registry import Registry
from ..schema import ComponentConfig, Section, _number_problem, deg
from ..simulation.blocks import Block, Signal
from .presets import PRESETS, THESIS_TERMS, THESIS_WEIGHTS

#: term name -> expression in ``{phi}`` (rad) and ``{p}`` (rad/s). The text is
#: compiled into the kernel and evaluated by NumPy, so it is written once.
#: Products are left-associated exactly as the thesis kernel computed them.
TERMS: dict[str, str] = {
    "1": "1.0",
    "phi": "{phi}",
    "p": "{p}",
    "|phi|p": "abs({phi}) * {p}",
    "|p|p": "abs({p}) * {p}",
    "p^3": "{p} * {p} * {p}",
    "phi^3": "{phi} * {phi} * {phi}",
    "phi^2 p": "{phi} * {phi} * {p}",
    "phi p^2": "{phi} * {p} * {p}",
}

#: kept for callers of the thesis coefficients
THESIS_WING_ROCK = THESIS_WEIGHTS


def term_expr(term: str, phi: str, p: str) -> str:
    """Source text of one term with ``phi`` and ``p`` replaced by the given expressions."""
    return TERMS[term].format(phi=phi, p=p)


def term_sum(terms, weights: list[str], phi: str, p: str) -> str:
    """Source text of ``sum_i weights[i] * term_i(phi, p)`` (weights given as names)."""
    parts = []
    for term, w in zip(terms, weights):
        body = term_expr(term, phi, p)
        parts.append(w if body == "1.0" else f"{w} * {body}")
    return " + ".join(parts) if parts else "0.0"


def evaluate_terms(terms, weights, roll_rate, roll_angle):
    """``sum_i w_i beta_i`` for arrays or scalars (rad/s, rad) -> rad/s^2."""
    names = [f"w[{i}]" for i in range(len(terms))]
    text = term_sum(terms, names, "phi", "p")
    return eval(text, {"abs": np.abs}, {"w": np.asarray(weights, dtype=float), "phi": roll_angle, "p": roll_rate})


@dataclass(frozen=True)
class PlantModel:
    """Runtime plant parameters.

    Attributes
    ----------
    terms, weights
        The wing-rock basis (names in :data:`TERMS`) and its weights (SI); no terms = no wing rock.
    control_effectiveness
        ``L_delta`` in ``p' = L_delta u + ...``.
    initial_state
        ``[p0, phi0]`` in rad/s and rad.
    """

    terms: tuple[str, ...]
    weights: np.ndarray
    initial_state: np.ndarray
    control_effectiveness: float = 1.0

    @property
    def has_wing_rock(self) -> bool:
        return bool(np.any(self.weights != 0.0))

    @property
    def wing_rock(self) -> np.ndarray:
        """``[a1..a5]`` when the model is in the thesis basis (else ValueError)."""
        if tuple(self.terms) == THESIS_TERMS:
            return self.weights
        if not self.terms:
            return np.zeros(5)
        raise ValueError(f"wing-rock terms {list(self.terms)} are not the thesis basis {list(THESIS_TERMS)}")

    def moment(self, roll_rate, roll_angle):
        """Delta(phi, p) (rad/s^2) for arrays or scalars."""
        return evaluate_terms(self.terms, self.weights, roll_rate, roll_angle)

    def kernel_block(self) -> "PlantBlock":
        return PlantBlock(self)


class PlantBlock(Block):
    """Compiled side of the plant: states ``p, phi``; ``p' = L_delta ail + Delta + d``, ``phi' = p``."""

    locals = ("delta",)

    def __init__(self, model: PlantModel) -> None:
        self.model = model

    def _weights(self) -> list[str]:
        return [f"w{i}" for i in range(len(self.model.terms))]

    def params(self):
        out = {"L": self.model.control_effectiveness}
        out.update({f"w{i}": float(w) for i, w in enumerate(self.model.weights)})
        return out

    def states(self):
        return {"p": float(self.model.initial_state[0]), "phi": float(self.model.initial_state[1])}

    def structure(self):
        return tuple(self.model.terms)

    def outputs(self):
        return {"delta": term_sum(self.model.terms, [f"{{{w}}}" for w in self._weights()], "{phi}", "{p}")}

    def code(self):
        # Delta at the current state: the first RK4 stage, the metrics and the record share it
        return {"instant": "{delta} = " + self.outputs()["delta"]}

    def derivatives(self):
        return {"p": "{L} * {ail} + {delta} + {d}", "phi": "{p}"}

    def provides(self):
        return {"p": "p", "phi": "phi", "delta": "delta"}

    def signals(self):
        return (
            Signal("roll_rate", "rad/s", "roll rate p", "{p}", 2),
            Signal("roll_angle", "rad", "roll angle phi", "{phi}", 3),
            Signal("wing_rock", "rad/s^2", "wing-rock moment Delta(phi, p) (2.4)", "{delta}", 10),
        )


def wing_rock_moment(roll_rate, roll_angle, coefficients, terms=THESIS_TERMS):
    """Delta of (2.4) for arrays or scalars (rad/s, rad) -> rad/s^2; thesis basis by default."""
    return evaluate_terms(terms, coefficients, roll_rate, roll_angle)


class WingRockTerms(Section):
    """``{terms: [phi, p, ...], weights: [...]}``: a wing-rock model in the basis-and-weights form."""

    terms: tuple[str, ...]
    weights: tuple[float, ...]

    @model_validator(mode="after")
    def _check(self):
        unknown = [t for t in self.terms if t not in TERMS]
        if unknown:
            raise ValueError(f"unknown wing-rock term(s) {unknown}; fix: use terms from {list(TERMS)}")
        if len(self.terms) != len(self.weights):
            raise ValueError(f"{len(self.terms)} terms but {len(self.weights)} weights; fix: give one weight per term")
        if len(set(self.terms)) != len(self.terms):
            raise ValueError("a wing-rock term is repeated; fix: list each term once")
        return self


class DeltaWingRollConfig(ComponentConfig):
    """``plant: {kind: delta_wing_roll, wing_rock: [a1..a5] | none | {terms, weights}, preset: NAME,
    control_effectiveness: 1.0, initial_roll_rate_deg, initial_roll_angle_deg}``.

    ``wing_rock: [a1..a5]`` is the thesis basis (2.4); ``preset`` picks a model of
    :data:`fsmrac_cli.plant.presets.PRESETS` (then leave ``wing_rock`` out).
    """

    alternatives = (("preset", "wing_rock"),)  # --set plant.preset=NAME replaces the file's wing_rock

    kind: Literal["delta_wing_roll"] = "delta_wing_roll"
    wing_rock: Optional[Union[tuple[float, float, float, float, float], Literal["none"], WingRockTerms]] = THESIS_WING_ROCK
    preset: Optional[str] = None
    control_effectiveness: Optional[float] = Field(None, description="L_delta, (rad/s^2)/rad; default 1 or the preset's")
    initial_roll_rate_deg: float = 0.0
    initial_roll_angle_deg: float = 0.0

    @field_validator("wing_rock", mode="before")
    @classmethod
    def _none_is_zeros(cls, value):
        if value is None or (isinstance(value, str) and value.lower() == "none"):
            return (0.0,) * 5
        if isinstance(value, (list, tuple)):  # the thesis list: strict numbers like every section
            problem = _number_problem(value, tuple[float, ...])
            if isinstance(problem, str):
                raise PydanticCustomError("number_strict", "input should be a number: {problem}", {"problem": problem})
        return value

    @field_validator("preset")
    @classmethod
    def _known_preset(cls, value):
        if value is not None and value not in PRESETS:
            raise ValueError(f"unknown wing-rock preset {value!r}; fix: use one of {', '.join(sorted(PRESETS))}")
        return value

    @model_validator(mode="after")
    def _one_source(self):
        if self.preset is not None and "wing_rock" in self.model_fields_set:
            raise ValueError("plant: give either preset or wing_rock, not both; fix: remove one of them (on the "
                             "command line: --unset plant.wing_rock or --set plant.preset=null)")
        return self

    @model_serializer(mode="wrap")
    def _dump_one_source(self, handler):
        """A preset section dumps without the (default) ``wing_rock``, so that it validates again
        (every sweep, batch and stored run reloads the dump)."""
        data = handler(self)
        if self.preset is not None and isinstance(data, dict):
            data.pop("wing_rock", None)
        return data

    def model(self) -> tuple[tuple[str, ...], tuple[float, ...], float]:
        """``(terms, weights, control effectiveness)`` this section selects."""
        if self.preset is not None:
            preset = PRESETS[self.preset]
            terms, weights, effectiveness = preset.terms, preset.weights, preset.control_effectiveness
        elif isinstance(self.wing_rock, WingRockTerms):
            terms, weights, effectiveness = self.wing_rock.terms, self.wing_rock.weights, 1.0
        else:
            terms, weights, effectiveness = THESIS_TERMS, tuple(self.wing_rock), 1.0
        if self.control_effectiveness is not None:
            effectiveness = self.control_effectiveness
        return tuple(terms), tuple(float(w) for w in weights), float(effectiveness)


def build_delta_wing(config: DeltaWingRollConfig) -> PlantModel:
    terms, weights, effectiveness = config.model()
    return PlantModel(
        terms=terms,
        weights=np.asarray(weights, dtype=float),
        initial_state=np.array([deg(config.initial_roll_rate_deg), deg(config.initial_roll_angle_deg)]),
        control_effectiveness=effectiveness,
    )


PLANTS: Registry[PlantModel] = Registry("plant")
PLANTS.register("delta_wing_roll", DeltaWingRollConfig, build_delta_wing, "slender delta wing in roll, wing rock (2.4)")
