"""Simulation family: the compiled kernel and the Python wrapper that feeds it."""

from .result import SIGNALS, SimulationResult
from .runner import Prepared, prepare, simulate

__all__ = ["SIGNALS", "SimulationResult", "Prepared", "prepare", "simulate"]
