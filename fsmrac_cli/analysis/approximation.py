"""How well a Gaussian RBF network can represent the thesis's wing-rock term.

The best an RBF-MRAC can do on the thesis plant is bounded by the least-squares
fit of its basis (:func:`fsmrac_cli.controllers.rbf.rbf_features`) to
``Delta(phi, p)`` of (2.4) over the region the runs visit. This module fits it:
centres on an ``n x n`` grid spanning a box, widths equal to the grid spacing
times ``width_factor`` (per axis), optional bias, least squares on a training
grid, errors measured on a finer grid of the same box.

Boxes (rad, rad/s):

- ``operating``: |phi| <= 0.2, |p| <= 0.1 -- the thesis's challenging case stays
  inside (every shipped controller: |phi| < 7.5 deg, |p| < 4.6 deg/s);
- ``literature``: [-2, 2]^2, the box of Chowdhary's RBF-MRAC set-ups
  (LITERATURE.md section 2).

The state basis of (3.11) represents the term exactly (error 0): the row to
compare with.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..controllers.rbf import rbf_features
from ..markdown import records
from ..plant.delta_wing import THESIS_WING_ROCK, wing_rock_moment


@dataclass(frozen=True)
class Box:
    """``phi in [-phi_max, phi_max]`` (rad), ``p in [-p_max, p_max]`` (rad/s)."""

    name: str
    phi_max: float
    p_max: float


BOXES = (Box("operating", 0.2, 0.1), Box("literature", 2.0, 2.0))
#: centres per axis of the study
COUNTS = (2, 3, 4, 5, 7, 10)


def _grid(box: Box, n: int) -> tuple[np.ndarray, np.ndarray]:
    phi, p = np.meshgrid(np.linspace(-box.phi_max, box.phi_max, n), np.linspace(-box.p_max, box.p_max, n),
                         indexing="ij")
    return phi.ravel(), p.ravel()


def rbf_layout(box: Box, count: int, width_factor: float = 1.0) -> tuple[np.ndarray, tuple[float, float]]:
    """``count x count`` centres spanning ``box`` and widths ``width_factor`` x spacing (rad, rad/s)."""
    phi, p = _grid(box, count)
    if count > 1:
        widths = (width_factor * 2 * box.phi_max / (count - 1), width_factor * 2 * box.p_max / (count - 1))
    else:
        widths = (width_factor * box.phi_max, width_factor * box.p_max)
    return np.column_stack([phi, p]), widths


def fit_wing_rock(box: Box, count: int, width_factor: float = 1.0, bias: bool = True,
                  coefficients=THESIS_WING_ROCK, train: int = 41, test: int = 101) -> dict:
    """Least-squares RBF fit of Delta over ``box``; errors on a ``test x test`` grid.

    Returns
    -------
    dict
        ``centres`` (count^2), ``features`` (with the bias), ``rms_error`` and
        ``max_error`` (rad/s^2), ``relative_rms`` (RMS error / RMS of Delta),
        ``weight_norm`` (|W*| of the fit; what a projection bound must allow),
        ``condition`` (2-norm condition number of the training matrix).
    """
    centres, widths = rbf_layout(box, count, width_factor)
    phi, p = _grid(box, train)
    features = rbf_features(phi, p, centres, widths, bias)
    target = wing_rock_moment(p, phi, coefficients)
    weights, *_ = np.linalg.lstsq(features, target, rcond=None)
    phi_t, p_t = _grid(box, test)
    truth = wing_rock_moment(p_t, phi_t, coefficients)
    error = rbf_features(phi_t, p_t, centres, widths, bias) @ weights - truth
    rms_truth = float(np.sqrt(np.mean(truth**2)))
    return {
        "box": box.name, "centres": int(centres.shape[0]), "features": int(features.shape[1]),
        "width_factor": float(width_factor), "bias": bool(bias),
        "rms_error": float(np.sqrt(np.mean(error**2))), "max_error": float(np.max(np.abs(error))),
        "relative_rms": float(np.sqrt(np.mean(error**2)) / rms_truth), "rms_truth": rms_truth,
        "weight_norm": float(np.linalg.norm(weights)), "condition": float(np.linalg.cond(features)),
    }


def approximation_table(counts=COUNTS, boxes=BOXES, width_factor: float = 1.0, bias: bool = True) -> list[dict]:
    """One row per box and grid size."""
    return [fit_wing_rock(box, n, width_factor, bias) for box in boxes for n in counts]


def approximation_markdown(rows: list[dict]) -> str:
    """The table for LAWS.md and the README."""
    return records(rows, {"box": "box", "centres": "centres", "basis size": "features",
                          "RMS error (rad/s²)": "rms_error", "max error (rad/s²)": "max_error",
                          "RMS error / RMS Δ": "relative_rms", "‖W*‖": "weight_norm", "cond": "condition"},
                   align="lrrrrrrr", formats=[None, None, None, ".3g", ".3g", ".3g", ".3g", ".2g"])
