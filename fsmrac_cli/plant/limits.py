"""Aileron position and rate limits and the command transport delay, inside the actuator.

The servo of (2.6) with its physical limits (LITERATURE.md section 5; the
form of e.g. the "second-order nonlinear actuator" of flight-simulation
toolboxes)::

    uc_s  = clip(uc(t - tau_c), -L, L)                 command clipped to the travel
    du'   = wc^2 (uc_s - u) - 2 zc wc du               servo loop
    u'    = clip(du, -R, R)                            surface rate limited (valve flow)
    |u| <= L: at a stop the surface stays there and its outward rate is zero

Why it is physical: the surface cannot travel past its mechanical stops (a
position command beyond them is the stop), and the hydraulic valve passes a
finite flow, so the surface rate saturates whatever the servo error; hitting a
stop kills the motion towards it. The rate limit acts inside the RK4 stages
(``u' = clip(du)``); the stops and the rate state's own saturation (a limited
integrator: ``du`` itself never exceeds ``R``, so there is no wind-up) are
applied to the state after every plant step. Between steps the contact with a
stop is resolved to one plant step (O(h)).

The command delay ``tau_c = d h`` (a whole number of plant steps) is a ring
buffer of the held command, one entry per plant step, carried across chunks as
a vector state; before ``t = tau_c`` the servo sees 0 (nothing was commanded).

Records ``aileron_servo_command`` (rad: what the servo receives, the commanded
aileron ``aileron_command`` delayed and clipped; ``aileron`` is what it
achieves), ``aileron_rate`` (rad/s) and ``aileron_saturated`` (1 while the
surface is on a stop or at the rate limit, or the command is beyond the
travel); metrics ``saturated_fraction`` (of the plant steps) and
``peak_aileron_rate_deg_s``. With no limit and no delay the plain
:class:`~fsmrac_cli.plant.actuator_block.ActuatorBlock` is used: bit-identical runs.
"""

from __future__ import annotations

import math

import numpy as np

from ..simulation.blocks import Signal
from .actuator_block import ActuatorBlock


class LimitedActuatorBlock(ActuatorBlock):
    """(2.6) with position limit ``lim`` (rad), rate limit ``rate`` (rad/s) and a command delay."""

    locals = ("ucd", "saturated")

    def params(self):
        model = self.model
        out = super().params()
        out.update(lim=float(model.limit), rate=float(model.rate_limit))
        return out

    def states(self):
        out = super().states()
        out.update(sat_steps=0.0, peak_rate=0.0, sat_now=0.0)
        return out

    def vector_states(self):
        d = self.model.command_delay_steps
        return {"cmd_buf": np.zeros(d)} if d > 0 else {}

    def structure(self):
        return (self.model.command_delay_steps > 0,)

    def code(self):
        d = self.model.command_delay_steps
        if d > 0:
            # the slot n % d holds the command of step n - d; give it to the servo, store this step's
            read = (f"{{ucd}} = {{cmd_buf}}[{{n}} % {{cmd_buf}}.shape[0]]\n"
                    f"{{cmd_buf}}[{{n}} % {{cmd_buf}}.shape[0]] = {{uc}}\n")
        else:
            read = "{ucd} = {uc}\n"
        return {
            "accumulate": (
                "{sat_steps} += {sat_now}\n"
                "if abs({du}) > {peak_rate}:\n"
                "    {peak_rate} = abs({du})"
            ),
            "step_pre": read + (
                "{saturated} = abs({ucd}) > {lim}\n"
                "{ucd} = min(max({ucd}, -{lim}), {lim})"
            ),
            "step_post": (
                "{du} = min(max({du}, -{rate}), {rate})\n"
                "if {u} >= {lim}:\n"
                "    {u} = {lim}\n"
                "    if {du} > 0.0:\n"
                "        {du} = 0.0\n"
                "elif {u} <= -{lim}:\n"
                "    {u} = -{lim}\n"
                "    if {du} < 0.0:\n"
                "        {du} = 0.0\n"
                "{sat_now} = 1.0 if ({saturated} or abs({u}) >= {lim} or abs({du}) >= {rate}) else 0.0"
            ),
        }

    def derivatives(self):
        return {"u": "min(max({du}, -{rate}), {rate})", "du": "{w2} * ({ucd} - {u}) - {two_zw} * {du}"}

    def signals(self):
        # what the servo will use over the coming step (the delayed command, clipped to the travel):
        # read before step_pre overwrites the slot
        d = self.model.command_delay_steps
        servo = "{cmd_buf}[{n} % {cmd_buf}.shape[0]]" if d > 0 else "{uc}"
        return super().signals() + (
            Signal("aileron_servo_command", "rad", "aileron command the servo receives: delayed, clipped to the "
                   "travel", f"min(max({servo}, -{{lim}}), {{lim}})", 8.5),
            Signal("aileron_rate", "rad/s", "aileron rate u'", "{du}", 9.1),
            Signal("aileron_saturated", "1", "1 while the aileron is on a stop, at its rate limit or commanded "
                   "beyond its travel", "{sat_now}", 9.2),
        )

    def metrics(self, states: dict, steps: float) -> dict:
        """Saturation metrics from this block's final states."""
        return {"saturated_fraction": states["sat_steps"] / max(steps, 1.0),
                "peak_aileron_rate_deg_s": math.degrees(states["peak_rate"])}
