"""Python side of the simulation: build components, draw signals, call the engine's kernel.

Signals are generated here from seeded streams, chunk by chunk, in a fixed
chunk size (so the draws never depend on anything but the scenario), and fed to
the generated kernel of :mod:`.engine`. :func:`simulate_batch` runs scenarios
that share their structure in lockstep, in one kernel call per chunk;
:func:`simulate` is a batch of one through the same compiled code.
"""

from __future__ import annotations

import hashlib
import json
import math
import sys
import time
from dataclasses import dataclass, replace
from typing import Callable, Optional, Sequence

import numpy as np
from numba.core.errors import NumbaError

from ..controllers import ControllerLaw
from ..plant import ACTUATORS, PLANTS, ActuatorModel, PlantModel
from ..signals import COMMANDS, DISTURBANCES, NOISES, Command, ExternalDisturbance, NoiseModel
from ..simulation import engine
from ..simulation.delay import delay_steps, sensor_block
from ..simulation.lane_vectors import lanes_agree
from ..simulation.lanes import SIMD_LANES
from ..simulation.metrics import ACCUMULATORS, metrics_from
from ..simulation.standard import LimitsBlock, MetricsBlock
from .design import design_law
from .result import SimulationResult

#: Controller samples per kernel call. Fixed: part of what makes traces reproducible.
CHUNK_SAMPLES = 1 << 16
#: a batch's runs past its whole SIMD groups go to the SIMD kernel as one partial group when there
#: are at least this many, else one by one through kernel_1. Per run, the challenge's partial group
#: against kernel_1 (5 s runs, best of 5, in turn): 2 runs 1.24x, 3 runs 1.02x, 4 runs 0.71x,
#: 8 runs 0.51x, 12 runs 0.46x
PARTIAL_GROUP_RUNS = 4


@dataclass(frozen=True)
class Prepared:
    """Everything a run needs, built from a scenario (no randomness drawn yet but the gust)."""

    scenario: object
    plant: PlantModel
    actuator: ActuatorModel
    command: Command
    disturbance: ExternalDisturbance
    noise: NoiseModel
    law: ControllerLaw

    def blocks(self) -> list[tuple[str, object]]:
        """The run's blocks by role, in loop order."""
        return [
            ("plant", self.plant.kernel_block()),
            ("act", self.actuator.kernel_block()),
            ("dist", self.disturbance.kernel_block()),
            ("sens", sensor_block(self.noise, self.scenario, self.plant.initial_state)),
            ("ref", self.law.reference),
            ("ctl", self.law.kernel_block()),
            ("met", MetricsBlock()),
            ("lim", LimitsBlock(self.scenario.simulation)),
        ]


def _build(registry, config, *args):
    return registry.get(config.kind).build(config, *args)


def prepare(scenario) -> Prepared:
    """Build every component of ``scenario`` and realise its external disturbance."""
    actuator = _build(ACTUATORS, scenario.actuator)
    command_delay = delay_steps(scenario.delay.command, scenario.plant_step)
    if command_delay:
        actuator = replace(actuator, command_delay_steps=command_delay)
    return Prepared(
        scenario=scenario,
        plant=_build(PLANTS, scenario.plant),
        actuator=actuator,
        command=_build(COMMANDS, scenario.command),
        disturbance=_build(DISTURBANCES, scenario.disturbance).realise(scenario.duration),
        noise=_build(NOISES, scenario.noise),
        law=design_law(scenario),
    )


def keeps_traces(scenario) -> bool:
    return getattr(scenario.output, "traces", "all") != "none"


@dataclass
class RunData:
    """One run's flattened blocks and its values packed for the kernel."""

    prepared: Prepared
    flat: list
    compiled: engine.Compiled

    def values(self, kind: str) -> list:
        lay = self.compiled.layout
        by_role = {f.role: f for f in self.flat}
        getter = {"states": "states", "params": "params", "vstates": "vector_states", "sparams": "shared_params",
                  "sints": "shared_ints", "svectors": "shared_vectors", "sstates": "shared_states",
                  "tables": "tables", "streams": "streams"}[kind]
        cache: dict[str, dict] = {}
        out = []
        for _, f, name in getattr(lay, kind):
            block = by_role[f.role].block
            if f.role not in cache:
                cache[f.role] = getattr(block, getter)()
            out.append(cache[f.role][name])
        return out


