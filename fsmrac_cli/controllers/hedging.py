"""Pseudo-control hedging (Johnson & Calise; LITERATURE.md section 3), an option of
the adaptive laws: ``hedging: {control_effectiveness: 1.0}``.

The law's reference model is driven by the commanded minus the achieved
pseudo-control, so that adaptation does not try to correct what the actuator
did not deliver::

    x_h' = Ar x_h + Br r - B nu_h,     nu_h = L (uc - u),     B = [1, 0]^T

(``uc`` the held command, ``u`` the actuated aileron, ``L`` the designer's
control effectiveness). ``x_h`` starts where the reference model starts and is
stepped at every plant step by the exact zero-order hold of ``(r, nu_h)`` held
over the step (``u`` at the step's start). The law then uses ``x_h`` where it
used ``x_r``: in ``s = (x_m - x_h)' P B`` and in the nominal law's reference
terms (the PD + inversion law's ``nu_rm`` and errors). The tracking metrics
stay measured against the unhedged reference model (the response asked for).
"""

from __future__ import annotations

import numpy as np
from pydantic import Field

from ..design.models import B_RIGID, zoh_discretise
from ..schema import Section
from ..simulation.blocks import Block, Signal


class HedgingConfig(Section):
    """``hedging: {control_effectiveness: 1.0}`` in an adaptive law's section (absent: no hedging)."""

    control_effectiveness: float = Field(1.0, gt=0, description="L, (rad/s^2)/rad, the designer's estimate")


class Hedging(Block):
    """A part of the adaptive law placed after the nominal part: it rewrites ``s`` and ``u_nom``
    with the hedged reference (see the module docstring)."""

    locals = ("nh", "t0", "t1")

    def __init__(self, config: HedgingConfig, ar: np.ndarray, br: np.ndarray, pb, k_ref, plant_step: float,
                 initial=(0.0, 0.0)) -> None:
        self.config = config
        self.initial = (float(initial[0]), float(initial[1]))
        inputs = np.hstack([np.asarray(br, dtype=float).reshape(2, 1), B_RIGID])
        self.ad, bd = zoh_discretise(np.asarray(ar, dtype=float), inputs, plant_step)
        self.br, self.bh = bd[:, 0], bd[:, 1]
        self.pb = np.asarray(pb, dtype=float)
        self.k_ref = np.zeros(2)
        self.k_ref[:] = np.asarray(k_ref, dtype=float)[:2]

    def shared_params(self):
        a, br, bh = self.ad, self.br, self.bh
        return {"a00": a[0, 0], "a01": a[0, 1], "a10": a[1, 0], "a11": a[1, 1], "br0": br[0], "br1": br[1],
                "bh0": bh[0], "bh1": bh[1]}

    def params(self):
        return {"L": self.config.control_effectiveness, "pb0": float(self.pb[0]), "pb1": float(self.pb[1]),
                "kr0": float(self.k_ref[0]), "kr1": float(self.k_ref[1])}

    def states(self):
        return {"zh0": self.initial[0], "zh1": self.initial[1]}

    def code(self):
        return {
            "sample": (
                "{s} = ({p_m} - {zh0}) * {pb0} + ({phi_m} - {zh1}) * {pb1}\n"
                "{u_nom} -= {kr0} * ({zh0} - {z}[0]) + {kr1} * ({zh1} - {z}[1])"
            ),
            "step_pre": (
                "{nh} = {L} * ({uc} - {ail})\n"
                "{t0} = {a00} * {zh0} + {a01} * {zh1} + {br0} * {r} - {bh0} * {nh}\n"
                "{t1} = {a10} * {zh0} + {a11} * {zh1} + {br1} * {r} - {bh1} * {nh}\n"
                "{zh0} = {t0}\n"
                "{zh1} = {t1}"
            ),
        }

    def signals(self):
        return (
            Signal("hedged_reference_roll_rate", "rad/s", "hedged reference-model roll rate", "{zh0}", 22),
            Signal("hedged_reference_roll_angle", "rad", "hedged reference-model roll angle", "{zh1}", 23),
        )
