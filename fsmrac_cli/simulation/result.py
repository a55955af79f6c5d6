"""The result of one run: labelled signals with units, metrics, status.

Plotting and storage are separate modules; :meth:`SimulationResult.save` and
:meth:`SimulationResult.plot` hand off to them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np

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

#: metric -> (units, long_name): what every run reports; the one list is in :mod:`.metrics`.
from .metrics import METRICS  # noqa: E402


@dataclass
class SimulationResult:
    """One run.

    Attributes
    ----------
    scenario
        The resolved :class:`~fsmrac_cli.config.Scenario`.
    signals
        Decimated traces by name (see :data:`SIGNALS`), SI units.
    weights
        ``(time, basis)`` adaptive weights, or ``None`` for MFC.
    basis_labels
        Names of the basis functions.
    status
        ``"ok"`` or ``"diverged"`` (a divergence bound of ``simulation:`` was crossed, or a state
        or weight is not finite; see ``divergence_reason``).
    diverged_at
        Time (s) divergence was detected, else ``None``.
    metrics
        Computed on every plant step up to the end (or divergence).
    """

    scenario: object
    signals: dict[str, np.ndarray]
    weights: Optional[np.ndarray]
    basis_labels: tuple[str, ...]
    status: str
    diverged_at: Optional[float]
    metrics: dict[str, float]
    design: dict = field(default_factory=dict)
    #: wall time inside the compiled kernel, and of the whole chunk loop (kernel + drawing signals);
    #: a run in a batch gets its share
    kernel_seconds: float = 0.0
    loop_seconds: float = 0.0
    #: name -> (units, long_name) of every recorded signal, in record order (declared by the blocks)
    signal_info: dict = field(default_factory=lambda: dict(SIGNALS))
    #: (units, long_name) of the weights, if the law records them
    weights_info: Optional[tuple[str, str]] = None
    #: which bound stopped a diverged run
    divergence_reason: str = ""
    #: hash of the compiled code and component sources that produced the run
    code_hash: str = ""

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def save(self, path: Path) -> Path:
        from ..storage import write_result

        return write_result(self, path)

    def plot(self, directory: Path, stem: str) -> list[Path]:
        from ..plotting import plot_result

        return plot_result(self, directory, stem)
