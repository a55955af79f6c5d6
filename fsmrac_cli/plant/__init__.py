"""Plant family: the delta wing in roll (2.1-2.8) and its aileron actuator (2.6)."""

from .actuator import ACTUATORS, ActuatorModel
from .delta_wing import PLANTS, PlantModel, wing_rock_moment

__all__ = ["ACTUATORS", "ActuatorModel", "PLANTS", "PlantModel", "wing_rock_moment"]
