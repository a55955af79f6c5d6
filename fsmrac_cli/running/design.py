"""The controller law of a scenario, designed in one place and once per design.

A design reads the controller's own section and a :class:`~fsmrac_cli.controllers.DesignContext`
(the actuator's dynamics, the reference model, the sample time and the plant step), built
here alone. Laws are cached on exactly that (and on the registered builders), so the checks
before a run (:mod:`.preflight`), the run itself (:func:`.runner.prepare`), the footprint of
a sweep and the analyses share one design: a sweep over seeds designs each controller once.
A law is read, never changed, by what uses it.
"""

from __future__ import annotations

import functools

from ..controllers import CONTROLLERS, ControllerLaw, DesignContext
from ..plant import ACTUATORS, PLANTS


def design_law(scenario) -> ControllerLaw:
    """The scenario's controller law (design only: nothing tabulated, nothing drawn)."""
    return _designed(CONTROLLERS.get(scenario.controller.kind), scenario.controller,
                     ACTUATORS.get(scenario.actuator.kind), scenario.actuator, scenario.reference,
                     scenario.sample_time, scenario.plant_step, reference_initial(scenario))


def reference_initial(scenario) -> tuple[float, float]:
    """``[p, phi]`` (rad/s, rad) where the reference model starts: the plant's initial state with
    ``reference: {initial: plant}``, else at rest."""
    if scenario.reference.initial != "plant":
        return (0.0, 0.0)
    state = PLANTS.get(scenario.plant.kind).build(scenario.plant).initial_state
    return (float(state[0]), float(state[1]))


@functools.lru_cache(maxsize=256)
def _designed(law_spec, controller, actuator_spec, actuator_config, reference, sample_time: float,
              plant_step: float, initial: tuple[float, float] = (0.0, 0.0)) -> ControllerLaw:
    context = DesignContext(actuator_spec.build(actuator_config), reference.omega, reference.zeta, sample_time,
                            plant_step, initial)
    return law_spec.build(controller, context)
