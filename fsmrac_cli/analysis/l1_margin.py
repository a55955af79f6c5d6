"""The L1 time-delay-margin lower bound of a scenario (``fsmrac analyze``): the plant's
wing-rock slope at the origin put into the bound of :mod:`fsmrac_cli.design.l1_margin`
(Cao & Hovakimyan; LITERATURE.md section 3), with and without the actuator."""

from __future__ import annotations

from ..running.runner import prepare
from .registry import AnalysisContext, register_analysis


def wing_rock_slope(plant, step: float = 1e-6) -> list[float]:
    """``theta = [dDelta/dp, dDelta/dphi]`` at the origin (central differences; exact for the
    linear terms, zero for the others of (2.4))."""
    d_p = (plant.moment(step, 0.0) - plant.moment(-step, 0.0)) / (2 * step)
    d_phi = (plant.moment(0.0, step) - plant.moment(0.0, -step)) / (2 * step)
    return [float(d_p), float(d_phi)]


def l1_analysis(scenario) -> dict | None:
    """The delay-margin lower bound of the scenario's controller if it offers one (capability
    ``delay_margin``), else None."""
    prepared = prepare(scenario)
    law = prepared.law
    if "delay_margin" not in law.capabilities():
        return None
    theta = wing_rock_slope(prepared.plant)
    actuator = prepared.actuator
    out = {"theta_at_origin": theta, "without_actuator": law.delay_margin(theta)}
    if not actuator.ideal:  # an ideal actuator: the bound without actuator is the one
        out["with_actuator"] = law.delay_margin(theta, (actuator.omega, actuator.zeta))
    return out


def _section(context: AnalysisContext) -> dict:
    return {"l1_delay_margin": l1_analysis(context.scenario)}


register_analysis("l1_delay_margin", _section, needs="delay_margin", order=60,
                  summary="time-delay-margin lower bound of the L1 reference system")
