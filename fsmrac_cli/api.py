"""Library entry points the CLI calls: no science in cli.py, no printing here."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

from .config import Scenario
from .storage import check_writable


@dataclass
class RunOutput:
    result: object
    file: Path
    plots: list[Path] = field(default_factory=list)


def run_scenario(scenario: Scenario, out_dir: Optional[Path] = None, plots: Optional[bool] = None,
                 progress: Optional[Callable[[float], None]] = None) -> RunOutput:
    """Simulate ``scenario`` and write ``<dir>/<name>.h5`` (+ PNGs). Diverged runs are
    written too, with ``status = diverged``, never as a normal result."""
    from .simulation import simulate

    directory = Path(out_dir) if out_dir is not None else scenario.output_dir
    check_writable(directory)
    result = simulate(scenario, progress=progress)
    path = result.save(directory / f"{scenario.name}.h5")
    pngs = result.plot(directory, scenario.name) if (scenario.output.plots if plots is None else plots) else []
    return RunOutput(result, path, pngs)


def design_summary(scenario: Scenario) -> dict:
    """Gains and matrices of the scenario's controller, computed from the config."""
    from .simulation import prepare

    prepared = prepare(scenario)
    law = prepared.law
    summary = {"controller": law.kind, **law.report}
    if law.adaptive:
        summary.update(
            basis=list(law.basis_labels),
            sample_time=scenario.sample_time,
            discrete_leak_factor=law.leak_a,
            discrete_gain=law.leak_c,
        )
    return summary
