"""Controller family: MFC (chapter 2), MRAC with a state basis (chapter 3) and
Fourier-series MRAC (chapter 4). Each builder turns its config into a
:class:`~.base.ControllerLaw`: the arrays the simulation kernel runs."""

from .base import CONTROLLERS, ControllerLaw, DesignContext
from . import mfc, mrac, fsmrac  # noqa: F401  (register the components)

__all__ = ["CONTROLLERS", "ControllerLaw", "DesignContext"]
