"""The ground floor of the loop: the block contract (:mod:`.blocks`), the engine that
generates and compiles the closed loop (:mod:`.engine`), delay lines (:mod:`.delay`),
the loop's own blocks (:mod:`.standard`), metrics (:mod:`.metrics`) and the declared
record (:mod:`.recorded`). It imports no component: components import it.

Running a scenario is one floor up, in :mod:`fsmrac_cli.running`.
"""

from .recorded import METRICS, SIGNALS

_MOVED = {"Prepared", "SimulationResult", "design_law", "prepare", "simulate", "simulate_batch", "runner", "result"}

__all__ = ["METRICS", "SIGNALS"]


def __getattr__(name):
    if name in _MOVED:  # names that lived here before the run layer had its own floor
        raise AttributeError(f"fsmrac_cli.simulation.{name} moved to fsmrac_cli.running.{name}: "
                             f"import it from fsmrac_cli.running")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
