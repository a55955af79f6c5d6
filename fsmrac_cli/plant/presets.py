"""Wing-rock models as data: ``name -> WingRockPreset(terms, weights, ...)``.

A preset is a basis-and-weights form of the wing-rock moment,
``Delta(phi, p) = sum_i w_i beta_i`` with ``beta_i`` named in the term
vocabulary of :data:`fsmrac_cli.plant.delta_wing.TERMS` (rad, rad/s -> rad/s^2).
Select one with ``plant: {preset: NAME}``; add one by adding an entry here (the
source and any caveat go in the entry, not in code).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Optional


@dataclass(frozen=True)
class WingRockPreset:
    """A wing-rock model: terms (see ``TERMS``), weights (SI), control effectiveness L_delta, its source."""

    terms: tuple[str, ...]
    weights: tuple[float, ...]
    control_effectiveness: float = 1.0
    source: str = ""
    note: str = ""
    #: |u| bound on the input of p' = u + Delta the source uses (nondimensional / rad/s^2), or None;
    #: data only: an aileron limit is the actuator's ``limit_deg`` (= this / L_delta in degrees)
    input_limit: Optional[float] = None


#: the thesis basis of (2.4), weights as printed: a5 multiplies p^3
THESIS_TERMS = ("phi", "p", "|phi|p", "|p|p", "p^3")
THESIS_WEIGHTS = (0.1414, 0.5504, -0.0624, 0.0095, 0.0215)

PRESETS: dict[str, WingRockPreset] = {
    "none": WingRockPreset(
        THESIS_TERMS, (0.0,) * len(THESIS_TERMS), 1.0,
        "no wing rock: Delta = 0 (the same as wing_rock: none)",
    ),
    "thesis": WingRockPreset(
        THESIS_TERMS, THESIS_WEIGHTS, 1.0,
        "thesis (2.4) as printed",
        "a5 multiplies p^3 here; every other source puts it on phi^3 (see thesis_cubic_phi)",
    ),
    "thesis_cubic_phi": WingRockPreset(
        ("phi", "p", "|phi|p", "|p|p", "phi^3"), THESIS_WEIGHTS, 1.0,
        "thesis (2.4) weights with the cubic term on phi (LITERATURE.md section 1: the literature's reading)",
    ),
    "chowdhary_johnson": WingRockPreset(
        ("1", "phi", "p", "|phi|p", "|p|p", "phi^3"), (0.8, 0.2314, 0.6918, -0.6245, 0.0095, 0.0214), 1.0,
        "Chowdhary & Johnson, concurrent learning (CDC 2011) and GP-MRAC (IEEE TNNLS 2015): Chowdhary's course "
        "code wingrock_correct.m, wingrock_concurrent.m (LITERATURE.md section 2)",
        "read from the public course code, not the papers' tables; the bias 0.8 moves the equilibrium to a saddle: "
        "open loop it escapes (|p| > 1000 at t = 8.109 from phi0 = 0.1 rad)",
    ),
    "elzebda_nayfeh_mook_25": WingRockPreset(
        ("phi", "p", "|phi|p", "|p|p", "phi^3"),
        (-0.01859521, 0.015162375, -0.06245153, 0.00954708, 0.02145291), 1.0,
        "Elzebda, Nayfeh & Mook, J. Aircraft 26(8) 1989, alpha = 25 deg, as in FSimZoo.jl ElzebdaWingRock.jl "
        "(LITERATURE.md section 2)",
        "nondimensional time; limit cycle 0.6076 rad in phi, period 56.14; Cho et al. 2018 (nhcho91/rlcmrac) use "
        "1000 x these weights (preset elzebda_nayfeh_mook_25_cho); FSimZoo limits the input to |u| <= 1.75 "
        "(taken from Tarn & Hsu)",
        1.75,
    ),
    "elzebda_nayfeh_mook_25_cho": WingRockPreset(
        ("phi", "p", "|phi|p", "|p|p", "phi^3"), (-18.59521, 15.162375, -62.45153, 9.54708, 21.45291), 1.0,
        "Cho, Shin, Kim & Tsourdos, IEEE TAC 63(3) 2018 (composite MRAC), code nhcho91/rlcmrac: the "
        "Elzebda-Nayfeh-Mook alpha = 25 deg weights x 1000 (LITERATURE.md section 2)",
        "x 1000 is not a rescaling of time of the 1e-3 model (the terms scale differently); used as printed in "
        "that code",
    ),
    "tarn_hsu_25": WingRockPreset(
        ("phi", "p", "phi^2 p", "phi p^2", "phi^3"),
        # C1 a1, C1 a2 - C2, C1 a4, C1 a5, C1 a3 with a = [-0.05686, 0.03254, 0.07334, -0.35970, 1.46810],
        # C1 = 0.354, C2 = 0.001 (phi'' = u - w^2 phi + mu1 p + mu2 phi^2 p + b2 phi p^2 + b1 phi^3)
        (0.354 * -0.05686, 0.354 * 0.03254 - 0.001, 0.354 * -0.35970, 0.354 * 1.46810, 0.354 * 0.07334), 1.0,
        "Tarn & Hsu, ACC 1993 (Nayfeh form), alpha = 25 deg, as in FSimZoo.jl TarnWingRock.jl "
        "(LITERATURE.md section 2)",
        "unconfirmed: whether b1 multiplies phi^3 or p^3 in the original (FSimZoo puts it on phi^3, as here); "
        "nondimensional time; limit cycle 0.598 rad in phi, period 56.24; input limit |u| <= 1.75",
        1.75,
    ),
}
