"""Commands on one scenario or run: ``run``, ``validate``, ``design``, ``compare``."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from .common import JsonFlag, NoProgress, SetOption, UnsetOption, with_unset, fail, footprint_text, guarded, read_scenario, number_text, sweep_footprint_text, app, plural
from .progress import RunProgress


@app.command()
def run(
    file: Annotated[Path, typer.Argument(metavar="FILE", help="Scenario YAML file.")],
    set_: SetOption = None,
    unset: UnsetOption = None,
    out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Output directory (default output.dir).")] = None,
    json_: JsonFlag = False,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Do not write PNG plots.")] = False,
    no_progress: NoProgress = False,
) -> None:
    """Simulate one scenario; write HDF5 traces and plots; print the metrics."""
    set_ = with_unset(set_, unset)
    from ..api import run_scenario

    scenario = read_scenario(file, set_)
    directory = out if out is not None else scenario.output_dir
    if not json_:
        typer.echo(f"{scenario.name}: {footprint_text(scenario, directory / f'{scenario.name}.h5')}", err=True)
    progress = RunProgress(f"simulating {scenario.name}", not no_progress and not json_)
    try:
        with guarded(f"{file}: run", created=directory):
            output = run_scenario(scenario, out, plots=False if no_plots else None, progress=progress)
    finally:
        progress.close()
    result = output.result
    if json_:
        payload = {
            "status": result.status,
            "diverged_at": result.diverged_at,
            "metrics": {k: (None if math.isnan(v) else v) for k, v in result.metrics.items()},
            "file": str(output.file),
            "plots": [str(p) for p in output.plots],
        }
        typer.echo(json.dumps(payload, indent=2))
    else:
        from rich.console import Console
        from rich.table import Table

        table = Table(title=f"{scenario.name}: {scenario.controller.kind}, status {result.status}"
                      + (f" at {result.diverged_at:.4f} s" if result.diverged_at is not None else ""))
        table.add_column("metric")
        table.add_column("value", justify="right")
        for key, value in result.metrics.items():
            table.add_row(key, number_text(value))
        console = Console()
        console.print(table)
        console.print(f"wrote {output.file}" + (f" and {plural(len(output.plots), 'plot')}" if output.plots else ""))
        if not result.ok:
            console.print(f"[bold red]diverged[/] at t = {result.diverged_at:.4f} s: "
                          "the file is marked status=diverged; its metrics cover the run up to then")
    raise typer.Exit(0 if result.ok else 1)


@app.command()
def validate(
    files: Annotated[List[Path], typer.Argument(metavar="FILE", help="Scenario or sweep YAML files.")],
    set_: SetOption = None,
    unset: UnsetOption = None,
) -> None:
    """Check scenario and sweep files without running them (every check run, design, sweep make first)."""
    from ..config import load_scenario
    from ..errors import ConfigError
    from ..sweep.spec import is_sweep_path, load_sweep

    set_ = with_unset(set_, unset)
    bad = 0
    for path in files:
        try:
            if is_sweep_path(path):
                spec = load_sweep(path, overrides=set_)
                typer.echo(f"ok: {path} (sweep {spec.name}: {sweep_footprint_text(spec)})")
                continue
            scenario = load_scenario(path, set_ or [])
        except ConfigError as exc:
            bad += 1
            typer.echo(f"error: {exc}", err=True)
        else:
            typer.echo(f"ok: {path} ({scenario.name}, {scenario.controller.kind}; {footprint_text(scenario)})")
    raise typer.Exit(2 if bad else 0)


@app.command()
def design(
    file: Annotated[Path, typer.Argument(metavar="FILE", help="Scenario YAML file.")],
    set_: SetOption = None,
    unset: UnsetOption = None,
    json_: JsonFlag = False,
) -> None:
    """Print the controller design computed from the scenario (Kr, K, P, PB, ...)."""
    set_ = with_unset(set_, unset)
    from ..api import design_summary

    scenario = read_scenario(file, set_)
    with guarded(f"{file}: design"):
        summary = design_summary(scenario)
    if json_:
        typer.echo(json.dumps(summary, indent=2))
        return
    import numpy as np

    for key, value in summary.items():
        if isinstance(value, list) and value and isinstance(value[0], (list, float, int)):
            text = np.array2string(np.asarray(value), precision=6, suppress_small=False, max_line_width=110)
            typer.echo(f"{key} =\n{text}" if "\n" in text else f"{key} = {text}")
        else:
            typer.echo(f"{key} = {value}")


@app.command()
def compare(
    files: Annotated[List[Path], typer.Argument(metavar="FILE", help="Run files (.h5) to overlay.")],
    out: Annotated[Path, typer.Option("--out", metavar="FILE", help="PNG to write.")] = Path("results/compare.png"),
    title: Annotated[str, typer.Option(metavar="TEXT", help="Figure title.")] = "",
) -> None:
    """Overlay the roll angle of several runs (thesis Figures 4.6 and 4.8)."""
    from ..plotting import compare_runs
    from ..storage import check_writable, read_result
    from ..errors import OutputError

    runs, labels = [], []
    for path in files:
        try:
            runs.append(read_result(path))
        except (OSError, KeyError) as exc:
            fail(f"{path}: not a readable fsmrac run file ({exc}). Fix: pass .h5 files written by 'fsmrac run'.")
        attrs = runs[-1]["attrs"]
        labels.append(f"{attrs.get('name')}: {attrs.get('controller_label') or attrs.get('controller')}")
    try:
        check_writable(out.parent)
    except OutputError as exc:
        fail(str(exc))
    compare_runs(runs, labels, out, title)
    for label, run_ in zip(labels, runs):
        m = run_["metrics"]
        typer.echo(f"{label}: status {run_['attrs'].get('status')}, rms_error_deg {number_text(m.get('rms_error_deg'))}")
    typer.echo(f"wrote {out}")
