"""Analyses added by plug-ins (or by code outside the package): ``fsmrac analyze`` runs
every one registered here on the scenario and puts its result in the report under
its name (JSON: ``analyses.<name>``).

``ANALYSES.register(name, Options, build, summary)``: ``Options`` is a
:class:`~fsmrac_cli.schema.ComponentConfig` with ``kind: Literal[name]`` (its
defaults are what ``analyze`` uses; ``fsmrac list analysis`` shows them) and
``build(options, scenario) -> dict`` returns numbers, texts, lists and mappings.
An analysis that raises is reported in its entry as ``{"error": ...}``; the
other parts of the report are unaffected.

The registry sits low in the house (it needs only :mod:`fsmrac_cli.registry`), so the
plug-in loader, which components import, reaches it without climbing to the analyses;
``fsmrac_cli.analysis.extra`` hands the same names on.
"""

from __future__ import annotations

from .registry import Registry

ANALYSES: Registry = Registry("analysis")


def run_analyses(scenario) -> dict:
    """``name -> result`` of every registered analysis (``{"error": text}`` for one that fails)."""
    out = {}
    for spec in sorted(ANALYSES, key=lambda s: s.name):
        try:
            out[spec.name] = spec.build(spec.config_model(), scenario)
        except Exception as exc:  # a plug-in's analysis never takes the report down
            out[spec.name] = {"error": f"{type(exc).__name__}: {exc}", "origin": spec.origin}
    return out
