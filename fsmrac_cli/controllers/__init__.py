"""Controller family: MFC (chapter 2), the adaptive law with its basis parts and
update rules, and its presets MRAC (chapter 3) and Fourier-series MRAC (chapter 4).
Each builder turns its config into a :class:`~.base.ControllerLaw`: a compiled
block of the closed loop (:mod:`fsmrac_cli.simulation.blocks`)."""

from .base import CONTROLLERS, ControllerLaw, DesignContext
from . import mfc, adaptive, mrac, fsmrac  # noqa: F401  (register the components)
from . import extra_bases, e_modification, projection, dead_zone, concurrent_learning, l1  # noqa: F401
from . import optimal_modification, composite, neural, gp  # noqa: F401
from .bases import BASES
from .updates import UPDATES

__all__ = ["BASES", "CONTROLLERS", "ControllerLaw", "DesignContext", "UPDATES"]
