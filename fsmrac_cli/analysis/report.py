"""The report of ``fsmrac analyze``: every registered analysis (:mod:`.registry`) that the
scenario's law offers what it needs, in report order. Importing an analysis module
registers it; a new one is imported here. Analyses that plug-ins register
(:mod:`.extra`) follow, under ``analyses``."""

from __future__ import annotations

from pathlib import Path
from typing import Optional, Sequence

from ..extra_analyses import run_analyses
from ..plant import ACTUATORS
from ..running import design_law
from . import design_summary, frequency, l1_margin, open_loop, run_linearisation, stability  # noqa: F401  (each registers its sections)
from .registry import AnalysisContext, applicable


def analysis_report(scenario, directory: Path, open_loop_angle_rad: Optional[float] = None,
                    open_loop_rate_rad_s: Optional[float] = None, run: Optional[Path] = None,
                    at: Sequence[float] = ()) -> dict:
    """The report sections of every applicable analysis; figures are written to ``directory``.
    ``run`` and ``at``: a run file and times for the run's linearisation (:mod:`.run_linearisation`)."""
    law = design_law(scenario)
    context = AnalysisContext(scenario, law, Path(directory), {"open_loop_angle_rad": open_loop_angle_rad,
                                                             "open_loop_rate_rad_s": open_loop_rate_rad_s,
                                                             "run": run, "at": list(at)})
    report: dict = {}
    servo = not ACTUATORS.get(scenario.actuator.kind).build(scenario.actuator).ideal
    for analysis in applicable(law, servo):
        report.update(analysis.run(context))
    skipped = [a.name for a in applicable(law) if a not in applicable(law, servo)]
    if skipped:
        report["servo_analyses"] = ("not applicable: actuator kind ideal has no dynamics, and "
                                    + ", ".join(skipped) + " are built on the servo's poles (2.6)")
    analyses = run_analyses(scenario)  # registered by plug-ins (analysis/extra.py)
    if analyses:
        report["analyses"] = analyses
    return report
