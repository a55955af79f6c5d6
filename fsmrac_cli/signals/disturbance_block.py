"""The compiled side of a tabulated-plus-sinusoid external disturbance
(:class:`~fsmrac_cli.signals.disturbances.ExternalDisturbance`): what the engine composes
into the loop. A disturbance of another form gives its own block from ``kernel_block()``,
publishing the same wires (``d_t``, ``d_half``, ``d_next``: delta_ex at t, t + h/2, t + h)."""

from __future__ import annotations

import numpy as np

from ..simulation.blocks import Block, Signal


#: a sinusoidal disturbance is advanced by a rotation per half step and re-anchored every this many steps
RESYNC_STEPS = 4096


class DisturbanceBlock(Block):
    """delta_ex(t) at the RK4 stage times: the table linearly interpolated, plus
    ``A sin(w t + phase)`` advanced by a rotation of ``w h / 2`` per half step
    (no sin() per step), re-anchored exactly every :data:`RESYNC_STEPS` steps and
    at every kernel call. Publishes ``d_t`` (at t), ``d_half``, ``d_next``."""

    locals = ("d_half", "d_next")

    def __init__(self, disturbance) -> None:
        self.disturbance = disturbance

    def params(self):
        d = self.disturbance
        return {"step": float(d.table_step), "amp": float(d.sine_amplitude), "omega": float(d.sine_omega),
                "phase": float(d.sine_phase)}

    def states(self):
        return {"d_t": 0.0, "ss": 0.0, "sc": 0.0, "half_cos": 1.0, "half_sin": 0.0}

    def tables(self):
        return {"table": np.ascontiguousarray(self.disturbance.table, dtype=float)}

    def code(self):
        rotate = ("{ss}, {sc} = {ss} * {half_cos} + {sc} * {half_sin}, "
                  "{sc} * {half_cos} - {ss} * {half_sin}")
        return {
            "run_setup": (
                "{half_cos} = math.cos(0.5 * {omega} * {h})\n"
                "{half_sin} = math.sin(0.5 * {omega} * {h})\n"
                "{ss} = math.sin({omega} * ({n_begin} * {h}) + {phase})\n"
                "{sc} = math.cos({omega} * ({n_begin} * {h}) + {phase})\n"
                "{d_t} = table_value({n_begin} * {h}, {table}, {table_n}, {step}) + {amp} * {ss}"
            ),
            "step_pre": (
                "{d_half} = table_value(({n} + 0.5) * {h}, {table}, {table_n}, {step})\n"
                "{d_next} = table_value(({n} + 1) * {h}, {table}, {table_n}, {step})\n"
                "if {amp} != 0.0:\n"
                f"    {rotate}\n"
                "    {d_half} += {amp} * {ss}\n"
                f"    if ({{n}} + 1) % {RESYNC_STEPS} == 0:\n"
                "        {ss} = math.sin({omega} * (({n} + 1) * {h}) + {phase})\n"
                "        {sc} = math.cos({omega} * (({n} + 1) * {h}) + {phase})\n"
                "    else:\n"
                f"        {rotate}\n"
                "    {d_next} += {amp} * {ss}"
            ),
            "step_post": "{d_t} = {d_next}",
        }

    def provides(self):
        return {"d_t": "d_t", "d_half": "d_half", "d_next": "d_next"}

    def signals(self):
        return (Signal("gust", "rad/s^2", "external disturbance delta_ex", "{d_t}", 11),)
