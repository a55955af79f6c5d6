"""What every shipped loop records, declared once: the signals (name -> units, long name)
and the metrics (:mod:`.metrics`). A run's own ``signal_info`` is what its blocks declared."""

from __future__ import annotations

from .metrics import METRICS

__all__ = ["METRICS", "SIGNALS"]

#: name -> (units, long_name) of the signals every shipped loop records (the blocks declare
#: them, :attr:`SimulationResult.signal_info` is what a run actually recorded).
SIGNALS: dict[str, tuple[str, str]] = {
    "time": ("s", "time"),
    "command": ("rad", "roll-angle command r, as sampled by the controller"),
    "roll_rate": ("rad/s", "roll rate p"),
    "roll_angle": ("rad", "roll angle phi"),
    "measured_roll_rate": ("rad/s", "measured roll rate p + n, held between samples"),
    "measured_roll_angle": ("rad", "fed-back roll angle (integral of measured roll rate), held"),
    "reference_roll_rate": ("rad/s", "reference-model roll rate"),
    "reference_roll_angle": ("rad", "reference-model roll angle"),
    "aileron_command": ("rad", "commanded aileron uc, held between samples"),
    "aileron": ("rad", "actuated aileron u"),
    "wing_rock": ("rad/s^2", "wing-rock moment Delta(phi, p) (2.4)"),
    "gust": ("rad/s^2", "external disturbance delta_ex"),
    "adaptive_input": ("rad", "adaptive input uad = W' beta (0 without adaptation)"),
}
