"""Closed-loop reference model (Gibson, Annaswamy & Lavretsky, "On adaptive control with
closed-loop reference models: transients, oscillations, and peaking", IEEE Access 1, 2013),
an option of the adaptive laws: ``closed_loop_reference: {gain: 2.0}``.

The law's reference model is fed back by the tracking error with the gain ``L = -l I``::

    x_c' = Ar x_c + Br r + l (x - x_c)            (Gibson et al.: x_m' = A_m x_m + B_m r - L e)

so the error obeys ``e' = (Ar - l I) e + B (Delta - uad)`` and the Lyapunov matrix ``P`` of
``Ar`` (3.9) still proves it (``(Ar - l I)' P + P (Ar - l I) = -R - 2 l P``): the update
rule is unchanged, with ``s = (x_m - x_c)' P B``. The nominal law's reference terms (the PD +
inversion law's ``nu_rm`` and errors) use ``x_c`` too, which gives the same error dynamics.

Sampled: the controller knows ``x`` at its samples, so the feedback ``v = l (x_m - x_c)`` is
computed at a sample and held, and the deviation ``d = x_c - x_r`` from the scenario's
reference model is stepped at every plant step by its exact zero-order hold::

    d+ = e^(Ar h) d + (int_0^h e^(Ar t) dt) v,     x_c = x_r + d,    d(0) = 0

(``x_c`` starts where the reference model starts). ``l = 0`` is the open-loop reference
model, bit for bit (tested). The tracking metrics stay measured against ``x_r`` (the
response asked for); records ``crm_reference_roll_rate``, ``crm_reference_roll_angle``.
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from ..design.models import zoh_discretise
from ..schema import Section
from ..simulation.blocks import Block, Signal


class ClosedLoopReferenceConfig(Section):
    """``closed_loop_reference: {gain: l}`` in an adaptive law's section (absent: open loop)."""

    gain: float = Field(0.0, ge=0, description="l, 1/s: the reference model's error feedback L = -l I")


class ClosedLoopReference(Block):
    """A part of the adaptive law placed after the nominal part: it rewrites ``s`` and ``u_nom``
    with ``x_c`` (see the module docstring)."""

    locals = ("ec0", "ec1", "t0", "t1")

    def __init__(self, config: ClosedLoopReferenceConfig, ar: np.ndarray, pb, k_ref, plant_step: float) -> None:
        self.config = config
        self.ad, self.bd = zoh_discretise(np.asarray(ar, dtype=float), np.eye(2), plant_step)
        self.pb = np.asarray(pb, dtype=float)
        self.k_ref = np.zeros(2)
        self.k_ref[:] = np.asarray(k_ref, dtype=float)[:2]

    def shared_params(self):
        a, b = self.ad, self.bd
        return {"a00": a[0, 0], "a01": a[0, 1], "a10": a[1, 0], "a11": a[1, 1],
                "b00": b[0, 0], "b01": b[0, 1], "b10": b[1, 0], "b11": b[1, 1]}

    def params(self):
        return {"ell": self.config.gain, "pb0": float(self.pb[0]), "pb1": float(self.pb[1]),
                "kr0": float(self.k_ref[0]), "kr1": float(self.k_ref[1])}

    def states(self):
        return {"d0": 0.0, "d1": 0.0, "v0": 0.0, "v1": 0.0}

    def code(self):
        return {
            "sample": (
                "{ec0} = {p_m} - ({z}[0] + {d0})\n"
                "{ec1} = {phi_m} - ({z}[1] + {d1})\n"
                "{s} = {ec0} * {pb0} + {ec1} * {pb1}\n"
                "{u_nom} -= {kr0} * {d0} + {kr1} * {d1}\n"
                "{v0} = {ell} * {ec0}\n"
                "{v1} = {ell} * {ec1}"
            ),
            "step_pre": (
                "{t0} = {a00} * {d0} + {a01} * {d1} + {b00} * {v0} + {b01} * {v1}\n"
                "{t1} = {a10} * {d0} + {a11} * {d1} + {b10} * {v0} + {b11} * {v1}\n"
                "{d0} = {t0}\n"
                "{d1} = {t1}"
            ),
        }

    def signals(self):
        return (
            Signal("crm_reference_roll_rate", "rad/s", "closed-loop reference model roll rate", "{z}[0] + {d0}", 22.5),
            Signal("crm_reference_roll_angle", "rad", "closed-loop reference model roll angle", "{z}[1] + {d1}", 22.6),
        )
