"""Pure transport delays: ``delay: {measurement: s, command: s}``.

A delay is exact at plant-step resolution: it must be a whole number ``d`` of
plant steps (else a load-time error naming the nearest multiples). Each is a
ring buffer of ``d`` values written at every plant step and carried across
chunks (and, as a per-run vector state, across the runs of a batch):

- ``measurement``: the sensor samples the roll rate and angle of ``d`` plant
  steps ago (:class:`DelayedSensorBlock`); before ``t = tau`` it reads the
  initial state (the wing was at rest there). The noise and the angle integral
  (2.41) act on the delayed values; the MFC's actuator position and rate
  feedback is not delayed (they are the servo's own signals).
- ``command``: the servo receives the held command of ``d`` plant steps ago, 0
  before ``t = tau`` (:mod:`fsmrac_cli.plant.limits`).

Zero delays use the plain blocks: runs are bit-identical to having no delay.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from ..schema import Section
from .standard import SensorBlock


class DelayConfig(Section):
    """``delay: {measurement: 0.0, command: 0.0}``: seconds, whole multiples of ``plant_step``."""

    measurement: float = Field(0.0, ge=0, description="s, transport delay of the roll rate and angle measurements")
    command: float = Field(0.0, ge=0, description="s, transport delay of the aileron command")


def delay_steps(seconds: float, plant_step: float) -> int:
    """Whole plant steps of a delay (validated at load time by :func:`check_delays`)."""
    return int(round(seconds / plant_step))


#: ring buffers of each delay line: the roll rate and angle (measurement), the held command
DELAY_LINES = {"measurement": 2, "command": 1}


def delay_line_samples(delay: DelayConfig, plant_step: float) -> dict[str, float]:
    """float64 values each delay line holds (``buffers x d``), for the memory guard; float
    arithmetic, so a huge delay cannot overflow here."""
    return {name: buffers * round(getattr(delay, name) / plant_step) for name, buffers in DELAY_LINES.items()}


def check_delays(delay: DelayConfig, plant_step: float, duration: float = float("inf")) -> None:
    """Raise ValueError (with the fix) for a delay longer than the run (``duration``, s: the
    delayed signal would never arrive) or not a whole number of plant steps."""
    for name in ("measurement", "command"):
        seconds = getattr(delay, name)
        if seconds > duration:
            raise ValueError(
                f"delay.{name}: {seconds:g} s is longer than the run ({duration:g} s): the delayed signal would "
                f"never arrive; fix: use a delay of at most duration, e.g. {min(0.05, duration):g}"
            )
        ratio = seconds / plant_step
        if abs(ratio - round(ratio)) > 1e-9 * max(ratio, 1.0):
            low, high = int(ratio) * plant_step, (int(ratio) + 1) * plant_step
            raise ValueError(
                f"delay.{name}: must be a whole number of plant steps ({plant_step:g} s), got {seconds:g} s; "
                f"fix: use {low:g} or {high:g}, or a plant_step that divides it"
            )


class DelayedSensorBlock(SensorBlock):
    """The sensor of :class:`~fsmrac_cli.simulation.standard.SensorBlock` fed the roll rate and
    angle of ``d`` plant steps ago (its sample equations are the parent's, read through
    ring buffers)."""

    locals = ("p_d", "phi_d")

    def __init__(self, noise, sample_time: float, steps: int, initial_state) -> None:
        super().__init__(noise, sample_time)
        self.steps = int(steps)
        self.initial = (float(initial_state[0]), float(initial_state[1]))

    def vector_states(self):
        return {"p_buf": np.full(self.steps, self.initial[0]), "phi_buf": np.full(self.steps, self.initial[1])}

    def code(self):
        own = dict(super().code())
        # slot n % d holds the state of step n - d: read it for this sample, before this step writes it
        read = ("{p_d} = {p_buf}[{n} % {p_buf}.shape[0]]\n"
                "{phi_d} = {phi_buf}[{n} % {phi_buf}.shape[0]]\n")
        own["sample"] = read + own["sample"].replace("{p}", "{p_d}").replace("{phi}", "{phi_d}")
        write = ("{p_buf}[{n} % {p_buf}.shape[0]] = {p}\n"
                 "{phi_buf}[{n} % {phi_buf}.shape[0]] = {phi}")
        own["instant"] = (own["instant"] + "\n" + write) if own.get("instant") else write
        return own


def sensor_block(noise, scenario, initial_state) -> SensorBlock:
    """The plain sensor, or the delayed one when ``delay.measurement > 0``."""
    delay = getattr(scenario, "delay", None)
    steps = delay_steps(delay.measurement, scenario.plant_step) if delay is not None else 0
    if steps > 0:
        return DelayedSensorBlock(noise, scenario.sample_time, steps, initial_state)
    return SensorBlock(noise, scenario.sample_time)
