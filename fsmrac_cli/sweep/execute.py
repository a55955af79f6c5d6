"""Run many scenarios: a local process pool (default) or a Dask cluster.

Every run writes its own HDF5 file atomically (``runs/<key>.h5``) and returns a
small summary row, so memory stays flat however large the grid. A run whose
file exists is complete (the rename is atomic) and is skipped on a rerun. A run
that raises is recorded as ``failed`` with its message and the others go on.
"""

from __future__ import annotations

import math
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Callable, Optional

from ..simulation.metrics import SUMMARY_METRICS as METRICS


def warm_kernel() -> None:
    """Compile (or load from cache) the kernel with a tiny run."""
    from ..config import scenario_from_dict
    from ..simulation import simulate

    simulate(scenario_from_dict({"name": "warm", "duration": 0.01, "controller": {"kind": "fsmrac"},
                                 "disturbance": {"kind": "filtered_gust"}}))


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


def _worker_init(parent_pid: Optional[int] = None) -> None:
    """Pool workers die with their parent, leave Ctrl-C to it (it cancels what has not
    started and lets running runs finish their atomic writes), then load the kernel."""
    import signal

    if parent_pid is not None:
        die_with_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    warm_kernel()


def run_one(scenario_dict: dict, path: str, source: str) -> dict:
    """Worker task: validate, simulate, write ``path``; never raises."""
    from ..config import scenario_from_dict

    started = time.perf_counter()
    try:
        from ..simulation import simulate
        from ..storage import write_result

        scenario = scenario_from_dict(scenario_dict, source)
        result = simulate(scenario)
        seconds = time.perf_counter() - started  # stored with the run: a resumed sweep reports it again
        write_result(result, Path(path), attrs={"seconds": seconds})
        row = {"status": result.status, "diverged_at": result.diverged_at, "message": "",
               **{m: result.metrics.get(m, math.nan) for m in METRICS}, "seconds": seconds}
    except Exception as exc:  # recorded, and the sweep goes on
        row = {"status": "failed", "diverged_at": None, "message": f"{type(exc).__name__}: {exc}"[:500],
               **{m: math.nan for m in METRICS}, "seconds": time.perf_counter() - started}
    row["file"] = path
    return row


def read_row(path: Path) -> Optional[dict]:
    """The summary row of a complete run file, or None if it cannot be read."""
    try:
        import h5py

        with h5py.File(path, "r") as f:
            attrs = f.attrs
            diverged = float(attrs["diverged_at"])
            metrics = dict(f["metrics"].attrs)
            return {"status": str(attrs["status"]), "diverged_at": None if math.isnan(diverged) else diverged,
                    "message": "", **{m: float(metrics.get(m, math.nan)) for m in METRICS},
                    "seconds": float(attrs.get("seconds", math.nan)), "file": str(path)}
    except (OSError, KeyError, ValueError):
        return None


def execute(jobs: list[tuple[str, dict, str]], source: str, workers: Optional[int] = None,
            scheduler: Optional[str] = None, on_row: Optional[Callable[[str, dict], None]] = None) -> dict[str, dict]:
    """Run ``(key, scenario dict, output path)`` jobs; returns ``{key: row}``.

    Parameters
    ----------
    workers
        Local processes (default: all cores). Ignored with ``scheduler``.
    scheduler
        ``tcp://HOST:PORT`` of a Dask distributed scheduler.
    on_row
        Called as each run finishes (progress).
    """
    rows: dict[str, dict] = {}
    if not jobs:
        if scheduler is not None and not isinstance(scheduler, str):
            scheduler.close()
        return rows
    if scheduler:
        return _execute_dask(jobs, source, scheduler, on_row)
    workers = max(1, workers or os.cpu_count() or 1)
    warm_kernel()  # fills the on-disk cache once, before fanning out
    if workers == 1:
        for key, data, path in jobs:
            rows[key] = run_one(data, path, source)
            if on_row:
                on_row(key, rows[key])
        return rows
    import multiprocessing

    paths = {key: path for key, _, path in jobs}
    context = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    pool = ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=context, initializer=_worker_init,
                               initargs=(os.getpid(),))
    try:
        futures = {pool.submit(run_one, data, path, source): key for key, data, path in jobs}
        for future in as_completed(futures):
            key = futures[future]
            try:
                rows[key] = future.result()
            except BrokenProcessPool as exc:
                rows[key] = _failed(f"worker process died ({exc})", paths[key])
            if on_row:
                on_row(key, rows[key])
    except KeyboardInterrupt:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return rows


def _failed(message: str, path: str) -> dict:
    return {"status": "failed", "diverged_at": None, "message": message, **{m: math.nan for m in METRICS},
            "seconds": 0.0, "file": path}


def connect(scheduler: str, timeout: str = "10s"):
    """A Dask client of ``scheduler``, or a ConfigError (before anything is written)."""
    from ..errors import ConfigError

    try:
        from distributed import Client
    except ImportError:
        raise ConfigError(
            f"--scheduler {scheduler}: dask.distributed is not installed. Fix: pip install 'fsmrac[dask]'."
        ) from None
    try:
        return Client(scheduler, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as exc:
        raise ConfigError(
            f"--scheduler {scheduler}: cannot connect to a Dask scheduler there ({type(exc).__name__}). "
            "Fix: start one (dask scheduler; dask worker ADDRESS) or check the address, tcp://HOST:PORT."
        ) from None


def _execute_dask(jobs, source, scheduler, on_row) -> dict[str, dict]:
    from distributed import as_completed as dask_completed

    rows: dict[str, dict] = {}
    client = connect(scheduler) if isinstance(scheduler, str) else scheduler
    with client:
        client.run(warm_kernel)
        keys = [key for key, _, _ in jobs]
        futures = client.map(run_one, [d for _, d, _ in jobs], [p for _, _, p in jobs], [source] * len(jobs),
                             key=[f"fsmrac-{k}" for k in keys], pure=False)
        by_future = {f.key: k for f, k in zip(futures, keys)}
        for future in dask_completed(futures):
            key = by_future[future.key]
            rows[key] = future.result()
            if on_row:
                on_row(key, rows[key])
    return rows
