"""Lyapunov bounds (4.32) and (4.33) of FS-MRAC, with W* and eps* from a run.

The ideal weights W* are a least-squares projection of the realised matched
disturbance ``delta(t) = delta_wr + delta_ex`` of a run onto the Fourier basis
(4.38); ``eps(t) = delta - W*' beta`` and ``eps* = max |eps|``. On a run much
shorter than T the basis is nearly collinear (condition number ~1e13 for
N = 10, T = 200 s on 50 s), so the projection is not unique in practice: it is
computed by truncated SVD for cut-offs from 1e-1 to 1e-12 and the decomposition
giving the tightest (4.32) is kept (the theorem holds for any decomposition). The bounds are
evaluated as printed:

    ||e|| >= sqrt((eps* ||PB|| / lmin)^2 + (sigma ||W*|| / (2 sqrt(sigma)))^2 / (lmin / 2)) + eps* ||PB|| / lmin   (4.32)
    ||W~|| >= sqrt((eps* ||PB|| / (2 sqrt(lmin / 2)))^2 / sigma + (||W*|| / 2)^2) + ||W*|| / 2              (4.33)

with ``lmin = lambda_min(R)``; the measured ``||e(t)||_2`` and ``||W(t) - W*||``
of the same run are reported next to them.
"""

from __future__ import annotations

import math

import numpy as np
import yaml

from ..controllers.fsmrac import fourier_basis_labels
from ..design.lyapunov import lyapunov_p
from ..design.models import B_RIGID, adaptive_reference_model


def fourier_matrix(t: np.ndarray, n: int, period: float) -> np.ndarray:
    k = np.arange(1, n + 1)
    angle = np.outer(t, k) * (2 * math.pi / period)
    return np.hstack([np.ones((t.size, 1)), np.cos(angle), np.sin(angle)])


def lyapunov_bounds(run: dict) -> dict:
    """Bounds and measured norms for one FS-MRAC run file (as read by storage.read_result)."""
    config = yaml.safe_load(run["config"])
    controller = config["controller"]
    if controller["kind"] != "fsmrac":
        raise ValueError(f"the bounds (4.32), (4.33) are for FS-MRAC runs, this one is {controller['kind']}")
    s = run["signals"]
    t = s["time"]
    delta = s["wing_rock"] + s["gust"]
    basis = fourier_matrix(t, controller["N"], controller["T"])
    reference = adaptive_reference_model(config["reference"]["omega"], config["reference"]["zeta"])
    r = np.diag(controller["R"])
    pb = float(np.linalg.norm(lyapunov_p(reference.Ar, r) @ B_RIGID))
    lmin = float(np.min(np.linalg.eigvalsh(r)))
    sigma = float(controller["sigma"])
    best = None
    for cutoff in 10.0 ** -np.arange(1, 13):
        w = np.linalg.lstsq(basis, delta, rcond=cutoff)[0]
        eps_max = float(np.max(np.abs(delta - basis @ w)))
        bounds = evaluate_bounds(eps_max, pb, lmin, sigma, float(np.linalg.norm(w)))
        if best is None or bounds[0] < best[0]:
            best = (*bounds, cutoff, w)
    e_bound, w_bound, cutoff, w_star = best
    eps = delta - basis @ w_star
    eps_star = float(np.max(np.abs(eps)))
    w_norm = float(np.linalg.norm(w_star))
    error = np.hypot(s["roll_rate"] - s["reference_roll_rate"], s["roll_angle"] - s["reference_roll_angle"])
    half = t >= t[-1] / 2
    weights = run["weights"]
    weight_error = np.linalg.norm(weights - w_star, axis=1) if weights is not None else np.full(t.size, np.nan)
    return {
        "N": controller["N"], "T": controller["T"], "sigma": sigma, "leakage": controller["leakage"],
        "svd_cutoff": float(cutoff),
        "lambda_min_R": lmin, "PB_norm": pb,
        "ideal_weights": dict(zip(fourier_basis_labels(controller["N"]), w_star.tolist())),
        "ideal_weight_norm": w_norm,
        "eps_star": eps_star, "eps_rms": float(np.sqrt(np.mean(eps**2))),
        "error_bound_4_32": e_bound, "weight_error_bound_4_33": w_bound,
        "measured_error_norm_max": float(np.max(error)),
        "measured_error_norm_max_second_half": float(np.max(error[half])),
        "measured_weight_error_max": float(np.max(weight_error)),
        "measured_weight_error_final": float(weight_error[-1]),
        "error_within_bound": bool(np.max(error[half]) <= e_bound),
    }


def evaluate_bounds(eps_star: float, pb_norm: float, lmin: float, sigma: float, w_norm: float) -> tuple[float, float]:
    """(4.32) and (4.33) as printed (infinite without sigma-modification)."""
    if sigma <= 0:
        return float("inf"), float("inf")
    term = eps_star * pb_norm / lmin
    e_bound = math.sqrt(term**2 + (sigma * w_norm / (2 * math.sqrt(sigma))) ** 2 / (0.5 * lmin)) + term
    w_bound = math.sqrt((eps_star * pb_norm / (2 * math.sqrt(0.5 * lmin))) ** 2 / sigma + (w_norm / 2) ** 2) + w_norm / 2
    return e_bound, w_bound
