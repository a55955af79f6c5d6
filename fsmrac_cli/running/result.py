"""The result of one run as plain data: labelled signals with units, metrics, status.

It knows nothing of files or figures: :func:`fsmrac_cli.storage.write_result` writes it,
:func:`fsmrac_cli.plotting.plot_result` draws it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..simulation.recorded import SIGNALS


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
