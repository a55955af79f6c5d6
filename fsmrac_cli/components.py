"""The component sections of a scenario: each field (``plant:``, ``controller:``, ...) with the
registry that knows its kinds and the section it has when a file leaves it out.

A new family of components is one registry in its package and one line here. Importing this
module also loads the plug-ins (:mod:`fsmrac_cli.plugins`).
"""

from __future__ import annotations

from typing import Optional

from . import plugins
from .controllers import CONTROLLERS
from .plant import ACTUATORS, PLANTS
from .registry import Registry
from .signals import COMMANDS, DISTURBANCES, NOISES

#: Component sections: field -> (registry, default section).
COMPONENTS: dict[str, tuple[Registry, Optional[dict]]] = {
    "plant": (PLANTS, {"kind": "delta_wing_roll"}),
    "actuator": (ACTUATORS, {"kind": "second_order"}),
    "command": (COMMANDS, {"kind": "step_sequence"}),
    "disturbance": (DISTURBANCES, {"kind": "none"}),
    "noise": (NOISES, {"kind": "none"}),
    "controller": (CONTROLLERS, None),
}

#: components of installed plug-ins (entry points ``fsmrac.components``), registered after every
#: component of the package and before any scenario is validated, in every process (docs/plugins.md)
PLUGINS = plugins.load()
