"""Roll-angle commands r(t) (rad), sampled by the controller at its sample times."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Literal

import numpy as np
from pydantic import Field

from ..registry import Registry
from ..schema import ComponentConfig, Section, deg


@dataclass(frozen=True)
class Command:
    """A command signal: ``sample(t)`` maps times (s) to roll angles (rad)."""

    sample: Callable[[np.ndarray], np.ndarray]
    label: str


class StepSequenceConfig(ComponentConfig):
    """+A for the first half of every period, -A for the second (Figure 2.9)."""

    kind: Literal["step_sequence"] = "step_sequence"
    amplitude_deg: float = 5.0
    period: float = Field(50.0, gt=0, description="s")
    delay: float = Field(0.0, description="s; shifts the sequence later in time")


class SineCommandConfig(ComponentConfig):
    """``A sin(2 pi f t + phase)``; thesis: 5 deg at 1/50 Hz (Figure 2.16)."""

    kind: Literal["sine"] = "sine"
    amplitude_deg: float = 5.0
    frequency_hz: float = Field(0.02, gt=0)
    phase_deg: float = 0.0

    def preflight(self, scenario) -> list[str]:
        """The controller samples the command: its frequency must lie below the sampling Nyquist frequency."""
        nyquist_hz = 0.5 / scenario.sample_time
        if not self.frequency_hz < nyquist_hz:
            return [f"frequency_hz: {self.frequency_hz:g} Hz is not below the controller's Nyquist frequency "
                    f"1 / (2 sample_time) = {nyquist_hz:.4g} Hz; fix: lower frequency_hz or sample_time"]
        return []


class Pulse(Section):
    """``{start: s, duration: s, value_deg: deg}``: the command is ``value_deg`` on [start, start + duration)."""

    start: float = Field(ge=0, description="s")
    duration: float = Field(gt=0, description="s")
    value_deg: float


class PulsesCommandConfig(ComponentConfig):
    """Rectangular pulses on a zero command, as in Chowdhary's wing-rock set-ups
    (LITERATURE.md section 2: r = +1 on 15-17 s, -1 on 25-27 s)."""

    kind: Literal["pulses"] = "pulses"
    pulses: tuple[Pulse, ...] = ()


class ConstantCommandConfig(ComponentConfig):
    kind: Literal["constant"] = "constant"
    value_deg: float = 0.0


def build_step_sequence(config: StepSequenceConfig) -> Command:
    amplitude, period, delay = deg(config.amplitude_deg), config.period, config.delay

    def sample(t: np.ndarray) -> np.ndarray:
        phase = np.mod(np.asarray(t, dtype=float) - delay, period)
        return np.where(phase < 0.5 * period, amplitude, -amplitude)

    return Command(sample, f"step sequence ±{config.amplitude_deg:g} deg, period {period:g} s")


def build_sine(config: SineCommandConfig) -> Command:
    amplitude, omega, phase = deg(config.amplitude_deg), 2.0 * np.pi * config.frequency_hz, deg(config.phase_deg)

    def sample(t: np.ndarray) -> np.ndarray:
        return amplitude * np.sin(omega * np.asarray(t, dtype=float) + phase)

    return Command(sample, f"sine {config.amplitude_deg:g} deg at {config.frequency_hz:g} Hz")


def build_pulses(config: PulsesCommandConfig) -> Command:
    pulses = [(p.start, p.start + p.duration, deg(p.value_deg)) for p in config.pulses]

    def sample(t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        out = np.zeros_like(t)
        for begin, end, value in pulses:  # later pulses win where they overlap
            out = np.where((t >= begin) & (t < end), value, out)
        return out

    return Command(sample, f"{len(pulses)} pulses")


def build_constant(config: ConstantCommandConfig) -> Command:
    value = deg(config.value_deg)
    return Command(lambda t: np.full(np.shape(t), value), f"constant {config.value_deg:g} deg")


COMMANDS: Registry[Command] = Registry("command")
COMMANDS.register("step_sequence", StepSequenceConfig, build_step_sequence, "±A steps, period P")
COMMANDS.register("sine", SineCommandConfig, build_sine, "sinusoidal command")
COMMANDS.register("pulses", PulsesCommandConfig, build_pulses, "rectangular pulses on a zero command")
COMMANDS.register("constant", ConstantCommandConfig, build_constant, "constant command (0 = regulation)")
