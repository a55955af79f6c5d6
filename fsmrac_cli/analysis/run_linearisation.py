"""The closed loop linearised about a run's state and weights (``fsmrac analyze --run FILE --at T``).

The linearisation of :mod:`.stability` is about W = 0, where the bilinear term ``W' beta(x)``
of an adaptive law vanishes: it cannot say why a law diverges once its weights have grown.
This one is generic over every law because it linearises the compiled loop itself, not a
model written per law:

1. the run's scenario (stored in its HDF5 file) is run again by the engine, which pauses at
   the sample instants nearest the requested times (:func:`~fsmrac_cli.running.runner.simulate_batch`
   with ``pause_at``); the rerun must reproduce the file's traces bit for bit;
2. at each pause the full state (every scalar and vector state of every block: plant,
   actuator, sensor, controller, weights, filters, delay lines) is ``x_k``, and the Jacobian
   ``J = dF/dx`` of the map over ``samples`` controller samples ``x_k+samples = F(x_k)`` is
   taken by central differences on copies of the state, the exogenous inputs (command,
   gust, noise draws, the batch-wide reference model) held as in the run: they cancel in
   the differences;
3. the *loop* is the set of states that act on the plant and are acted on by it (through
   any chain of ``J``'s nonzero entries, which are exactly zero where a state does not
   enter: the arithmetic is deterministic). ``J`` is block-triangular in (exogenous, loop,
   outputs), so the eigenvalues ``lambda`` of its loop block are eigenvalues of ``J``;
   ``s = ln(lambda) / (samples dt)`` are their continuous-time equivalents (1/s).

The fastest mode is the one of largest ``Re s``; it is *unstable* above
:data:`UNSTABLE_RATE`. Which states take part: participation factors
``|v_i w_i|`` (right and left eigenvectors, Perez-Arriaga, Verghese & Schweppe 1982; they are
independent of the states' units and sum to 1) and the eigenvector's own components.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import yaml

from ..config import scenario_from_dict
from ..errors import ConfigError
from ..running import runner
from ..storage import read_result
from .registry import AnalysisContext, register_analysis

#: a mode growing faster than this (1/s: doubling in about 700 s, far longer than a run) counts as
#: unstable; slower ones are marginal within the finite differences' accuracy
UNSTABLE_RATE = 1e-3
#: relative step of the central differences, of max(1, |x|)
RELATIVE_STEP = 1e-6
#: how many states of a mode are named
SHOWN = 6
#: words for the engine's roles (runner.Prepared.blocks); parts are ``<role><i>``
ROLE_WORDS = {"plant": "plant", "act": "actuator", "dist": "disturbance", "sens": "sensor", "ref": "reference",
              "ctl": "controller", "met": "metrics", "lim": "limits"}


class LinearisationError(ValueError):
    """A bad ``--run`` / ``--at``: the message names the file, the option, the value and the fix."""


@dataclass(frozen=True)
class RunFile:
    path: Path
    scenario: object
    attrs: dict
    signals: dict
    weights: object
    metrics: dict


def read_run(path: Path) -> RunFile:
    """The run file at ``path`` with its scenario validated again (:class:`LinearisationError` if not a run)."""
    path = Path(path)
    try:
        data = read_result(path)
    except (OSError, KeyError, ValueError, TypeError) as exc:
        raise LinearisationError(f"{path}: --run: not a readable fsmrac run file ({type(exc).__name__}). "
                                 "Fix: pass a .h5 written by 'fsmrac run'.") from None
    try:
        scenario = scenario_from_dict(yaml.safe_load(data["config"]), str(path))
    except (ConfigError, yaml.YAMLError, ValueError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise LinearisationError(f"{path}: --run: its stored scenario no longer validates ({first}). "
                                 "Fix: run the scenario again with 'fsmrac run' and analyse the new file.") from None
    return RunFile(path, scenario, data["attrs"], data["signals"], data["weights"], data["metrics"])


def sample_steps(run: RunFile, times: Sequence[float], samples: int) -> list[int]:
    """Plant-step indices of the sample instants nearest ``times``, checked against the run's span
    and divergence; each map's ``samples`` samples stay inside one input chunk of the engine."""
    s = run.scenario
    dt, m = s.sample_time, s.steps_per_sample
    horizon = samples * dt
    last = (s.n_steps // m - samples) * dt
    diverged = run.attrs.get("status") == "diverged"
    stop = float(run.attrs.get("diverged_at", float("nan")))
    chunk = runner.CHUNK_SAMPLES
    out = []
    for t in times:
        if not (math.isfinite(t) and 0.0 <= t <= last + 0.5 * dt):
            raise LinearisationError(
                f"{run.path}: --at {t:g}: outside the run, which can be linearised from 0 to {last:g} s "
                f"(its duration {s.duration:g} s less one {horizon:g} s sample map). Fix: choose --at between 0 and {last:g}.")
        k = int(round(t / dt))
        if diverged and (k + samples) * m >= round(stop / s.plant_step):
            limit = (math.ceil(round(stop / dt, 6) - samples) - 1) * dt
            raise LinearisationError(
                f"{run.path}: --at {t:g}: the run diverged at {stop:g} s ({run.attrs.get('divergence_reason', '')}); "
                f"its loop can be linearised up to {limit:g} s. Fix: choose --at of at most {limit:g}.")
        if k + samples > (k // chunk + 1) * chunk:
            k = (k // chunk + 1) * chunk - samples  # the map must not cross the engine's input chunk
        out.append(k * m)
    return out


def state_names(layout, VSO: np.ndarray, basis_labels: Sequence[str]) -> list[str]:
    """Readable names of the state vector ``[X, VS]``: ``plant phi``, ``controller W[3] (|p| p)``."""

    def word(flat) -> str:
        role = flat.role.rstrip("0123456789")
        base = ROLE_WORDS.get(role, role)
        return base if role == flat.role else f"{base} {type(flat.block).__name__}"

    names = [f"{word(f)} {name}" for _, f, name in layout.states]
    recorded = layout.recorded[0] if layout.recorded is not None else None
    for i, (local, f, name) in enumerate(layout.vstates):
        size = int(VSO[i + 1] - VSO[i])
        labels = list(basis_labels) if local == recorded and len(basis_labels) == size else [""] * size
        names += [f"{word(f)} {name}[{j}]" + (f" ({labels[j]})" if labels[j] else "") for j in range(size)]
    return names


def sample_jacobian(pause: runner.Pause, samples: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(x, J, F(x))``: the state at the pause, the central-difference Jacobian of the map over
    ``samples`` samples (every state, exogenous inputs held) and the unperturbed image."""
    nx = pause.X.shape[1]
    x = np.concatenate([pause.X[0], pause.VS[0]])
    n = x.size
    eps = RELATIVE_STEP * np.maximum(1.0, np.abs(x))
    batch = np.repeat(x[None, :], 2 * n + 1, axis=0)
    index = np.arange(n)
    batch[2 * index, index] = x + eps
    batch[2 * index + 1, index] = x - eps
    step = batch[2 * index, index] - batch[2 * index + 1, index]  # the perturbation as represented
    X, VS, stop = pause.advance(batch[:, :nx], batch[:, nx:], samples)
    if np.any(stop >= 0):
        raise LinearisationError("a perturbed copy of the state crossed a divergence bound within the sample map")
    image = np.hstack([X, VS])
    jacobian = (image[0:2 * n:2] - image[1:2 * n:2]).T / step[None, :]
    return x, jacobian, image[-1]


def classify(jacobian: np.ndarray, plant: Sequence[int]) -> dict[str, np.ndarray]:
    """Masks of the states: ``loop`` (act on the plant and are acted on by it), ``exogenous``
    (act on it only), ``outputs`` (acted on only) and ``inert`` (neither), through chains of
    nonzero entries of the Jacobian."""
    n = jacobian.shape[0]
    reach = (jacobian != 0.0) | np.eye(n, dtype=bool)  # reach[i, j]: j acts on i
    while True:
        wider = (reach.astype(np.int64) @ reach.astype(np.int64)) > 0
        if np.array_equal(wider, reach):
            break
        reach = wider
    plant = list(plant)
    to_plant = reach[plant].any(axis=0)
    from_plant = reach[:, plant].any(axis=1)
    return {"loop": to_plant & from_plant, "exogenous": to_plant & ~from_plant,
            "outputs": from_plant & ~to_plant, "inert": ~to_plant & ~from_plant}


def _named(values: np.ndarray, names: Sequence[str]) -> list[dict]:
    order = np.argsort(-values)[:SHOWN]
    return [{"state": names[i], "share": float(values[i])} for i in order]


def modes(jacobian: np.ndarray, names: Sequence[str], period: float) -> dict:
    """Eigenvalues of a loop Jacobian over ``period`` (s), their continuous equivalents and the fastest mode."""
    lam, right = np.linalg.eig(jacobian)
    with np.errstate(divide="ignore"):
        s = np.log(lam.astype(complex)) / period
    order = np.argsort(-s.real, kind="stable")
    lam, right, s = lam[order], right[:, order], s[order]
    try:
        left = np.linalg.inv(right)
    except np.linalg.LinAlgError:  # a defective matrix: the participation of its nearest diagonalisable one
        left = np.linalg.pinv(right)
    growth = s.real
    top = 0
    v = right[:, top]
    participation = np.abs(v * left[top, :])
    participation = participation / participation.sum()
    vector = np.abs(v) / np.max(np.abs(v))
    fastest = {
        "growth_rate_1_s": float(growth[top]),
        "frequency_hz": float(abs(s[top].imag) / (2 * math.pi)),
        "unstable": bool(growth[top] > UNSTABLE_RATE),
        "eigenvalue": complex(lam[top]),
        "participation": _named(participation, names),
        "eigenvector": _named(vector, names),
    }
    return {
        "spectral_radius": float(np.max(np.abs(lam))),
        "unstable_modes": int(np.sum(growth > UNSTABLE_RATE)),
        "fastest_mode": fastest,
        "eigenvalues_1_s": [complex(x) for x in s],
    }


def linearise_at(pause: runner.Pause, names: Sequence[str], plant: Sequence[int], period: float,
                 samples: int = 1) -> dict:
    """The report of one instant: the loop's states, its modes and the state's values there."""
    x, jacobian, _ = sample_jacobian(pause, samples)
    kinds = classify(jacobian, plant)
    loop = np.flatnonzero(kinds["loop"])
    loop_names = [names[i] for i in loop]
    out = {"loop_states": len(loop), "exogenous_states": [names[i] for i in np.flatnonzero(kinds["exogenous"])],
           "output_states": int(kinds["outputs"].sum()), "inert_states": int(kinds["inert"].sum())}
    out.update(modes(jacobian[np.ix_(loop, loop)], loop_names, period))
    out["state"] = {name: float(x[i]) for name, i in zip(loop_names, loop)}
    return out


def _first_difference(run: RunFile, result) -> str:
    """'' when the rerun reproduces the file bit for bit, else what differs first."""
    if run.attrs.get("status") != result.status:
        return f"status {run.attrs.get('status')} in the file, {result.status} now"
    if run.signals:
        pairs = [(name, run.signals[name], result.signals.get(name)) for name in sorted(run.signals)]
        if run.weights is not None:
            pairs.append(("weights", run.weights, result.weights))
        time = run.signals.get("time")
        for name, old, new in pairs:
            if new is None or np.shape(old) != np.shape(new):
                return f"signal {name} is {np.shape(old)} in the file, {np.shape(new)} now"
            same = (old == new) | (np.isnan(old) & np.isnan(new))
            if not same.all():
                row = int(np.argwhere(~same)[0][0])
                return f"signal {name} first differs at t = {time[row]:g} s" if time is not None else f"signal {name}"
        return ""
    for key, value in run.metrics.items():
        if key in result.metrics and not (value == result.metrics[key] or (value != value and result.metrics[key] != result.metrics[key])):
            return f"metric {key} is {value!r} in the file, {result.metrics[key]!r} now"
    return ""


def linearise_run(path: Path, times: Sequence[float], samples: int = 1) -> dict:
    """``fsmrac analyze --run FILE --at T...``: the loop linearised at the sample instants nearest
    ``times`` of the run in ``path``; raises :class:`LinearisationError` on bad input."""
    if not times:
        raise LinearisationError(f"{path}: --at: no time given. Fix: e.g. --at 1.0 (seconds into the run).")
    run = read_run(path)
    steps = sample_steps(run, times, samples)
    prepared = runner.prepare(run.scenario)
    data = runner.run_data(prepared)
    lay = data.compiled.layout
    names: list[str] = []
    plant = [i for i, (_, f, _) in enumerate(lay.states) if f.role == "plant"]
    period = samples * run.scenario.sample_time
    found: dict[int, dict] = {}

    def at_pause(pause: runner.Pause) -> None:
        if not names:
            names.extend(state_names(lay, pause.VSO, prepared.law.basis_labels))
        found[pause.n] = linearise_at(pause, names, plant, period, samples)

    result = runner.simulate_batch([prepared], data=[data], pause_at=sorted(set(steps)), on_pause=at_pause)[0]
    differs = _first_difference(run, result)
    stored = str(run.attrs.get("code_hash", ""))
    if differs:
        raise LinearisationError(
            f"{path}: --run: running its scenario again does not reproduce the file ({differs}; code hash "
            f"{stored[:12] or 'none'} in the file, {result.code_hash[:12]} now). Fix: run the scenario again with "
            "'fsmrac run' and analyse the new file.")
    h = run.scenario.plant_step
    return {
        "run": str(path),
        "scenario": run.scenario.name,
        "controller": run.attrs.get("controller_label", run.attrs.get("controller", "")),
        "status": run.attrs.get("status"),
        "diverged_at_s": float(run.attrs.get("diverged_at", float("nan"))),
        "reproduced": {"bit_for_bit": True, "code_hash_matches": stored == result.code_hash},
        "sample_map_s": period,
        "unstable_rate_1_s": UNSTABLE_RATE,
        "times": [{"requested_s": float(t), "time_s": n * h, **found[n]} for t, n in zip(times, steps)],
    }


def _section(context: AnalysisContext) -> dict:
    """The registered section: present when the command passes a run and times (``--run``, ``--at``)."""
    options = context.options
    if not options.get("at"):
        return {}
    return {"run_linearisation": linearise_run(options["run"], options["at"], options.get("samples", 1))}


register_analysis("run_linearisation", _section, order=90,
                  summary="the loop linearised about a run's state and weights (analyze --run FILE --at T)")
