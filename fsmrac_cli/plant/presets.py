"""Wing-rock models as data: ``name -> WingRockPreset(terms, weights, ...)``.

A preset is a basis-and-weights form of the wing-rock moment,
``Delta(phi, p) = sum_i w_i beta_i`` with ``beta_i`` named in the term
vocabulary of :data:`fsmrac_cli.plant.delta_wing.TERMS` (rad, rad/s -> rad/s^2).
Select one with ``plant: {preset: NAME}``; add one by adding an entry here (the
source and any caveat go in the entry, not in code).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class WingRockPreset:
    """A wing-rock model: terms (see ``TERMS``), weights (SI), control effectiveness L_delta, its source."""

    terms: tuple[str, ...]
    weights: tuple[float, ...]
    control_effectiveness: float = 1.0
    source: str = ""
    note: str = ""


#: the thesis basis of (2.4), weights as printed: a5 multiplies p^3
THESIS_TERMS = ("phi", "p", "|phi|p", "|p|p", "p^3")
THESIS_WEIGHTS = (0.1414, 0.5504, -0.0624, 0.0095, 0.0215)

PRESETS: dict[str, WingRockPreset] = {
    "thesis": WingRockPreset(
        THESIS_TERMS, THESIS_WEIGHTS, 1.0,
        "thesis (2.4) as printed",
        "a5 multiplies p^3 here; every other source puts it on phi^3 (see thesis_cubic_phi)",
    ),
    "thesis_cubic_phi": WingRockPreset(
        ("phi", "p", "|phi|p", "|p|p", "phi^3"), THESIS_WEIGHTS, 1.0,
        "thesis (2.4) weights with the cubic term on phi (LITERATURE.md section 1: the literature's reading)",
    ),
}
