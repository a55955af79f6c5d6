"""Run metrics: the one list of their names, units and meaning.

Accumulated by :class:`~fsmrac_cli.simulation.standard.MetricsBlock` at every
plant step up to the end (or the divergence), from the true roll angle, the
reference roll angle, the actuated aileron and the adaptive input.
"""

from __future__ import annotations

import math

import numpy as np

#: name -> (units, long_name), in the order tables show them
METRICS: dict[str, tuple[str, str]] = {
    "rms_error_deg": ("deg", "RMS tracking error φ − φ_r"),
    "max_error_deg": ("deg", "max |φ − φ_r|"),
    "rms_aileron_deg": ("deg", "RMS aileron u"),
    "rms_estimation_error": ("rad", "RMS of uad − matched disturbance (equivalent aileron); NaN without adaptation"),
    "final_weight_norm": ("rad", "final ‖W‖; NaN without weights"),
    "max_aileron_deg": ("deg", "max |aileron u|"),
    "max_weight_norm": ("rad", "max ‖W‖ over the run (every controller sample); NaN without weights"),
    "rms_command_rate_deg_s": ("deg/s", "RMS rate of the controller's command uc, (uc_k − uc_k−1) / dt over the samples"),
    "max_command_rate_deg_s": ("deg/s", "peak |uc_k − uc_k−1| / dt"),
    "rms_command_gap_deg": ("deg", "RMS(uc − u): the command the actuator does not deliver (lag, limits, delay)"),
    "saturated_fraction": ("1", "fraction of plant steps with a position or rate limit active (0 without limits)"),
    "steps": ("1", "plant steps simulated (an integer)"),
}
#: the float-valued metrics (what sweeps summarise and expectations may bound)
SUMMARY_METRICS = tuple(name for name in METRICS if name != "steps")

ACCUMULATORS = ("sum_sq_error", "max_abs_error", "sum_sq_aileron", "sum_sq_estimation", "count", "max_abs_aileron",
                "max_w2", "sum_sq_uc_rate", "max_abs_uc_rate", "sum_sq_uc_gap")


def metrics_from(acc: dict[str, float], weights: np.ndarray | None, adaptive: bool) -> dict[str, float]:
    """Metrics from the accumulators and the final weights."""
    count = max(acc["count"], 1.0)
    to_deg = 180.0 / math.pi
    return {
        "rms_error_deg": math.sqrt(acc["sum_sq_error"] / count) * to_deg,
        "max_error_deg": acc["max_abs_error"] * to_deg,
        "rms_aileron_deg": math.sqrt(acc["sum_sq_aileron"] / count) * to_deg,
        "rms_estimation_error": math.sqrt(acc["sum_sq_estimation"] / count) if adaptive else float("nan"),
        "final_weight_norm": float(np.linalg.norm(weights)) if adaptive and weights is not None else float("nan"),
        "max_aileron_deg": acc.get("max_abs_aileron", float("nan")) * to_deg,
        "max_weight_norm": math.sqrt(acc["max_w2"]) if adaptive and weights is not None and "max_w2" in acc
        else float("nan"),
        "rms_command_rate_deg_s": math.sqrt(acc["sum_sq_uc_rate"] / count) * to_deg,
        "max_command_rate_deg_s": acc["max_abs_uc_rate"] * to_deg,
        "rms_command_gap_deg": math.sqrt(acc["sum_sq_uc_gap"] / count) * to_deg,
        "saturated_fraction": 0.0,  # a limited actuator reports its own (plant/limits.py)
        "steps": int(acc["count"]),
    }
