"""The analyses of ``fsmrac analyze``, registered like components.

Each analysis module registers its report sections with :func:`register_analysis`:
a name (the key in the report), a function of an :class:`AnalysisContext` that returns
the sections it adds, the law capability it needs (``None``: any law; else a name in
:meth:`fsmrac_cli.controllers.ControllerLaw.capabilities`, e.g. ``"adaptive"`` or
``"delay_margin"``) and its place in the report. :func:`applicable` picks those the
scenario's law offers; nothing asks a law what it is. A new analysis is a module that
registers itself, imported by :mod:`.report`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional


@dataclass(frozen=True)
class AnalysisContext:
    """What an analysis reads: the scenario, its designed law, the directory for figures and
    the command's options (``open_loop_angle_rad``, ``open_loop_rate_rad_s``)."""

    scenario: object
    law: object
    directory: Path
    options: dict = field(default_factory=dict)


@dataclass(frozen=True)
class AnalysisSpec:
    name: str
    run: Callable[[AnalysisContext], dict]
    needs: Optional[str] = None
    order: float = 100.0
    summary: str = ""
    #: built on the servo's poles (2.6): not applicable with ``actuator: {kind: ideal}``
    servo: bool = False


#: name -> spec, of every registered analysis
ANALYSES: dict[str, AnalysisSpec] = {}


def register_analysis(name: str, run: Callable[[AnalysisContext], dict], needs: Optional[str] = None,
                      order: float = 100.0, summary: str = "", servo: bool = False) -> None:
    if name in ANALYSES:
        raise ValueError(f"analysis {name!r} is already registered")
    ANALYSES[name] = AnalysisSpec(name, run, needs, order, summary, servo)


def applicable(law, servo: bool = True) -> list[AnalysisSpec]:
    """The registered analyses this law offers what they need, in report order (without a
    servo, i.e. an ideal actuator, none built on its poles)."""
    offered = law.capabilities()
    return sorted((a for a in ANALYSES.values() if (a.needs is None or a.needs in offered) and (servo or not a.servo)),
                  key=lambda a: a.order)
