"""External matched disturbance delta_ex(t) (rad/s^2, "equivalent aileron").

Every disturbance is realised before the run as an :class:`ExternalDisturbance`:
a table on its own fixed time grid (linearly interpolated by the kernel at every
RK4 stage) plus an optional exact sinusoid. The table grid never depends on the
controller sample time, so a sample-time sweep sees the same gust.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from pydantic import Field, model_validator

from ..registry import Registry
from ..schema import ComponentConfig, deg
from ..seeding import generator
from .disturbance_block import DisturbanceBlock


@dataclass(frozen=True)
class ExternalDisturbance:
    """Realised delta_ex(t) = interp(table, t) + A sin(w t + phase).

    Attributes
    ----------
    table_step
        Grid step of ``table`` (s); ``table[i]`` is the value at ``i * table_step``.
    table
        Tabulated part (rad/s^2); empty when there is none.
    sine_amplitude, sine_omega, sine_phase
        Exact sinusoidal part (rad/s^2, rad/s, rad).
    """

    table_step: float
    table: np.ndarray
    sine_amplitude: float = 0.0
    sine_omega: float = 0.0
    sine_phase: float = 0.0

    def evaluate(self, t: np.ndarray) -> np.ndarray:
        """The same interpolation the kernel does, for arrays of times (s)."""
        t = np.asarray(t, dtype=float)
        value = np.zeros_like(t)
        if self.table.size:
            x = t / self.table_step
            i = np.minimum(x.astype(np.int64), self.table.size - 1)
            upper = np.minimum(i + 1, self.table.size - 1)
            value = self.table[i] + (x - i) * (self.table[upper] - self.table[i])
            value = np.where(i >= self.table.size - 1, self.table[-1], value)
        if self.sine_amplitude != 0.0:
            value = value + self.sine_amplitude * np.sin(self.sine_omega * t + self.sine_phase)
        return value

    def kernel_block(self) -> DisturbanceBlock:
        """The block that evaluates delta_ex(t) in the loop, at the RK4 stage times."""
        return DisturbanceBlock(self)


class FilteredGustConfig(ComponentConfig):
    """Band-limited random gust (Figure 2.18): seeded white noise on a fixed grid,
    filtered, scaled so that its largest |value| over the first ``peak_window``
    seconds equals ``peak_deg``.

    The thesis says only that the gust was made "by filtering out high frequency
    content", that its "peak frequencies ... are around 1 rad/s" and that it peaks
    near +10 and -15 deg. How it was filtered is a reading (SPEC §2); ``shape``
    names the three that fit the words, each centred on ``corner`` (rad/s):

    - ``lowpass`` (default, the shipped scenarios): Butterworth low-pass of
      ``order`` with its -3 dB corner at ``corner``; spectrum flat below it.
    - ``resonant``: second-order low-pass whose power spectrum peaks at
      ``corner`` (damping ``damping``, default 0.2: an 8.1 dB peak); falls at
      -40 dB/decade above, flat (8.1 dB below the peak) far below.
    - ``bandpass``: Butterworth band-pass of ``order`` from ``corner / 2`` to
      ``2 corner`` (geometric centre ``corner``); +20 ``order`` dB/decade below.

    Scaling convention, every shape: the largest *absolute* value over the window
    is ``peak_deg`` (15 deg, the larger of the thesis's +10 / -15 deg peaks). A
    single positive scale cannot set both signed peaks, and an offset would add a
    constant gust the thesis does not describe; the sign pattern is the seed's.
    """

    kind: Literal["filtered_gust"] = "filtered_gust"
    seed: int = Field(1, ge=0)
    corner: float = Field(1.0, gt=0, description="rad/s: low-pass corner, resonant peak or band-pass centre")
    peak_deg: float = Field(15.0, ge=0)
    order: int = Field(2, ge=1, le=8, description="Butterworth order (lowpass, bandpass); resonant is second order")
    shape: Literal["lowpass", "resonant", "bandpass"] = "lowpass"
    damping: float = Field(0.2, gt=0, lt=0.7071, description="zeta of the resonant shape")
    grid: float = Field(0.01, gt=0, description="s, gust table step")
    peak_window: float = Field(50.0, gt=0, description="s, window the peak is scaled over")

    table_fields = ("grid", "peak_window")

    @model_validator(mode="after")
    def _below_nyquist(self):
        nyquist = math.pi / self.grid  # rad/s
        if not self.corner < nyquist:
            raise ValueError(
                f"disturbance.corner, disturbance.grid: corner {self.corner:g} rad/s is not below the gust grid's Nyquist frequency "
                f"pi / grid = {nyquist:g} rad/s; fix: lower corner or refine grid (e.g. grid: {math.pi / (4 * self.corner):.3g})"
            )
        return self

    def table_samples(self, duration: float) -> float:
        """Samples of :func:`gust_table` (float arithmetic: no overflow for any grid)."""
        return max(duration, self.peak_window) / self.grid + 2


class SineDisturbanceConfig(ComponentConfig):
    """``A sin(w t + phase)`` in rad/s^2 (section 4.5)."""

    kind: Literal["sine"] = "sine"
    amplitude: float = 0.2
    omega: float = Field(1.0, gt=0, description="rad/s")
    phase_deg: float = 0.0

    def preflight(self, scenario) -> list[str]:
        """The sinusoid must be resolved by the RK4 stages (half the plant step apart)."""
        nyquist = math.pi / scenario.plant_step
        if not self.omega < nyquist:
            return [f"omega: {self.omega:g} rad/s is not below the plant step's Nyquist frequency pi / plant_step = "
                    f"{nyquist:.4g} rad/s; fix: lower omega or plant_step"]
        return []


class NoDisturbanceConfig(ComponentConfig):
    kind: Literal["none"] = "none"


class Realiser:
    """Builder result: ``realise(duration)`` draws the disturbance for a run."""

    def __init__(self, realise, label: str) -> None:
        self.realise = realise
        self.label = label


def gust_table(config: FilteredGustConfig, duration: float) -> np.ndarray:
    """Gust samples (rad/s^2) on ``config.grid`` covering ``[0, max(duration, window)]``.

    The draw is sequential and the filter causal, so the first samples do not
    depend on ``duration``; the scaling uses the fixed window only.
    """
    from .filters import sosfilt

    length = int(math.ceil(max(duration, config.peak_window) / config.grid)) + 2
    white = generator(config.seed, "gust").standard_normal(length)
    filtered = sosfilt(gust_filter(config.shape, config.order, config.corner, config.damping, config.grid), white)
    window = filtered[: int(round(config.peak_window / config.grid)) + 1]
    scale = deg(config.peak_deg) / np.max(np.abs(window))
    return filtered * scale


@functools.lru_cache(maxsize=64)
def gust_filter(shape: str, order: int, corner: float, damping: float, grid: float) -> np.ndarray:
    """SOS rows of the gust filter (:class:`FilteredGustConfig`: ``corner`` in rad/s, ``grid`` in s).
    Designed once per distinct filter and reused (the runs of a seed sweep share it); not to be
    modified by callers."""
    from .filters import butterworth_sos, resonant_sos

    sample_rate_hz = 1.0 / grid
    corner_hz = corner / (2.0 * math.pi)
    if corner_hz >= 0.5 * sample_rate_hz:
        raise ValueError("corner above the gust grid's Nyquist frequency")
    if shape == "lowpass":
        return butterworth_sos(order, corner_hz, sample_rate_hz, "lowpass")
    if shape == "resonant":
        return resonant_sos(corner_hz, damping, sample_rate_hz)
    band = (corner_hz / 2.0, min(corner_hz * 2.0, 0.45 * sample_rate_hz))
    return butterworth_sos(order, band, sample_rate_hz, "bandpass")


def build_filtered_gust(config: FilteredGustConfig) -> Realiser:
    return Realiser(
        lambda duration: ExternalDisturbance(config.grid, gust_table(config, duration)),
        f"{config.shape} gust (centre {config.corner:g} rad/s, peak {config.peak_deg:g} deg, seed {config.seed})",
    )


def build_sine_disturbance(config: SineDisturbanceConfig) -> Realiser:
    realised = ExternalDisturbance(1.0, np.zeros(0), config.amplitude, config.omega, deg(config.phase_deg))
    return Realiser(lambda duration: realised, f"sine {config.amplitude:g} rad/s^2 at {config.omega:g} rad/s")


def build_no_disturbance(config: NoDisturbanceConfig) -> Realiser:
    realised = ExternalDisturbance(1.0, np.zeros(0))
    return Realiser(lambda duration: realised, "none")


DISTURBANCES: Registry[Realiser] = Registry("disturbance")
DISTURBANCES.register("filtered_gust", FilteredGustConfig, build_filtered_gust, "filtered random gust")
DISTURBANCES.register("sine", SineDisturbanceConfig, build_sine_disturbance, "sinusoidal disturbance")
DISTURBANCES.register("none", NoDisturbanceConfig, build_no_disturbance, "no external disturbance")
