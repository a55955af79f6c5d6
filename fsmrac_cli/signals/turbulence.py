"""Dryden roll-rate turbulence, MIL-F-8785C, entering through roll damping.

The gust roll rate ``p_g`` has the MIL-F-8785C Dryden spectrum (LITERATURE.md §4)::

    H_p(s) = sigma_w sqrt(0.8 / V) (pi / (4 b))^(1/6) / (L_w^(1/3) (1 + 4 b s / (pi V)))

driven by white noise of unit one-sided spectral density, so that the one-sided
PSD of ``p_g`` is ``Phi_p(w) = |H_p(j w)|^2`` ((rad/s)^2 per rad/s, ``w >= 0``)
and ``var p_g = integral_0^inf Phi_p dw``. V is the true airspeed (ft/s), b the
span (ft), ``L_w`` and ``sigma_w`` the vertical scale length (ft) and intensity
(ft/s) from :func:`scale_and_intensity`. ``H_p`` is first order: ``p_g`` is an
Ornstein-Uhlenbeck process with time constant ``T_p = 4 b / (pi V)`` and
stationary variance ``sigma_p^2 = K pi / (2 T_p)``, ``K = H_p(0)^2``.

Realisation (exact, independent of the sample time): on the component's own grid
``Δ`` (plant time units) the process is sampled exactly, from its stationary
distribution at t = 0, by ``x[k+1] = a x[k] + sigma_p sqrt(1 - a^2) xi[k+1]``,
``a = exp(-Δ / T_p)``, with ``xi`` from the seeded ``turbulence`` stream; the
kernel interpolates the table linearly as for every tabulated disturbance.

Entry into the plant: an aircraft's roll moment from roll rate is
``L_p (p - p_g)`` (the wing feels the rate relative to the air), so the gust adds
the equivalent moment ``delta_ex = -L_p p_g`` to ``p'``; ``L_p`` is
``damping_gain`` (1/plant-time-unit, negative for a damped wing).

Nondimensional mapping: the wing-rock models are nondimensional, and no source
pairs them with a dimensional wing. One unit of the plant's time is
``time_scale_s`` physical seconds (1 for a plant written in seconds, as the
thesis's), so in plant units ``T_p' = T_p / time_scale_s`` and the rate
``p_g' = time_scale_s p_g``. V, b, altitude and the time scale are all explicit
keys of the config.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from ..caches import njit
from pydantic import Field, model_validator

from ..schema import ComponentConfig
from ..seeding import generator
from .disturbances import DISTURBANCES, ExternalDisturbance, Realiser

#: ft/s per knot (international knot, 1852 m/h; 0.3048 m/ft).
FT_S_PER_KNOT = 1852.0 / 3600.0 / 0.3048

#: MIL-F-8785C: wind speed at 20 ft (knots) for each severity.
WIND_AT_20FT_KNOTS = {"light": 15.0, "moderate": 30.0, "severe": 45.0}

#: MIL-F-8785C Figure 7 (as tabulated in JSBSim ``FGWinds.cpp``): rms turbulence
#: intensity (ft/s) against altitude (ft) for seven probabilities of exceedance.
EXCEEDANCE_ALTITUDES_FT = np.array(
    [500.0, 1750.0, 3750.0, 7500.0, 15000.0, 25000.0, 35000.0, 45000.0, 55000.0, 65000.0, 75000.0, 80000.0])
EXCEEDANCE_SIGMA_FT_S = {
    2e-1: [3.2, 2.2, 1.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    1e-1: [4.2, 3.6, 3.3, 1.6, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    1e-2: [6.6, 6.9, 7.4, 6.7, 4.6, 2.7, 0.4, 0.0, 0.0, 0.0, 0.0, 0.0],
    1e-3: [8.6, 9.6, 10.6, 10.1, 8.0, 6.6, 5.0, 4.2, 2.7, 0.0, 0.0, 0.0],
    1e-4: [11.8, 13.0, 16.0, 15.1, 11.6, 9.7, 8.1, 8.2, 7.9, 4.9, 3.2, 2.1],
    1e-5: [15.6, 17.6, 23.0, 23.6, 22.1, 20.0, 16.0, 15.1, 12.1, 7.9, 6.2, 5.1],
    1e-6: [18.7, 21.5, 28.4, 30.2, 30.7, 31.0, 25.2, 23.1, 17.5, 10.7, 8.4, 7.2],
}
#: Severity -> probability of exceedance (MIL-F-8785C 3.7.2.1; JSBSim rows 3, 4, 6).
SEVERITY_EXCEEDANCE = {"light": 1e-2, "moderate": 1e-3, "severe": 1e-5}

LOW_ALTITUDE_FT = 1000.0
HIGH_ALTITUDE_FT = 2000.0
HIGH_ALTITUDE_SCALE_FT = 1750.0


def scale_and_intensity(severity: str, altitude_ft: float) -> tuple[float, float]:
    """Vertical scale length ``L_w`` (ft) and intensity ``sigma_w`` (ft/s), MIL-F-8785C.

    Below 1000 ft: ``L_w = h``, ``sigma_w = 0.1 W20``. Above 2000 ft: ``L_w = 1750``
    ft and ``sigma_w`` from the exceedance table, linear in altitude between its
    rows. In between: linear interpolation between the 1000 ft low-altitude values
    and the 2000 ft high-altitude values (MIL-HDBK-1797; JSBSim instead blends
    towards the table value at h itself, which differs by < 0.1 ft/s here).
    """
    low_sigma = 0.1 * WIND_AT_20FT_KNOTS[severity] * FT_S_PER_KNOT
    table = np.asarray(EXCEEDANCE_SIGMA_FT_S[SEVERITY_EXCEEDANCE[severity]])

    def high_sigma(h):
        return float(np.interp(h, EXCEEDANCE_ALTITUDES_FT, table))

    h = float(altitude_ft)
    if h <= LOW_ALTITUDE_FT:
        return h, low_sigma
    if h >= HIGH_ALTITUDE_FT:
        return HIGH_ALTITUDE_SCALE_FT, high_sigma(h)
    f = (h - LOW_ALTITUDE_FT) / (HIGH_ALTITUDE_FT - LOW_ALTITUDE_FT)
    return (LOW_ALTITUDE_FT + f * (HIGH_ALTITUDE_SCALE_FT - LOW_ALTITUDE_FT),
            low_sigma + f * (high_sigma(HIGH_ALTITUDE_FT) - low_sigma))


class DrydenRollConfig(ComponentConfig):
    """``disturbance: {kind: dryden_roll, severity, altitude_ft, airspeed_ft_s, span_ft, ...}``.

    Adds ``delta_ex = -damping_gain * p_g`` (rad/s^2 in plant units) with ``p_g``
    the MIL-F-8785C Dryden roll-rate gust (see the module docstring).
    """

    kind: Literal["dryden_roll"] = "dryden_roll"
    severity: Literal["light", "moderate", "severe"] = "moderate"
    altitude_ft: float = Field(500.0, ge=10.0, description="ft above ground (the model is not defined below 10 ft)")
    airspeed_ft_s: float = Field(300.0, gt=0, description="ft/s, true airspeed V")
    span_ft: float = Field(30.0, gt=0, description="ft, wing span b")
    time_scale_s: float = Field(1.0, gt=0, description="physical seconds per unit of the plant's time")
    damping_gain: float = Field(-1.0, description="L_p, 1/plant-time-unit: delta_ex = -L_p p_g")
    grid: float = Field(1.0e-3, gt=0, description="table step, plant time units")
    seed: int = Field(1, ge=0)

    table_fields = ("grid",)

    def table_samples(self, duration: float) -> float:
        """Samples of :func:`gust_roll_rate_table` (for the memory estimate before a run)."""
        return duration / self.grid + 2

    @model_validator(mode="after")
    def _grid_resolves_filter(self):
        time_constant = filter_time_constant(self)
        if self.grid > 0.1 * time_constant:
            raise ValueError(
                f"grid: {self.grid:g} does not resolve the gust filter's time constant "
                f"{time_constant:.4g} (plant time units); fix: use grid <= {0.1 * time_constant:.3g}"
            )
        return self


def filter_time_constant(config: DrydenRollConfig) -> float:
    """``T_p = 4 b / (pi V)`` in plant time units."""
    return 4.0 * config.span_ft / (math.pi * config.airspeed_ft_s) / config.time_scale_s


@dataclass(frozen=True)
class DrydenRoll:
    """Derived parameters of the gust, physical and in plant units.

    Attributes
    ----------
    scale_length_ft, sigma_w_ft_s
        ``L_w`` (ft) and ``sigma_w`` (ft/s).
    dc_gain
        ``H_p(0)`` in rad/s per sqrt(rad/s) of white noise (physical time).
    time_constant_s
        ``T_p = 4 b / (pi V)``, physical seconds.
    sigma_p_rad_s
        Stationary rms gust roll rate, physical rad/s.
    time_scale_s, damping_gain
        As in the config.
    """

    scale_length_ft: float
    sigma_w_ft_s: float
    dc_gain: float
    time_constant_s: float
    sigma_p_rad_s: float
    time_scale_s: float
    damping_gain: float

    def psd(self, omega_rad_s):
        """One-sided ``|H_p(j w)|^2`` ((rad/s)^2 per rad/s), physical units."""
        w = np.asarray(omega_rad_s, dtype=float)
        return self.dc_gain**2 / (1.0 + (self.time_constant_s * w) ** 2)

    def moment_psd(self, omega):
        """One-sided PSD of ``delta_ex = -L_p p_g`` in plant units, per rad/(plant time unit).

        With ``t = s t'`` (s = time_scale_s) and ``p' = s p``: ``Phi'(w') = s^2 Phi(w'/s) / s``.
        """
        s = self.time_scale_s
        return self.damping_gain**2 * s * self.psd(np.asarray(omega, dtype=float) / s)


def dryden_roll(config: DrydenRollConfig) -> DrydenRoll:
    """The MIL-F-8785C H_p(s) parameters for a config."""
    scale, sigma_w = scale_and_intensity(config.severity, config.altitude_ft)
    v, b = config.airspeed_ft_s, config.span_ft
    dc_gain = sigma_w * math.sqrt(0.8 / v) * (math.pi / (4.0 * b)) ** (1.0 / 6.0) / scale ** (1.0 / 3.0)
    tau = 4.0 * b / (math.pi * v)
    return DrydenRoll(scale, sigma_w, dc_gain, tau, dc_gain * math.sqrt(math.pi / (2.0 * tau)),
                      config.time_scale_s, config.damping_gain)


def gust_roll_rate_table(config: DrydenRollConfig, duration: float) -> np.ndarray:
    """``p_g`` (rad per plant time unit) sampled exactly on ``config.grid`` over ``[0, duration]``.

    Sequential draws from the ``turbulence`` stream: the first samples never depend
    on ``duration``.
    """
    gust = dryden_roll(config)
    a = math.exp(-config.grid / filter_time_constant(config))
    sigma = gust.sigma_p_rad_s * config.time_scale_s
    length = int(math.ceil(duration / config.grid)) + 2
    xi = generator(config.seed, "turbulence").standard_normal(length)
    return _ar1(xi, a, sigma)


@njit(cache=True)
def _ar1(xi, a, sigma):
    """Exact samples of the OU process: stationary start, then ``x = a x + sigma sqrt(1-a^2) xi``."""
    out = np.empty_like(xi)
    drive = sigma * math.sqrt(1.0 - a * a)
    x = sigma * xi[0]
    out[0] = x
    for k in range(1, xi.shape[0]):
        x = a * x + drive * xi[k]
        out[k] = x
    return out


def build_dryden_roll(config: DrydenRollConfig) -> Realiser:
    gust = dryden_roll(config)

    def realise(duration: float) -> ExternalDisturbance:
        return ExternalDisturbance(config.grid, -config.damping_gain * gust_roll_rate_table(config, duration))

    return Realiser(
        realise,
        f"Dryden roll gust ({config.severity}, {config.altitude_ft:g} ft, V {config.airspeed_ft_s:g} ft/s, "
        f"b {config.span_ft:g} ft: sigma_p {gust.sigma_p_rad_s:.3g} rad/s, T_p {gust.time_constant_s:.3g} s; "
        f"L_p {config.damping_gain:g}, seed {config.seed})",
    )


DISTURBANCES.register("dryden_roll", DrydenRollConfig, build_dryden_roll,
                      "MIL-F-8785C Dryden roll-rate turbulence through roll damping")
