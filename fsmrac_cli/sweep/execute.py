"""Run many scenarios: a local process pool (default) or a Dask cluster.

Every run writes its own HDF5 file atomically (``runs/<key>.h5``) and returns a
small summary row, so memory stays flat however large the grid. A run whose
file exists is complete (the rename is atomic) and is skipped on a rerun. A run
that raises is recorded as ``failed`` with its message and the others go on.

With ``records`` (sweeps), the runs of a task that keep no traces (``output.traces:
none``) write one batch record instead, ``runs/batch-<hash of their keys>.h5``
(:func:`fsmrac_cli.storage.write_record`), once the whole task is done: a kill loses
at most the tasks in progress. Tasks are planned over every run, complete or not
(``complete``: skipped), so a rerun recomputes a lost task with the same runs and
writes the record the uninterrupted sweep would have written.

Runs are grouped into batches: jobs whose scenarios look alike (same sections
and kinds, same times, command and reference; they may differ in seeds and
in any other number) go to a worker together, at most :data:`BATCH_RUNS` runs
and :data:`BATCH_BYTES` in memory per task; the worker groups them by
:func:`fsmrac_cli.running.runner.batch_key` and runs each group in lockstep
(:func:`~fsmrac_cli.running.runner.simulate_batch`). Each run's file is
identical to running it alone.
"""

from __future__ import annotations

import hashlib
import math
import os
import time
from concurrent.futures import as_completed
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Callable, Collection, Optional

from ..parallel import process_pool, warm_kernel
from ..running.limits import WallTimeExceeded, wall_time_guard
from ..running.runner import CHUNK_SAMPLES
from ..simulation.metrics import SUMMARY_METRICS as METRICS
from ..storage import read_record, read_summary
from .cancel import RunCancelled, cancellation_check


#: runs per worker task at most
BATCH_RUNS = 32
#: bytes a task may hold in memory for its runs (:func:`_run_bytes`)
BATCH_BYTES = 128e6
#: shapes (:func:`shape_key`) a pool of this process has run: their kernels are compiled and cached
_POOLED_SHAPES: set[str] = set()
#: the scenarios the caller validated, by job key, for :func:`run_task` in this process and in the
#: workers forked from it (which hold them already): a task still carries each job's plain dict, which
#: a worker that has no scenario of that key (spawned, or a Dask worker) validates again
_VALIDATED: dict[str, object] = {}


def runs_off_the_lanes(scenarios: list) -> int:
    """How many of ``scenarios`` keep the default fused multiply-adds (``simulation.fused_multiply_add``
    not given) and so run one after another in their batches, where without them their structure
    would run SIMD_LANES at a time (engine.simd_source); 0 below two lane groups' worth. The
    first such scenario's structure is asked (a sweep's runs share theirs but for its axes)."""
    from ..running import runner
    from ..simulation import engine
    from ..simulation.lanes import SIMD_LANES

    default = [s for s in scenarios
               if s.simulation.fused_multiply_add and "fused_multiply_add" not in s.simulation.model_fields_set]
    if len(default) < 2 * SIMD_LANES:
        return 0
    try:
        lay = engine.Layout.of(engine.flatten(runner.prepare(default[0]).blocks()))
    except Exception:  # the run itself reports any problem; this is only a note
        return 0
    return len(default) if engine.simd_source(lay, default[0].simulation.integrator) else 0


def shape_key(data: dict) -> str:
    """What runs that can share a batch have in common, guessed from the scenario dict:
    everything but the name, the seeds and the float values inside the component
    sections (the worker groups by the exact key)."""
    import json

    def strip(node, inside: bool):
        if isinstance(node, dict):
            return {k: strip(v, inside) for k, v in node.items() if k != "seed"}
        if isinstance(node, list):
            return [strip(v, inside) for v in node]
        if inside and isinstance(node, float):
            return 0.0
        return node

    out = {}
    for key, value in data.items():
        if key in ("name", "description", "expect"):
            continue
        if key == "output":
            value = {k: v for k, v in (value or {}).items() if k in ("decimate", "traces")}
        out[key] = strip(value, key in ("plant", "actuator", "disturbance", "noise", "controller", "simulation"))
    return json.dumps(out, sort_keys=True, default=str)


