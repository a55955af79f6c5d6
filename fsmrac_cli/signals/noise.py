"""Roll-rate sensor noise n(t): zero-mean Gaussian, read by the controller once per sample.

The roll angle fed back is the integral of the measured roll rate (2.41), so the
noise reaches it integrated (``feedback_angle: integrated``); ``true`` feeds back
the true angle instead.

The thesis gives the noise as "Gaussian ... zero mean and 1e-4 rad/s variance"
(section 2.4) and runs at 1e-4 s, so how the noise scales with another sample
time is a reading. ``mode`` names three; all three give the same draws at
``sample_time = step`` (default 1e-4 s, the thesis's):

- ``per_sample`` (default): variance ``variance`` per controller sample. Its
  two-sided spectral density ``variance * sample_time`` grows with the sample
  time, so a sample-time sweep also sweeps the noise power.
- ``density``: fixed two-sided spectral density ``variance * step``
  ((rad/s)^2/Hz), i.e. variance ``variance * step / sample_time`` per sample,
  as a band-limited white-noise block does.
- ``fixed_rate``: one draw of variance ``variance`` every ``step`` seconds,
  held (zero-order) between draws; the controller reads the held value at its
  sample instants. The noise signal is then the same whatever the sample time,
  like the gust.

All of it happens here, where the noise is drawn: the kernel only reads one value
per controller sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Optional

import numpy as np
from pydantic import Field

from ..registry import Registry
from ..schema import ComponentConfig
from ..seeding import generator
from .normal_draws import fill_standard_normal

MODES = ("per_sample", "density", "fixed_rate")


def _integer_ratio(a: float, b: float) -> Optional[int]:
    """``a / b`` when it is an integer to 1e-9, else None."""
    q = a / b
    return int(round(q)) if round(q) >= 1 and abs(q - round(q)) < 1e-9 * max(1.0, q) else None


@dataclass(frozen=True)
class NoiseModel:
    """Noise of standard deviation ``std`` (rad/s) at ``step`` (s), stream ``seed``.

    ``mode`` is one of :data:`MODES` (module docstring); ``integrate_angle``: how
    the roll angle is fed back.
    """

    std: float
    seed: int
    integrate_angle: bool
    mode: str = "per_sample"
    step: float = 1.0e-4

    def sample_std(self, sample_time: float) -> float:
        """Standard deviation (rad/s) of what the controller reads per sample."""
        if self.mode == "density":
            return self.std * math.sqrt(self.step / sample_time)
        return self.std

    def stream(self, sample_time: Optional[float] = None) -> "Stream":
        """The noise at the next controller samples (rad/s): ``stream(n)`` returns the next n,
        ``stream.fill(out)`` writes the next ``out.size`` into ``out`` (:class:`Stream`).

        Draws are sequential, so the values never depend on how the run is chunked.
        ``sample_time`` (s) is needed by ``density`` and ``fixed_rate``.
        """
        if self.std == 0.0:
            return Stream()
        rng = generator(self.seed, "noise")
        if self.mode == "per_sample" or (sample_time is not None and self.mode == "fixed_rate"
                                         and _integer_ratio(sample_time, self.step) == 1):
            return GaussianStream(rng, self.std)
        if sample_time is None:
            raise ValueError(f"noise mode {self.mode!r} needs the controller sample time")
        if self.mode == "density":
            return GaussianStream(rng, self.sample_std(sample_time))
        return HeldStream(rng, self.std, sample_time, self.step)


class Stream:
    """A sequence of values drawn in order (here: zeros). ``stream(n)`` returns the next n;
    ``stream.fill(out)`` writes the next ``out.size`` into ``out``, a C-contiguous float64
    array, with no temporary: a batch draws every run's values straight into its buffer.
    Any cut of the sequence into calls of either kind gives the same values, bit for bit."""

    def __call__(self, n: int) -> np.ndarray:
        out = np.empty(n)
        self.fill(out)
        return out

    def fill(self, out: np.ndarray) -> None:
        out.fill(0.0)


class GaussianStream(Stream):
    """``std * xi``, ``xi`` standard normal from ``rng``: one compiled loop per fill, in place
    (``std * rng.standard_normal(n)``, the same draws (:mod:`.normal_draws`) rounded alike: one
    multiplication)."""

    def __init__(self, rng: np.random.Generator, std: float) -> None:
        self.rng, self.std = rng, float(std)

    def fill(self, out: np.ndarray) -> None:
        fill_standard_normal(self.rng, out)
        np.multiply(out, self.std, out=out)


class HeldStream(Stream):
    """``fixed_rate``: draws every ``step`` s, held; read at ``k * sample_time``."""

    def __init__(self, rng: np.random.Generator, std: float, sample_time: float, step: float) -> None:
        self.rng, self.std, self.sample_time, self.step = rng, std, sample_time, step
        self.slower, self.faster = _integer_ratio(sample_time, step), _integer_ratio(step, sample_time)
        self.k, self.drawn, self.last = 0, 0, 0.0

    def fill(self, out: np.ndarray) -> None:
        n = out.size
        if n == 0:
            return
        k = self.k + np.arange(n, dtype=np.int64)
        if self.slower is not None:
            index = k * self.slower
        elif self.faster is not None:
            index = k // self.faster
        else:
            index = np.floor(k * (self.sample_time / self.step) + 1e-9).astype(np.int64)
        # the draws cover indices [drawn, index[-1]]; index[0] >= drawn - 1 (the held one)
        fresh = np.empty(int(index[-1]) + 1 - self.drawn)
        fill_standard_normal(self.rng, fresh)
        np.multiply(fresh, self.std, out=fresh)  # std * rng.standard_normal(...), rounded alike
        values = np.concatenate([[self.last], fresh])
        out[:] = values[index - (self.drawn - 1)]
        if fresh.size:
            self.last = float(fresh[-1])
        self.drawn = int(index[-1]) + 1
        self.k += n


class GaussianNoiseConfig(ComponentConfig):
    """``noise: {kind: gaussian, variance: 1.0e-4, seed: 2, mode: per_sample, step: 1.0e-4}``.

    ``variance`` in (rad/s)^2 per draw; ``mode`` and ``step`` (s): how the noise
    scales with the controller sample time (module docstring).
    """

    kind: Literal["gaussian"] = "gaussian"
    variance: float = Field(1.0e-4, ge=0)
    seed: int = Field(2, ge=0)
    feedback_angle: Literal["integrated", "true"] = "integrated"
    mode: Literal["per_sample", "density", "fixed_rate"] = "per_sample"
    step: float = Field(1.0e-4, gt=0, description="s: sample time of `variance` (density), draw period (fixed_rate)")


class NoNoiseConfig(ComponentConfig):
    kind: Literal["none"] = "none"


def build_gaussian(config: GaussianNoiseConfig) -> NoiseModel:
    return NoiseModel(math.sqrt(config.variance), config.seed, config.feedback_angle == "integrated",
                      config.mode, config.step)


def build_no_noise(config: NoNoiseConfig) -> NoiseModel:
    return NoiseModel(0.0, 0, True)


NOISES: Registry[NoiseModel] = Registry("noise")
NOISES.register("gaussian", GaussianNoiseConfig, build_gaussian, "Gaussian roll-rate noise")
NOISES.register("none", NoNoiseConfig, build_no_noise, "no sensor noise")
