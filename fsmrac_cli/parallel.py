"""Worker processes, one kind for every parallel job (sweeps, margins, studies, batches):
each dies with its parent, leaves Ctrl-C to it and starts with the kernels loaded."""

from __future__ import annotations

import os
import sys
import time
from typing import Optional


def warm_kernel(samples: Optional[list[dict]] = None) -> None:
    """Compile (or load from numba's cache) the kernels: without ``samples`` the default FS-MRAC
    loop; for each scenario dict in ``samples`` its loop alone and in a batch (a tiny run of SIMD_LANES + 1 copies:
    one group on the SIMD batch kernel where the scenario has one, and one run through kernel_1)."""
    from .config import scenario_from_dict
    from .running import prepare, simulate, simulate_batch
    from .simulation.lanes import SIMD_LANES

    if not samples:
        simulate(scenario_from_dict({"name": "warm", "duration": 0.01, "controller": {"kind": "fsmrac"},
                                     "disturbance": {"kind": "filtered_gust"}}))
    for data in samples or []:
        try:
            tiny = {**data, "duration": 10 * float(data.get("plant_step", 1e-4)),
                    "output": {**(data.get("output") or {}), "traces": "none"}}
            scenario = scenario_from_dict(tiny, "<warm-up>")
            simulate_batch([prepare(scenario) for _ in range(SIMD_LANES + 1)])
        except Exception:  # the real run reports any problem
            pass


def die_with_parent(parent_pid: int) -> None:
    """Make this process end when ``parent_pid`` does, however the parent ends (kill -9 too).

    Linux: ``prctl(PR_SET_PDEATHSIG, SIGKILL)``; elsewhere a daemon thread that
    polls the parent once a second. Either way, a parent already gone ends us now.
    """
    import signal
    import threading

    armed = False
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            armed = libc.prctl(1, signal.SIGKILL, 0, 0, 0) == 0  # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            armed = False
    if os.getppid() != parent_pid:  # the parent died before the signal was armed
        os._exit(1)
    if not armed:
        def watch() -> None:
            while os.getppid() == parent_pid:
                time.sleep(1.0)
            os._exit(1)

        threading.Thread(target=watch, name="fsmrac-parent-watch", daemon=True).start()


def worker_init(parent_pid: Optional[int] = None, forked: bool = False) -> None:
    """Pool workers die with their parent, leave Ctrl-C to it (it cancels what has not
    started and lets running runs finish their atomic writes), then load the kernel, unless
    forked: a forked worker has the parent's loaded kernels already."""
    import signal

    if parent_pid is not None:
        die_with_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if not forked:
        warm_kernel()


def process_pool(workers: int):
    """A process pool of ``workers`` workers (fork where the platform has it, so workers start warm),
    each started by :func:`worker_init`. The caller shuts it down."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    method = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context(method),
                               initializer=worker_init, initargs=(os.getpid(), method == "fork"))