def _run_bytes(data: dict) -> float:
    """What a run of a batch holds in a worker (bytes): its rows of the batch's record and weights,
    the copy of them its result carries (13 signals + up to 32 weights), and its share of the
    noise buffer (one chunk)."""
    stream = 8.0 * CHUNK_SAMPLES
    if _no_traces(data):
        return stream + 1e3
    steps = float(data.get("duration", 50.0)) / float(data.get("plant_step", 1e-4))
    return stream + 2 * 8.0 * (steps / int((data.get("output") or {}).get("decimate", 10)) + 1) * 45


def _no_traces(data: dict) -> bool:
    return (data.get("output") or {}).get("traces", "all") == "none"


def plan_tasks(jobs: list, workers: int, complete: Collection[str] = ()) -> list[list]:
    """Jobs cut into tasks: alike jobs together, each task within BATCH_RUNS and BATCH_BYTES
    (:func:`task_sizes`); then the jobs in ``complete`` (keys) left out, and the tasks left empty."""
    groups: dict[str, list] = {}
    for job in jobs:
        groups.setdefault(shape_key(job[1]), []).append(job)
    tasks = []
    for members in groups.values():
        cap = max(1, min(BATCH_RUNS, int(BATCH_BYTES // _run_bytes(members[0][1]))))
        if cap > 4:
            cap -= cap % 4  # whole AVX2 vectors (four doubles) in a SIMD group, partial or not
        start = 0
        for size in task_sizes(len(members), cap, workers):
            tasks.append(members[start:start + size])
            start += size
    if complete:
        tasks = [kept for kept in ([job for job in task if job[0] not in complete] for task in tasks) if kept]
    return tasks


def task_sizes(n: int, cap: int, workers: int) -> list[int]:
    """Sizes of the tasks of ``n`` alike runs: full tasks of ``cap`` in rounds of one per worker,
    then the rest split evenly over one more round, so every worker ends at about the same time
    and the largest task, hence a worker's peak memory, is ``cap`` whatever ``n`` is (a 100-run
    sweep's tasks are no smaller than a 1000-run one's). Fewer runs than one full round: two
    tasks per worker at least, of a multiple of 4 runs where they hold more than 4."""
    full = n // (cap * workers)
    if not full:
        size = max(1, math.ceil(n / (2 * workers)))
        if size > 4:
            size -= size % 4  # whole AVX2 vectors, as above
        return [min(size, n - start) for start in range(0, n, size)]
    rest = n - full * cap * workers
    parts = min(rest, workers)
    return [cap] * (full * workers) + [rest // parts + (i < rest % parts) for i in range(parts)]


class Task(list):
    """A worker task: a list of ``(key, scenario dict, path)`` jobs; ``record``, if set, is the
    batch record its runs write together instead of a file each."""

    record: Optional[Path] = None


def shapes_first(tasks: list[list]) -> list[list]:
    """``tasks`` (shape by shape, :func:`plan_tasks`) with the first task of every shape moved to
    the front: the workers of a pool start on different structures and compile them side by side
    (one process compiles a structure, the others wait for it and load it: engine.Compiled.ready)."""
    first: dict[str, int] = {}
    for i, task in enumerate(tasks):
        first.setdefault(shape_key(task[0][1]), i)
    lead = set(first.values())
    return [tasks[i] for i in sorted(lead)] + [task for i, task in enumerate(tasks) if i not in lead]


def with_records(tasks: list[list]) -> list[list]:
    """Tasks whose runs keep no traces (``output.traces: none``) as :class:`Task` with their record
    (``runs/batch-<hash of the keys>.h5``, beside the run files); the others unchanged."""
    out = []
    for jobs in tasks:
        if all(_no_traces(data) for _, data, _ in jobs):
            task = Task(jobs)
            digest = hashlib.sha256("\n".join(key for key, _, _ in jobs).encode()).hexdigest()[:16]
            task.record = Path(jobs[0][2]).parent / f"batch-{digest}.h5"
            jobs = task
        out.append(jobs)
    return out


def run_task(task: list, source: str, on_done: Optional[Callable[[str, dict], None]] = None) -> dict[str, dict]:
    """Worker task: validate, simulate (in batches where the structure allows), write every
    file, or the task's batch record (:class:`Task`); never raises (but ``on_done``, called
    as each file is written, may). Returns ``{key: row}``."""
    from ..config import scenario_from_dict
    from ..running import runner

    started = time.perf_counter()
    rows: dict[str, dict] = {}
    ready = []
    record = getattr(task, "record", None)
    for key, data, path in task:
        path = str(record) if record is not None else path
        try:
            scenario = _VALIDATED.get(key) or scenario_from_dict(data, source)
            ready.append((key, path, runner.run_data(runner.prepare(scenario))))
        except Exception as exc:  # recorded, and the sweep goes on
            rows[key] = _failed(f"{type(exc).__name__}: {exc}"[:500], path)
    groups: dict[str, list] = {}
    for item in ready:
        groups.setdefault(runner.batch_key(item[2]), []).append(item)
    cancelled = cancellation_check()  # a Dask task whose client is gone stops (sweep/cancel.py)
    done = []  # (key, result, seconds) for the record
    for members in groups.values():
        begun = time.perf_counter()
        limit = members[0][2].prepared.scenario.limits.seconds
        try:
            if cancelled is not None:
                cancelled(0.0)
            results = runner.simulate_batch([m[2].prepared for m in members], data=[m[2] for m in members],
                                            progress=wall_time_guard(limit, len(members), cancelled, "the batch"))
        except (WallTimeExceeded, RunCancelled) as exc:  # every run of the batch: failed, with the reason
            results = [exc] * len(members)
        except Exception:  # a batch problem must not hide which run has it: run them alone
            results = []
            for m in members:
                try:
                    results.append(runner.simulate_batch([m[2].prepared], data=[m[2]],
                                                         progress=wall_time_guard(limit, name="the run"))[0])
                except Exception as exc:
                    results.append(exc)
        seconds = (time.perf_counter() - begun) / len(members)
        for (key, path, _), result in zip(members, results):
            if isinstance(result, Exception):
                rows[key] = _failed(f"{type(result).__name__}: {result}"[:500], path)
            elif record is not None:
                done.append((key, result, seconds))
                continue
            else:
                rows[key] = _write_run(result, path, seconds)
            if on_done:
                on_done(key, rows[key])
    if done:
        rows.update(_write_record(done, record))
        if on_done:
            for key, _, _ in done:
                on_done(key, rows[key])
    if not ready:
        for row in rows.values():
            row["seconds"] = (time.perf_counter() - started) / max(1, len(task))
    return rows


def _write_run(result, path: str, seconds: float) -> dict:
    from ..storage import write_result

    try:
        write_result(result, Path(path), attrs={"seconds": seconds})
        return summary_row(result.status, result.diverged_at, result.metrics, seconds, path)
    except Exception as exc:
        return _failed(f"{type(exc).__name__}: {exc}"[:500], path)


def _write_record(done: list, record: Path) -> dict[str, dict]:
    """One record for ``done`` (``(key, result, seconds)``); every run fails if it cannot be written."""
    from ..storage import write_record

    try:
        write_record(done, record)
    except Exception as exc:
        return {key: _failed(f"{type(exc).__name__}: {exc}"[:500], str(record)) for key, _, _ in done}
    return {key: summary_row(result.status, result.diverged_at, result.metrics, seconds, str(record))
            for key, result, seconds in done}


def summary_row(status: str, diverged_at: Optional[float], metrics: dict, seconds: float, file: str,
                message: str = "") -> dict:
    """The one form of a run's summary row: status, where it diverged, the summary
    metrics (NaN where absent), wall seconds, the file, and a message if it failed."""
    return {"status": status, "diverged_at": diverged_at, "message": message,
            **{m: metrics.get(m, math.nan) for m in METRICS}, "seconds": seconds, "file": file}


def read_row(path: Path) -> Optional[dict]:
    """The summary row of a complete run file, or None if it cannot be read."""
    try:
        run = read_summary(path)
        attrs, diverged = run["attrs"], float(run["attrs"]["diverged_at"])
        return summary_row(str(attrs["status"]), None if math.isnan(diverged) else diverged,
                           {m: float(v) for m, v in run["metrics"].items()}, float(attrs.get("seconds", math.nan)),
                           str(path))
    except (OSError, KeyError, ValueError):
        return None


def read_records(directory: Path) -> dict[str, dict]:
    """``{key: row}`` of every run in the batch records of ``directory`` (in name order, the
    first record of a key wins); a record that cannot be read counts as absent."""
    rows: dict[str, dict] = {}
    for path in sorted(Path(directory).glob("batch-*.h5")):
        try:
            runs = read_record(path)
        except (OSError, KeyError, ValueError):
            continue
        for run in runs:
            attrs, diverged = run["attrs"], float(run["attrs"]["diverged_at"])
            rows.setdefault(run["key"], summary_row(
                str(attrs["status"]), None if math.isnan(diverged) else diverged,
                {m: float(v) for m, v in run["metrics"].items()}, float(attrs["seconds"]), str(path)))
    return rows


def execute(jobs: list[tuple[str, dict, str]], source: str, workers: Optional[int] = None,
            scheduler: Optional[str] = None, on_row: Optional[Callable[[str, dict], None]] = None,
            records: bool = False, complete: Collection[str] = (), validated: Optional[dict] = None) -> dict[str, dict]:
    """Run ``(key, scenario dict, output path)`` jobs; returns ``{key: row}`` of those run.

    Parameters
    ----------
    workers
        Local processes (default: all cores). Ignored with ``scheduler``.
    scheduler
        ``tcp://HOST:PORT`` of a Dask distributed scheduler.
    on_row
        Called as each run finishes (progress).
    records
        Runs without traces write one batch record per task (module docstring).
    complete
        Keys of jobs already done: planned with the others, not run.
    validated
        ``{key: scenario}`` of jobs whose dict is that scenario's dump (a sweep's runs): the local
        workers take them as they are instead of validating the dict again (0.5-1 ms a run).
    """
    rows: dict[str, dict] = {}
    _VALIDATED.clear()
    _VALIDATED.update(validated or {})
    if all(job[0] in complete for job in jobs):
        if scheduler is not None and not isinstance(scheduler, str):
            scheduler.close()
        return rows
    if scheduler:
        return _execute_dask(jobs, source, scheduler, on_row, records, complete)
    workers = max(1, workers or os.cpu_count() or 1)
    tasks = plan_tasks(jobs, workers, complete)
    tasks = with_records(tasks) if records else tasks
    tasks = shapes_first(tasks)
    firsts: dict[str, dict] = {}  # shape -> the scenario dict of its first job
    for task in tasks:
        firsts.setdefault(shape_key(task[0][1]), task[0][1])
    if workers == 1 or len(firsts) == 1:
        # one structure (or one process): compiled here once, the forked workers start with it
        warm_kernel([tasks[0][0][1]])
    elif any(shape in _POOLED_SHAPES for shape in firsts):
        # several: the workers compile new ones side by side; those an earlier pool ran are on disk,
        # so loading them here once spares every worker of every later pool a load of its own
        warm_kernel([data for shape, data in firsts.items() if shape in _POOLED_SHAPES])
    if workers == 1:
        def done(key, row):
            rows[key] = row
            if on_row:
                on_row(key, row)

        for task in tasks:
            for key, row in run_task(task, source, done).items():
                if key not in rows:  # failed before simulating
                    done(key, row)
        return rows
    pool = process_pool(min(workers, len(tasks)))
    try:
        futures = {pool.submit(run_task, task, source): task for task in tasks}
        for future in as_completed(futures):
            task = futures[future]
            try:
                done = future.result()
            except BrokenProcessPool as exc:
                done = {key: _failed(f"worker process died ({exc})", str(getattr(task, "record", None) or path))
                        for key, _, path in task}
            for key, row in done.items():
                rows[key] = row
                if on_row:
                    on_row(key, row)
        _POOLED_SHAPES.update(firsts)
    except KeyboardInterrupt:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
    return rows


def _failed(message: str, path: str) -> dict:
    return summary_row("failed", None, {}, 0.0, path, message)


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


def _execute_dask(jobs, source, scheduler, on_row, records, complete) -> dict[str, dict]:
    from distributed import as_completed as dask_completed

    rows: dict[str, dict] = {}
    client = connect(scheduler) if isinstance(scheduler, str) else scheduler
    with client:
        tasks = plan_tasks(jobs, max(1, len(client.scheduler_info().get("workers", {})) or 1), complete)
        tasks = with_records(tasks) if records else tasks
        client.run(warm_kernel, [task[0][1] for task in tasks[:4]])
        futures = client.map(run_task, tasks, [source] * len(tasks),
                             key=[f"fsmrac-{task[0][0]}-{len(task)}" for task in tasks], pure=False)
        for future in dask_completed(futures):
            for key, row in future.result().items():
                rows[key] = row
                if on_row:
                    on_row(key, row)
    return rows
