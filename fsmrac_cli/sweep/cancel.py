"""A Dask task whose client is gone stops (issue 20).

A Dask worker runs a task in a thread it cannot interrupt: when the client of a
sweep is killed, the scheduler releases the client's tasks, but a batch already
running would go on for minutes and write files nobody waits for. The check here
is handed to the simulation as a progress callback, so it runs after every chunk
(milliseconds of work): once the scheduler has released the task, the batch stops
(nothing is written for its runs; the files of runs completed before stay, and a
rerun of the sweep computes the rest).
"""

from __future__ import annotations

import sys
from typing import Callable, Optional

from ..errors import FsmracError

#: worker-side states of a task that nobody wants any more
_GONE = ("cancelled", "released", "forgotten")


class RunCancelled(FsmracError):
    """The task was released by the scheduler (its client disconnected or cancelled it)."""


def cancellation_check() -> Optional[Callable[[float], None]]:
    """In a Dask worker: a progress callback that raises :class:`RunCancelled` once the
    scheduler released the current task; None elsewhere (local workers die with their
    parent instead: :func:`fsmrac_cli.sweep.execute.die_with_parent`)."""
    if "distributed" not in sys.modules:  # never imports Dask into a local worker
        return None
    try:
        from distributed import get_worker

        worker = get_worker()
    except (ImportError, ValueError):  # not inside a Dask task
        return None
    key = worker.get_current_task()

    def check(fraction: float = 0.0) -> None:
        task = worker.state.tasks.get(key)
        if task is None or task.state in _GONE:
            raise RunCancelled(f"Dask task {key} was released by the scheduler (its client is gone) at "
                               f"{100 * fraction:.3g} % of the batch; nothing written for its runs")

    return check
