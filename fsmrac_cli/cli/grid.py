"""Commands over many runs: ``sweep`` (a grid, resumable) and ``batch`` (a CI gate of expectations)."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from .common import JsonFlag, NoProgress, SetOption, UnsetOption, with_unset, fail, print_table, number_text, sweep_footprint_text, app, plural
from .progress import CountProgress


@app.command()
def sweep(
    file: Annotated[Path, typer.Argument(metavar="FILE", help="Sweep file (base: + grid: + seeds:) or a scenario file.")],
    grid: Annotated[Optional[List[str]], typer.Option("--grid", metavar="KEY=VALUES", help="Axis KEY=V1,V2,... or KEY=logspace(a,b,n); repeatable.")] = None,
    seeds: Annotated[Optional[str], typer.Option("--seeds", metavar="SEEDS", help="Replicate every point over gust/noise seeds: 0:32, [1,2] or a count.")] = None,
    set_: SetOption = None,
    unset: UnsetOption = None,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1, metavar="N", help="Local worker processes (default: all cores).")] = None,
    scheduler: Annotated[Optional[str], typer.Option("--scheduler", metavar="ADDRESS", help="Dask scheduler address tcp://HOST:PORT.")] = None,
    out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Sweep directory (default results/sweeps/<name>).")] = None,
    max_runs: Annotated[Optional[int], typer.Option("--max-runs", min=1, metavar="N", help="Refuse sweeps of more runs (default 10000).")] = None,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Do not draw the sweep plots.")] = False,
    json_: JsonFlag = False,
    no_progress: NoProgress = False,
) -> None:
    """Run a grid of scenarios (Cartesian product of axes x seeds) in parallel, resumably."""
    set_ = with_unset(set_, unset)
    from ..errors import ConfigError, OutputError
    from ..simulation.lanes import SIMD_LANES
    from ..sweep.execute import runs_off_the_lanes
    from ..sweep.run import run_sweep
    from ..sweep.spec import load_sweep

    try:
        spec = load_sweep(file, grid, seeds, set_, out, max_runs=max_runs)
    except ConfigError as exc:
        fail(str(exc))
    if not json_:
        typer.echo(f"sweep {spec.name}: {sweep_footprint_text(spec)}", err=True)
        off_lanes = runs_off_the_lanes([run.scenario for run in spec.runs])
        if off_lanes:
            typer.echo(f"note: {plural(off_lanes, 'run')} keep the default simulation.fused_multiply_add: true, so alike "
                       "runs run one after another; with --set simulation.fused_multiply_add=false they share SIMD lanes, "
                       f"{SIMD_LANES} at a time (a 1000-run Monte Carlo of the challenge in about half the time: results/benchmarks.md), "
                       "rounded without fused multiply-adds, so the last bits differ. Setting it in the file keeps this "
                       "note away.", err=True)
    counter = CountProgress(f"sweep {spec.name}", not no_progress and not json_)
    try:
        outcome = run_sweep(spec, workers=workers, scheduler=scheduler, progress=counter, plots=not no_plots)
    except (OutputError, ConfigError) as exc:
        counter.close()
        fail(str(exc))
    except KeyboardInterrupt:
        counter.close()
        typer.echo(f"interrupted: completed runs are kept in {spec.out / 'runs'}; rerun the same command to resume",
                   err=True)
        raise typer.Exit(130)
    finally:
        counter.close()
    failed = outcome.count("failed")
    if json_:
        typer.echo(json.dumps({
            "name": spec.name, "out": str(spec.out), "runs": len(outcome.rows), "ran": outcome.ran,
            "skipped": outcome.skipped, "ok": outcome.count("ok"), "diverged": outcome.count("diverged"),
            "failed": failed, "files": [str(p) for p in outcome.files],
        }, indent=2))
    else:
        axis_keys = [a.key for a in spec.axes]
        header = [*axis_keys, "seed", "status", "diverged_at", "rms_error_deg", "max_error_deg", "rms_aileron_deg"]
        rows = [[str(r.get(k, "")) for k in axis_keys] + [
            "" if r["seed"] is None else str(r["seed"]), r["status"],
            "" if r["diverged_at"] is None else f"{r['diverged_at']:.4g}",
            number_text(r["rms_error_deg"]), number_text(r["max_error_deg"]), number_text(r["rms_aileron_deg"])]
            for r in outcome.rows]
        if len(rows) <= 60:
            print_table(f"sweep {spec.name}", header, rows)
        else:  # one row per grid point, aggregated over its seeds
            points: dict = {}
            for r in outcome.rows:
                points.setdefault(tuple(str(r.get(k, "")) for k in axis_keys), []).append(r)
            body = []
            for point, group in points.items():
                ok = [r["rms_error_deg"] for r in group if r["status"] == "ok"]
                body.append([*point, str(len(group)), str(len(ok)), str(len(group) - len(ok)),
                             number_text(sum(ok) / len(ok)) if ok else "n/a", number_text(max(ok)) if ok else "n/a"])
            print_table(f"sweep {spec.name} (per point, over seeds)",
                           [*axis_keys, "runs", "ok", "diverged/failed", "mean rms_error_deg", "max rms_error_deg"], body)
        typer.echo(f"{plural(len(outcome.rows), 'run')}: {outcome.ran} run now, {outcome.skipped} already complete; "
                   f"{outcome.count('ok')} ok, {outcome.count('diverged')} diverged, {failed} failed")
        tables = [p for p in outcome.files if p.suffix != ".png"]
        pngs = len(outcome.files) - len(tables)
        typer.echo("wrote " + ", ".join(str(p) for p in tables) + (f" and {plural(pngs, 'plot')}" if pngs else ""))
    raise typer.Exit(1 if failed else 0)


@app.command()
def batch(
    files: Annotated[List[Path], typer.Argument(metavar="FILE", help="Scenario files, each optionally with an expect: block.")],
    junit: Annotated[Optional[Path], typer.Option("--junit", metavar="FILE", help="Write a JUnit XML report here.")] = None,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1, metavar="N", help="Worker processes (default: all cores).")] = None,
    out: Annotated[Path, typer.Option("--out", metavar="DIR", help="Directory for the runs' HDF5 files.")] = Path("results/batch"),
    no_progress: NoProgress = False,
) -> None:
    """Run scenarios and check their expectations (CI gate): exit 1 if any fails."""
    from ..batch import run_batch, write_junit
    from ..config import load_scenario
    from ..errors import ConfigError, OutputError

    cases, problems = [], []
    for path in files:
        try:
            cases.append((path, load_scenario(path)))
        except ConfigError as exc:
            problems.append(str(exc))
    names = [s.name for _, s in cases]
    duplicate = next((n for n in names if names.count(n) > 1), None)
    if duplicate:
        problems.append(f"{duplicate}: two scenarios share this name and would write the same file. "
                        "Fix: give each scenario file its own name:.")
    if problems:
        fail("\n".join(problems))
    counter = CountProgress("batch", not no_progress)
    started = time.perf_counter()
    try:
        results = run_batch(cases, out, workers=workers, progress=counter)
        seconds = time.perf_counter() - started
        if junit is not None:
            write_junit(results, seconds, junit)
    except OutputError as exc:
        fail(str(exc))
    finally:
        counter.close()
    rows = [[r.scenario.name, r.row["status"], number_text(r.row["rms_error_deg"]), number_text(r.row["max_error_deg"]),
             "pass" if r.passed else "FAIL: " + "; ".join(r.failures)] for r in results]
    print_table(f"batch: {sum(r.passed for r in results)} of {len(results)} pass ({seconds:.1f} s)",
                   ["scenario", "status", "rms_error_deg", "max_error_deg", "result"], rows)
    raise typer.Exit(0 if all(r.passed for r in results) else 1)
