"""The design of a scenario's controller as numbers: what ``fsmrac design`` prints and the
``design`` section of ``fsmrac analyze``."""

from __future__ import annotations

from ..running import design_law
from .registry import AnalysisContext, register_analysis


def design_summary(scenario, law=None) -> dict:
    """Gains and matrices of the scenario's controller, computed from the config."""
    law = law if law is not None else design_law(scenario)
    summary = {"controller": law.kind, **law.report}
    if law.adaptive:
        summary.update(
            basis=list(law.basis_labels),
            sample_time=scenario.sample_time,
            discrete_leak_factor=law.leak_a,
            discrete_gain=law.leak_c,
        )
    return summary


def _section(context: AnalysisContext) -> dict:
    return {"design": design_summary(context.scenario, context.law)}


register_analysis("design", _section, order=10, summary="gains and matrices of the controller design")
