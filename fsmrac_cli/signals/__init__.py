"""Signal family: commands r(t), external disturbances delta_ex(t), sensor noise."""

from .commands import COMMANDS, Command
from .disturbances import DISTURBANCES, ExternalDisturbance
from .noise import NOISES, NoiseModel
from . import turbulence  # noqa: F401  (registers the dryden_roll disturbance)

__all__ = ["COMMANDS", "Command", "DISTURBANCES", "ExternalDisturbance", "NOISES", "NoiseModel"]
