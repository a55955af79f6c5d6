"""Blocks of the loop that are not chosen in YAML by a family of their own: the
roll-rate sensor (noise and the fed-back angle, (2.41)), the metric accumulators
and the divergence limits.

The sensor's data come from :class:`~fsmrac_cli.signals.noise.NoiseModel`; the
equations that use them in the loop are here, once. The external disturbance is a
component's own block (:meth:`fsmrac_cli.signals.disturbances.ExternalDisturbance.kernel_block`).
"""

from __future__ import annotations

import math

from .blocks import Block, Bound, Signal
from .metrics import ACCUMULATORS


class SensorBlock(Block):
    """Sampled measurements, held between samples: ``p_m = p + n_k`` and
    ``phi_m = phi + ∫ n dt`` (the angle fed back is the integral of the measured
    rate, (2.41)), or the true ``phi`` when the noise model says so.

    A measurement delay is a block that reads ``{p}`` / ``{phi}`` through a ring
    buffer (a vector state) in ``instant`` and publishes the delayed values.
    """

    def __init__(self, noise, sample_time: float) -> None:
        self.noise, self.sample_time = noise, sample_time

    def params(self):
        return {"integrate": 1.0 if self.noise.integrate_angle else 0.0}

    def states(self):
        return {"p_m": 0.0, "phi_m": 0.0, "noise_int": 0.0}

    def streams(self):
        return {"nk": self.noise.stream(self.sample_time)}

    def code(self):
        return {"sample": (
            "{p_m} = {p} + {nk}\n"
            "{phi_m} = {phi} + {noise_int} if {integrate} != 0.0 else {phi}\n"
            "{noise_int} += {nk} * {dt}"
        )}

    def provides(self):
        return {"p_m": "p_m", "phi_m": "phi_m"}

    def signals(self):
        return (
            Signal("measured_roll_rate", "rad/s", "measured roll rate p + n, held between samples", "{p_m}", 4),
            Signal("measured_roll_angle", "rad", "fed-back roll angle (integral of measured roll rate), held", "{phi_m}", 5),
        )


class MetricsBlock(Block):
    """Accumulators of :data:`fsmrac_cli.simulation.metrics.ACCUMULATORS`, updated at every plant step.

    Command activity (issue 16; Nguyen's and Stepanyan's metrics of adaptive control,
    LITERATURE.md): the controller's command ``uc`` is held over a sample, so its rate is
    the difference quotient ``(uc_k - uc_k-1) / dt`` at a sample instant and 0 between
    (``uc_prev`` is the command of the step before; before t = 0 nothing was commanded,
    ``uc_prev = 0``). ``sum_sq_uc_rate`` weights it by ``dt / h`` (the plant steps a sample
    holds), so ``sum_sq_uc_rate / count`` is the mean square over the samples. ``uc - ail``
    is the command the actuator does not deliver (lag, limits, delay).
    """

    locals = ("error", "estimation", "uc_rate", "uc_gap")

    def states(self):
        return {**{name: 0.0 for name in ACCUMULATORS}, "uc_prev": 0.0}

    def code(self):
        return {"accumulate": (
            "{error} = {phi} - {z}[1]\n"
            "{sum_sq_error} += {error} * {error}\n"
            "if abs({error}) > {max_abs_error}:\n"
            "    {max_abs_error} = abs({error})\n"
            "{sum_sq_aileron} += {ail} * {ail}\n"
            "{estimation} = {uad} - ({delta} + {d_t})\n"
            "{sum_sq_estimation} += {estimation} * {estimation}\n"
            "{count} += 1.0\n"
            "if abs({ail}) > {max_abs_aileron}:\n"
            "    {max_abs_aileron} = abs({ail})\n"
            "if {wn2} > {max_w2}:\n"
            "    {max_w2} = {wn2}\n"
            "{uc_rate} = ({uc} - {uc_prev}) / {dt}\n"
            "{uc_prev} = {uc}\n"
            "{sum_sq_uc_rate} += {uc_rate} * {uc_rate} * ({dt} / {h})\n"
            "if abs({uc_rate}) > {max_abs_uc_rate}:\n"
            "    {max_abs_uc_rate} = abs({uc_rate})\n"
            "{uc_gap} = {uc} - {ail}\n"
            "{sum_sq_uc_gap} += {uc_gap} * {uc_gap}"
        )}


class LimitsBlock(Block):
    """Divergence bounds of the ``simulation:`` section, published as wires
    (``lim_phi`` rad, ``lim_p`` rad/s, ``lim_ail`` rad, ``lim_w2`` squared weight norm)."""

    def __init__(self, simulation) -> None:
        self.simulation = simulation

    def shared_params(self):
        s = self.simulation
        return {"max_phi": math.radians(s.max_roll_angle_deg), "max_p": math.radians(s.max_roll_rate_deg_s),
                "max_ail": math.radians(s.max_aileron_deg), "max_w2": float(s.max_weight_norm) ** 2}

    def provides(self):
        return {"lim_phi": "max_phi", "lim_p": "max_p", "lim_ail": "max_ail", "lim_w2": "max_w2"}

    def bounds(self):
        return (
            Bound("abs({phi}) <= {lim_phi}", "|roll angle| > simulation.max_roll_angle_deg (or not finite)"),
            Bound("abs({p}) <= {lim_p}", "|roll rate| > simulation.max_roll_rate_deg_s (or not finite)"),
            Bound("abs({ail}) <= {lim_ail}", "|aileron| > simulation.max_aileron_deg (or not finite)"),
        )
