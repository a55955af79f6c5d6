"""Python side of the simulation: build components, draw signals, call the kernel.

Signals are generated here from seeded streams, chunk by chunk, in a fixed
chunk size (so the draws never depend on anything but the scenario), and fed to
the array-only kernel of :mod:`.kernel`.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Callable, Optional

import numpy as np

from ..controllers import CONTROLLERS, ControllerLaw, DesignContext
from ..plant import ACTUATORS, PLANTS, ActuatorModel, PlantModel
from ..signals import COMMANDS, DISTURBANCES, NOISES, Command, ExternalDisturbance, NoiseModel
from .result import SIGNALS, SimulationResult

#: Controller samples per kernel call. Fixed: part of what makes traces reproducible.
CHUNK_SAMPLES = 1 << 16
#: Reference-model state size the kernel holds in registers (MFC: 4 + integral).
REFERENCE_SIZE = 5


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


def _build(registry, config, *args):
    return registry.get(config.kind).build(config, *args)


def prepare(scenario) -> Prepared:
    """Build every component of ``scenario`` and realise its external disturbance."""
    actuator = _build(ACTUATORS, scenario.actuator)
    context = DesignContext(actuator, scenario.reference.omega, scenario.reference.zeta,
                            scenario.sample_time, scenario.plant_step)
    return Prepared(
        scenario=scenario,
        plant=_build(PLANTS, scenario.plant),
        actuator=actuator,
        command=_build(COMMANDS, scenario.command),
        disturbance=_build(DISTURBANCES, scenario.disturbance).realise(scenario.duration),
        noise=_build(NOISES, scenario.noise),
        law=_build(CONTROLLERS, scenario.controller, context),
    )


def simulate(scenario, progress: Optional[Callable[[float], None]] = None,
             prepared: Optional[Prepared] = None) -> SimulationResult:
    """Run one scenario to the end or to divergence.

    Parameters
    ----------
    scenario
        A validated :class:`~fsmrac_cli.config.Scenario`.
    progress
        Called with the fraction done after every chunk.
    prepared
        Reuse components already built by :func:`prepare`.
    """
    from .kernel import ACC, HELD, RECORD_COLUMNS, run_chunk

    prep = prepared or prepare(scenario)
    law, dist = prep.law, prep.disturbance
    h, m = scenario.plant_step, scenario.steps_per_sample
    dt = m * h
    n_final = scenario.n_steps
    decimate = scenario.output.decimate
    rows = n_final // decimate + 1
    nb = max(law.n_basis, 1)

    record = np.zeros((rows, len(RECORD_COLUMNS)))
    weights = np.zeros((rows, nb))
    # Touch the output pages here, not inside the kernel: on this project's VM the
    # first write to freshly mapped memory costs up to ~2 ms per MiB (host page
    # faults), which made the kernel's own timing bimodal. Same total, honest split.
    record.fill(0.0)
    weights.fill(0.0)
    x = np.zeros(4)
    x[:2] = prep.plant.initial_state
    ref_a, ref_b, k_ref = padded_reference(law)
    z = np.zeros(REFERENCE_SIZE)
    held = np.zeros(len(HELD))
    beta = np.zeros(nb)
    adaptive = np.zeros(nb + 4 * law.n_harmonics)  # [W | cos | sin | rotation work]
    W = adaptive[:nb]
    acc = np.zeros(len(ACC))
    leak_a, leak_c = (law.leak_a, law.leak_c) if law.adaptive else (1.0, 0.0)
    table = np.ascontiguousarray(dist.table, dtype=float)
    draw_noise = prep.noise.stream(dt)
    max_angle = math.radians(scenario.simulation.max_roll_angle_deg)

    started = time.perf_counter()
    kernel_seconds = 0.0
    row, n_begin, diverged = 0, 0, -1
    chunk = CHUNK_SAMPLES * m
    while n_begin <= n_final:
        n_end = min(n_begin + chunk, n_final + 1)
        first, last = n_begin // m, (n_end - 1) // m
        times = np.arange(first, last + 1) * dt
        command = np.ascontiguousarray(prep.command.sample(times), dtype=float)
        noise = draw_noise(last - first + 1)
        call = time.perf_counter()
        diverged, row = run_chunk(
            n_begin, n_end, n_final, h, m, decimate,
            x, z, held, adaptive, nb, beta,
            command, noise, first,
            prep.plant.wing_rock, prep.actuator.omega, prep.actuator.zeta,
            table, dist.table_step, dist.sine_amplitude, dist.sine_omega, dist.sine_phase,
            ref_a, ref_b, law.k_plant, k_ref, law.k_int, law.k_cmd,
            law.basis, leak_a, leak_c, law.pb[0], law.pb[1], law.n_harmonics, law.omega0,
            prep.noise.integrate_angle, max_angle,
            record, weights, row, acc,
        )
        kernel_seconds += time.perf_counter() - call
        if progress is not None:
            progress(min(1.0, n_end / (n_final + 1)))
        if diverged >= 0:
            break
        n_begin = n_end
    loop_seconds = time.perf_counter() - started

    signals = {name: record[:row, i] for i, name in enumerate(RECORD_COLUMNS)}
    assert tuple(signals) == tuple(SIGNALS)
    status = "ok" if diverged < 0 else "diverged"
    return SimulationResult(
        scenario=scenario,
        signals=signals,
        weights=weights[:row, : law.n_basis] if law.adaptive else None,
        basis_labels=law.basis_labels,
        status=status,
        diverged_at=None if diverged < 0 else diverged * h,
        metrics=_metrics(acc, W, law),
        design=law.report,
        kernel_seconds=kernel_seconds,
        loop_seconds=loop_seconds,
    )


def padded_reference(law: ControllerLaw):
    """Reference matrices and gains zero-padded to :data:`REFERENCE_SIZE` states."""
    n = law.ref_A.shape[0]
    a = np.zeros((REFERENCE_SIZE, REFERENCE_SIZE))
    a[:n, :n] = law.ref_A
    b, k = np.zeros(REFERENCE_SIZE), np.zeros(REFERENCE_SIZE)
    b[:n], k[:n] = law.ref_B, law.k_ref
    return a, b, k


def _metrics(acc: np.ndarray, weights: np.ndarray, law: ControllerLaw) -> dict[str, float | int]:
    count = max(acc[4], 1.0)
    to_deg = 180.0 / math.pi
    metrics = {
        "rms_error_deg": math.sqrt(acc[0] / count) * to_deg,
        "max_error_deg": acc[1] * to_deg,
        "rms_aileron_deg": math.sqrt(acc[2] / count) * to_deg,
        # adaptive input vs the true matched disturbance; not defined for MFC
        "rms_estimation_error": math.sqrt(acc[3] / count) if law.adaptive else float("nan"),
        "final_weight_norm": float(np.linalg.norm(weights)) if law.adaptive else float("nan"),
        "steps": int(acc[4]),
    }
    return metrics