def run_data(prepared: Prepared) -> RunData:
    flat = engine.flatten(prepared.blocks())
    simulation = prepared.scenario.simulation
    return RunData(prepared, flat, engine.compiled_for(flat, simulation.integrator, simulation.fused_multiply_add))


def batch_key(data: RunData) -> str:
    """Runs with equal keys can share a kernel call: same compiled structure, plant step,
    sample ratio, step count, record decimation, command and batch-wide values."""
    s = data.prepared.scenario
    digest = hashlib.sha256(data.compiled.digest.encode())
    digest.update(json.dumps([s.plant_step, s.steps_per_sample, s.n_steps, s.output.decimate, keeps_traces(s),
                              s.command.model_dump(mode="json")], sort_keys=True).encode())
    for kind in ("sparams", "sints"):
        digest.update(np.asarray(data.values(kind), dtype=float).tobytes())
    for kind in ("svectors", "sstates"):
        for v in data.values(kind):
            digest.update(np.asarray(v, dtype=float).tobytes() + b"|")
    for v in data.values("vstates"):
        digest.update(str(np.asarray(v).size).encode() + b"|")
    return digest.hexdigest()


def _concat(vectors: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    offsets = np.zeros(len(vectors) + 1, dtype=np.int64)
    for i, v in enumerate(vectors):
        offsets[i + 1] = offsets[i] + np.asarray(v).size
    flat = np.concatenate([np.asarray(v, dtype=float).ravel() for v in vectors]) if vectors else np.zeros(0)
    return np.ascontiguousarray(flat, dtype=float), offsets


def simulate(scenario, progress: Optional[Callable[[float], None]] = None,
             prepared: Optional[Prepared] = None) -> SimulationResult:
    """Run one scenario to the end or to divergence (a batch of one).

    Parameters
    ----------
    scenario
        A validated :class:`~fsmrac_cli.config.Scenario`.
    progress
        Called with the fraction done after every chunk.
    prepared
        Reuse components already built by :func:`prepare`.
    """
    return simulate_batch([prepared or prepare(scenario)], progress)[0]


def simulate_batch(prepared: Sequence[Prepared], progress: Optional[Callable[[float], None]] = None,
                   data: Optional[Sequence[RunData]] = None, pause_at: Sequence[int] = (),
                   on_pause: Optional[Callable[["Pause"], None]] = None) -> list[SimulationResult]:
    """Run scenarios of one structure in lockstep; each result is bit-identical to the run alone.

    ``pause_at``: plant-step indices of sample instants (multiples of the steps per sample) at
    which ``on_pause`` is called with a :class:`Pause` (the kernel call is split there, which
    changes no bit of the run). Raises ValueError if their :func:`batch_key` differ.
    """
    runs = list(data) if data is not None else [run_data(p) for p in prepared]
    if len({batch_key(r) for r in runs}) > 1:
        raise ValueError("simulate_batch: the scenarios differ in structure; group them by batch_key first")
    first = runs[0]
    comp = first.compiled
    if any(p % first.prepared.scenario.steps_per_sample for p in pause_at):
        raise ValueError("simulate_batch: pause_at must be sample instants (multiples of the steps per sample)")
    lay = comp.layout
    scenario = first.prepared.scenario
    h, m = scenario.plant_step, scenario.steps_per_sample
    dt = m * h
    n_final = scenario.n_steps
    traces = keeps_traces(scenario)
    decimate = scenario.output.decimate if traces else n_final + 1
    rows_total = n_final // decimate + 1
    n_runs = len(runs)

    def per_run(kind: str) -> np.ndarray:
        out = np.zeros((n_runs, len(getattr(lay, kind))))
        for b, r in enumerate(runs):
            out[b] = r.values(kind)
        return out

    X = per_run("states")
    P = per_run("params")
    vstates = [r.values("vstates") for r in runs]
    VSO = _concat(vstates[0])[1]
    VS = np.zeros((n_runs, int(VSO[-1])))
    for b, v in enumerate(vstates):
        VS[b] = _concat(v)[0]
    SP = np.asarray(first.values("sparams"), dtype=float)
    SI = np.asarray(first.values("sints"), dtype=np.int64)
    SV, SVO = _concat(first.values("svectors"))
    SS, SSO = _concat([np.array(v, dtype=float) for v in first.values("sstates")])
    tables = [r.values("tables") for r in runs]
    n_tables = len(lay.tables)
    width = max([1] + [t.size for ts in tables for t in ts])
    TAB = np.zeros((n_tables, n_runs, width))
    TABN = np.zeros((n_tables, n_runs), dtype=np.int64)
    for b, ts in enumerate(tables):
        for i, t in enumerate(ts):
            TAB[i, b, : t.size] = t
            TABN[i, b] = t.size
    draws = [r.values("streams") for r in runs]
    n_streams = len(lay.streams)

    n_cols = len(lay.signals)
    n_weights = int(VS.shape[1] and _recorded_size(lay, vstates[0]))
    record = np.zeros((n_runs, rows_total, n_cols))
    wrecord = np.zeros((n_runs, rows_total, n_weights))
    # Touch the output pages here, not inside the kernel: on this project's VM the
    # first write to freshly mapped memory costs up to ~2 ms per MiB (host page
    # faults), which made the kernel's own timing bimodal. Same total, honest split.
    record.fill(0.0)
    wrecord.fill(0.0)
    stop = np.full(n_runs, -1, dtype=np.int64)
    reason = np.full(n_runs, -1, dtype=np.int64)
    rows = np.zeros(n_runs, dtype=np.int64)
    command_source = first.prepared.command

    started = time.perf_counter()
    kernel_seconds = 0.0
    row, n_begin = 0, 0
    chunk = CHUNK_SAMPLES * m
    stream = np.zeros((n_streams, n_runs, CHUNK_SAMPLES))
    while n_begin <= n_final:
        n_end = min(n_begin + chunk, n_final + 1)
        first_sample, last_sample = n_begin // m, (n_end - 1) // m
        count = last_sample - first_sample + 1
        times = np.arange(first_sample, last_sample + 1) * dt
        command = np.ascontiguousarray(command_source.sample(times), dtype=float)
        fill_streams(draws, stop, stream, count)
        call = time.perf_counter()
        segment = n_begin
        for cut in sorted(int(p) for p in pause_at if n_begin <= p < n_end) + [n_end]:
            if cut > segment:
                row = _call(comp, segment, cut, n_final, h, m, decimate, first_sample, row,
                            X, P, VS, VSO, SP, SI, SV, SVO, SS, SSO, TAB, TABN, command, stream, record, wrecord,
                            stop, reason, rows)
            if cut < n_end and on_pause is not None:
                on_pause(Pause(cut, n_end, X.copy(), VS.copy(), VSO, stop.copy(), lay, _advance_from(
                    comp, cut, n_end, n_final, h, m, first_sample, P, VSO, SP, SI, SV, SVO, SS.copy(), SSO, TAB,
                    TABN, command, stream, n_cols, n_weights)))
            segment = cut
        kernel_seconds += time.perf_counter() - call
        if progress is not None:
            progress(min(1.0, n_end / (n_final + 1)))
        if np.all(stop >= 0):
            break
        n_begin = n_end
    loop_seconds = time.perf_counter() - started

    info = lay.signal_info
    names = list(info)
    acc_rows = {name: i for i, (_, f, name) in enumerate(lay.states) if f.role == "met"}
    recorded = lay.recorded
    results = []
    for b, r in enumerate(runs):
        law = r.prepared.law
        n_rows = int(rows[b])
        signals = {name: record[b, :n_rows, c].copy() for c, name in enumerate(names)} if traces else {}
        vector = None
        spec = None
        if recorded is not None:
            f = recorded[1]
            spec = f.block.recorded_vector()
            local = recorded[0]
            index = [i for i, (loc, _, _) in enumerate(lay.vstates) if loc == local][0]
            vector = VS[b, VSO[index]:VSO[index + 1]].copy()
        weights = wrecord[b, :n_rows, :].copy() if (traces and spec is not None) else None
        acc = {name: float(X[b, acc_rows[name]]) for name in ACCUMULATORS}
        metrics = metrics_from(acc, vector, law.adaptive)
        for f in r.flat:  # a block may report metrics of its own from its final states
            if hasattr(f.block, "metrics"):
                own = {name: float(X[b, i]) for i, (_, g, name) in enumerate(lay.states) if g.role == f.role}
                metrics.update(f.block.metrics(own, acc["count"]))
        diverged = int(stop[b])
        results.append(SimulationResult(
            scenario=r.prepared.scenario,
            signals=signals,
            weights=weights,
            basis_labels=tuple(law.basis_labels),
            status="ok" if diverged < 0 else "diverged",
            diverged_at=None if diverged < 0 else diverged * h,
            metrics=metrics,
            design=law.report,
            kernel_seconds=kernel_seconds / n_runs,
            loop_seconds=loop_seconds / n_runs,
            signal_info=info,
            weights_info=(spec[2], spec[3]) if spec is not None else None,
            divergence_reason=comp.bound_texts[int(reason[b])] if diverged >= 0 else "",
            code_hash=comp.digest,
        ))
    return results


def _call(comp, n_begin, n_end, n_final, h, m, decimate, first_sample, row, X, P, VS, VSO, SP, SI, SV, SVO, SS,
          SSO, TAB, TABN, command, stream, record, wrecord, stop, reason, rows) -> int:
    """Groups of the widest lane count (the vectorised kernel, simulation/lanes.py), its last group
    partial if it holds PARTIAL_GROUP_RUNS runs or more, else the rest one by one through kernel_1:
    the same arithmetic per run. The inputs split along the run axis are copied to contiguous arrays,
    so each kernel compiles one signature only; the SIMD kernel's tables are transposed (lanes.py)."""
    n_runs = X.shape[0]
    wide = max(comp.kernels)
    rest = n_runs % wide
    cut = (n_runs if rest >= PARTIAL_GROUP_RUNS else n_runs - rest) if wide > 1 else 0
    if cut and comp.batch_wide and not lanes_agree(VS[:cut], VSO, stop[:cut], comp.batch_wide, wide):
        cut = 0  # a group's runs start apart in a vector the SIMD kernel keeps once a group: one by one
    shared0 = SS.copy()
    out = row
    for lanes, part in ((wide, slice(0, cut)), (1, slice(cut, n_runs))):
        if part.stop - part.start == 0:
            continue
        SS[:] = shared0
        whole = part.stop - part.start == n_runs
        tab, tabn, draws = ((TAB, TABN, stream) if whole else
                            (TAB[:, part], np.ascontiguousarray(TABN[:, part]), np.ascontiguousarray(stream[:, part])))
        # one contiguous copy: the SIMD kernel reads its tables lane-innermost, TAB[which, point, run]
        tab = np.ascontiguousarray(tab.transpose(0, 2, 1) if lanes == SIMD_LANES else tab)
        args = (n_begin, n_end, n_final, h, m, decimate, first_sample, row,
                X[part], P[part], VS[part], VSO, SP, SI, SV, SVO, SS, SSO, tab, tabn, command,
                draws, record[part], wrecord[part], stop[part], reason[part], rows[part])
        try:
            comp.ready(lanes, args)
            out = max(out, comp.kernels[lanes](*args))
        except NumbaError as error:
            if lanes == 1:
                raise
            # the SIMD rewrite made code numba cannot type (a template it does not foresee): nothing
            # ran, so this structure's batches go through kernel_1 from now on, with one note
            del comp.kernels[lanes]
            print(f"note: the SIMD batch kernel of {comp.path.name} does not compile ({type(error).__name__}); "
                  "its batches run one run after another", file=sys.stderr)
            return _call(comp, n_begin, n_end, n_final, h, m, decimate, first_sample, row, X, P, VS, VSO, SP, SI,
                         SV, SVO, SS, SSO, TAB, TABN, command, stream, record, wrecord, stop, reason, rows)
    return out


def fill_streams(draws: Sequence[list], stop: np.ndarray, stream: np.ndarray, count: int) -> None:
    """The next ``count`` values of every stream of every run still going, into ``stream[i, b, :count]``:
    in place where the stream can (``fill``, e.g. :class:`fsmrac_cli.signals.noise.Stream`), one
    generator call per stream and chunk, else from ``draw(count)`` (same values either way)."""
    for b, run in enumerate(draws):
        if stop[b] >= 0:
            continue
        for i, draw in enumerate(run):
            out = stream[i, b, :count]
            fill = getattr(draw, "fill", None)
            if fill is not None and out.flags.c_contiguous:
                fill(out)
            else:
                out[:] = draw(count)


@dataclass(frozen=True)
class Pause:
    """A batch stopped at the sample instant ``n`` (plant steps) by :func:`simulate_batch`: copies
    of the kernel's per-run states there (``X`` scalar, ``VS`` vector states at offsets ``VSO``,
    ``stop`` >= 0 for a run that stopped), and :meth:`advance`, which runs copies of a state on
    from ``n`` with the run's own exogenous inputs (command, draws, tables, batch-wide states).
    The inputs are those of the current chunk: ``advance`` reaches at most plant step ``chunk_end``."""

    n: int
    chunk_end: int
    X: np.ndarray
    VS: np.ndarray
    VSO: np.ndarray
    stop: np.ndarray
    layout: object
    _advance: Callable

    def advance(self, X: np.ndarray, VS: np.ndarray, samples: int,
                run: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """States ``X`` (B, states), ``VS`` (B, vector states) of B copies of run ``run`` advanced
        by ``samples`` samples from ``n``, with its inputs; returns new ``X``, ``VS`` and the
        stop steps (-1: none)."""
        return self._advance(np.array(X, dtype=float), np.array(VS, dtype=float), samples, run)


def _advance_from(comp, n, chunk_end, n_final, h, m, first_sample, P, VSO, SP, SI, SV, SVO, SS, SSO, TAB, TABN,
                  command, stream, n_cols, n_weights) -> Callable:
    """The kernel call of :meth:`Pause.advance`: the arguments of ``_call`` bound at instant ``n``."""
    P, TAB, TABN, stream = P.copy(), TAB.copy(), TABN.copy(), stream.copy()

    def advance(X, VS, samples, run):
        end = n + samples * m
        if end > min(chunk_end, n_final + 1):
            raise ValueError(f"Pause.advance: {samples} samples from step {n} leave the chunk or the run "
                             f"(at most step {min(chunk_end, n_final + 1)})")
        b = X.shape[0]
        pick = np.full(b, run)
        rows_out = samples * m + 2
        stop = np.full(b, -1, dtype=np.int64)
        _call(comp, n, end, n_final, h, m, 1, first_sample, 0, X, np.ascontiguousarray(P[pick]), VS, VSO, SP, SI,
              SV, SVO, SS.copy(), SSO, np.ascontiguousarray(TAB[:, pick]), np.ascontiguousarray(TABN[:, pick]),
              command, np.ascontiguousarray(stream[:, pick]), np.zeros((b, rows_out, n_cols)),
              np.zeros((b, rows_out, n_weights)), stop, np.full(b, -1, dtype=np.int64), np.zeros(b, dtype=np.int64))
        return X, VS, stop

    return advance


def _recorded_size(lay, vstates0) -> int:
    if lay.recorded is None:
        return 0
    local = lay.recorded[0]
    for i, (loc, _, _) in enumerate(lay.vstates):
        if loc == local:
            return int(np.asarray(vstates0[i]).size)
    return 0


def group_batches(items: Sequence, prepared_of: Callable, limit: int) -> list[list]:
    """Split ``items`` into groups of at most ``limit`` with equal :func:`batch_key`, in order."""
    groups: dict[str, list] = {}
    order: list[str] = []
    for item in items:
        key = batch_key(prepared_of(item))
        if key not in groups:
            groups[key] = []
            order.append(key)
        groups[key].append(item)
    out = []
    for key in order:
        members = groups[key]
        out += [members[i:i + limit] for i in range(0, len(members), limit)]
    return out


def run_identity(scenario) -> str:
    """A run's identity for resuming: what determines its traces (the scenario) and the code
    that computes them (:func:`fsmrac_cli.simulation.engine.code_identity`: fsmrac version,
    package and component sources)."""
    return hashlib.sha256((scenario.identity() + engine.code_identity()).encode()).hexdigest()


__all__ = ["CHUNK_SAMPLES", "Pause", "Prepared", "prepare", "simulate", "simulate_batch", "batch_key", "math"]
