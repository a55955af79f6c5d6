"""The compiled side of the actuator (2.6): the block the engine composes into the loop.
The limited and delayed form is :class:`fsmrac_cli.plant.limits.LimitedActuatorBlock`;
the model that picks one is :class:`fsmrac_cli.plant.actuator.ActuatorModel`."""

from __future__ import annotations

from ..simulation.blocks import Block, Signal


class ActuatorBlock(Block):
    """Compiled side of (2.6): states ``u`` (rad), ``du`` (rad/s); output ``ail = u``.

    A limited or delayed actuator is another block with the same wires
    (``ail``, ``ail_rate``): e.g. ``ail = min(max(u, -lim), lim)``.
    """

    def __init__(self, model) -> None:
        """``model``: an :class:`~fsmrac_cli.plant.actuator.ActuatorModel`."""
        self.model = model

    def params(self):
        w, z = self.model.omega, self.model.zeta
        return {"w2": w * w, "two_zw": 2.0 * z * w}

    def states(self):
        return {"u": 0.0, "du": 0.0}

    def derivatives(self):
        return {"u": "{du}", "du": "{w2} * ({uc} - {u}) - {two_zw} * {du}"}

    def outputs(self):
        return {"ail": "{u}", "ail_rate": "{du}"}

    def signals(self):
        return (Signal("aileron", "rad", "actuated aileron u", "{u}", 9),)


class IdealActuatorBlock(Block):
    """Compiled side of ``actuator: {kind: ideal}``: outputs ``ail = uc`` (held over the sample),
    ``ail_rate = 0``; no state."""

    def __init__(self, model) -> None:
        self.model = model

    def outputs(self):
        return {"ail": "{uc}", "ail_rate": "0.0"}

    def signals(self):
        return (Signal("aileron", "rad", "actuated aileron u (ideal actuator: u = uc)", "{uc}", 9),)
