"""The wall-time guard of a run (``limits.seconds``): checked after every chunk of the
simulation (a few milliseconds of work each), so a run that would take far longer than
its scenario says stops soon after the limit instead of holding a worker for hours."""

from __future__ import annotations

import time
from typing import Callable, Optional

from ..errors import FsmracError


class WallTimeExceeded(FsmracError):
    """A run took longer than ``limits.seconds`` of wall time (nothing was written)."""


def wall_time_guard(seconds: Optional[float], runs: int = 1, progress: Optional[Callable[[float], None]] = None,
                    name: str = "the run") -> Optional[Callable[[float], None]]:
    """A progress callback that raises :class:`WallTimeExceeded` once ``seconds`` x ``runs``
    (a batch of ``runs`` in lockstep) have passed, and passes the fraction on to ``progress``.
    ``seconds`` None: no limit (``progress`` itself is returned). The clock starts here, so
    the time counted includes loading (on first use, compiling) the kernel."""
    if seconds is None:
        return progress
    budget = float(seconds) * max(1, runs)
    started = time.perf_counter()

    def guard(fraction: float) -> None:
        if progress is not None:
            progress(fraction)
        elapsed = time.perf_counter() - started
        if elapsed > budget and fraction < 1.0:
            raise WallTimeExceeded(
                f"{name}: stopped after {elapsed:.3g} s of wall time at {100 * fraction:.3g} % done, more than "
                f"limits.seconds ({seconds:g} s{f' per run, {runs} runs in lockstep' if runs > 1 else ''}). Fix: raise "
                "the limit with --set limits.seconds=N, or shorten the run (duration, plant_step)")

    return guard
