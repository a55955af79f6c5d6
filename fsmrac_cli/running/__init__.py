"""Running a scenario, one floor above the loop (:mod:`fsmrac_cli.simulation`) and the
components: the law's design, once (:mod:`.design`), the checks before a run (:mod:`.preflight`), building
and running the loop (:mod:`.runner`) and its result as plain data (:mod:`.result`).
Storage and plotting, one floor up, read results; nothing here writes or draws.
"""

from .result import SimulationResult
from .design import design_law
from .runner import Prepared, prepare, simulate, simulate_batch

__all__ = ["Prepared", "SimulationResult", "design_law", "prepare", "simulate", "simulate_batch"]
