"""Simulation family: the engine (generated, compiled closed loop), the component contract
(:mod:`.blocks`) and the Python wrapper that feeds it.

Names are loaded lazily so that components can import :mod:`.blocks` without a cycle.
"""

from importlib import import_module

_NAMES = {
    "SIGNALS": ".result", "SimulationResult": ".result",
    "Prepared": ".runner", "prepare": ".runner", "simulate": ".runner", "simulate_batch": ".runner", "design_law": ".runner",
}

__all__ = sorted(_NAMES)


def __getattr__(name):
    if name in _NAMES:
        return getattr(import_module(_NAMES[name], __name__), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
