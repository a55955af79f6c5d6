"""Command-line interface. Thin: parse, call :mod:`fsmrac_cli.api`, print.

Exit codes: 0 ok, 1 a run diverged (or an expectation failed), 2 bad input.
Heavy modules (numba, scipy, python-control, matplotlib, h5py) are imported
inside the commands that need them, so ``fsmrac --help`` stays fast.
"""

from __future__ import annotations

import contextlib
import json
import math
import sys
import time
from pathlib import Path
from typing import Annotated, List, Optional

import typer

app = typer.Typer(add_completion=False, no_args_is_help=True, rich_markup_mode=None,
                  help="Fourier-series MRAC experiment tool: scenarios, simulation, traces, plots.")

def _plain_argument_type(display_type):
    """Arguments with a metavar (``FILE``) are shown as that, not ``FILE <list[Path]>``."""

    def display(self, ctx):
        return "" if self.metavar else display_type(self, ctx)

    return display


typer.core.TyperArgument.display_type = _plain_argument_type(typer.core.TyperArgument.display_type)


def _version(value: bool) -> None:
    if value:
        from . import __version__

        typer.echo(f"fsmrac {__version__}")
        raise typer.Exit(0)


@app.callback()
def _main(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                          help="Print the version and exit.")] = False,
) -> None:
    """Fourier-series MRAC experiment tool: scenarios, simulation, traces, plots."""


SetOption = Annotated[Optional[List[str]], typer.Option("--set", metavar="KEY=VALUE", help="Override a scenario key: KEY=VALUE (YAML value), repeatable.")]
NoProgress = Annotated[bool, typer.Option("--no-progress", help="Never show a progress bar.")]
JsonFlag = Annotated[bool, typer.Option("--json", help="Print a JSON object instead of a table.")]


def _fail(message: str, code: int = 2) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


@contextlib.contextmanager
def _guard(label: str, created: Optional[Path] = None):
    """Every failure after validation ends as one message and exit 2, never a traceback;
    ``created`` (a directory this command made) is removed again if it stayed empty."""
    from .config import short
    from .errors import FsmracError

    existed = created is None or created.exists()
    try:
        yield
    except (FsmracError, MemoryError, ValueError, ArithmeticError, OSError) as exc:
        if not existed:
            with contextlib.suppress(OSError):
                created.rmdir()
        if isinstance(exc, FsmracError):
            _fail(str(exc))
        if isinstance(exc, MemoryError):
            _fail(f"{label}: out of memory. Fix: lower limits.memory_mb so that validation refuses such runs, "
                  "raise output.decimate or shorten duration.")
        text = str(exc) if len(str(exc)) <= 160 else str(exc)[:160] + "..."
        _fail(f"{label}: failed after validation ({type(exc).__name__}: {text}). Fix: this input passed every check "
              "but cannot be run; check its extreme values (and please report it).")


def _sweep_footprint_text(spec) -> str:
    """What a sweep will hold (the largest run) and write (all runs), before it starts."""
    from .config import _build_law, footprint, size_text

    laws: dict = {}
    largest, written = 0.0, 0.0
    for run in spec.runs:
        s = run.scenario
        key = (s.controller, s.actuator, s.reference, s.sample_time, s.plant_step)
        if key not in laws:
            laws[key] = _build_law(s)
        f = footprint(s, laws[key])
        largest, written = max(largest, f["memory_bytes"]), written + f["file_bytes"]
    return (f"{plural(len(spec.runs), 'run')}; the largest keeps about {size_text(largest)} in memory; all together write "
            f"about {size_text(written)} to {spec.out / 'runs'}")


def _footprint_text(scenario, file: Optional[Path] = None) -> str:
    from .config import footprint, size_text

    f = footprint(scenario)
    where = f" to {file}" if file is not None else ""
    return (f"{f['steps']:.0f} plant steps; keeps {f['rows']} rows x {f['columns']} columns "
            f"(about {size_text(f['memory_bytes'])} in memory) and writes about {size_text(f['file_bytes'])}{where}")


def _load(path: Path, overrides=None):
    from .config import load_scenario
    from .errors import ConfigError

    try:
        return load_scenario(path, overrides or [])
    except ConfigError as exc:
        _fail(str(exc))


class _Progress:
    """A rich bar that appears only after one second, only on a TTY."""

    def __init__(self, label: str, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.label = label
        self.started = time.perf_counter()
        self.bar = None
        self.task = None

    def __call__(self, fraction: float) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            if time.perf_counter() - self.started < 1.0:
                return
            from rich.progress import Progress

            self.bar = Progress(transient=True)
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=1.0)
        self.bar.update(self.task, completed=fraction)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def plural(count: int, noun: str) -> str:
    """``plural(1, "plot")`` -> ``"1 plot"``, ``plural(3, "plot")`` -> ``"3 plots"``."""
    return f"{count} {noun}" if count == 1 else f"{count} {noun}s"


def _number(value: float) -> str:
    return "n/a" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.6g}"


@app.command()
def run(
    file: Annotated[Path, typer.Argument(metavar="FILE", help="Scenario YAML file.")],
    set_: SetOption = None,
    out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Output directory (default output.dir).")] = None,
    json_: JsonFlag = False,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Do not write PNG plots.")] = False,
    no_progress: NoProgress = False,
) -> None:
    """Simulate one scenario; write HDF5 traces and plots; print the metrics."""
    from .api import run_scenario

    scenario = _load(file, set_)
    directory = out if out is not None else scenario.output_dir
    if not json_:
        typer.echo(f"{scenario.name}: {_footprint_text(scenario, directory / f'{scenario.name}.h5')}", err=True)
    progress = _Progress(f"simulating {scenario.name}", not no_progress and not json_)
    try:
        with _guard(f"{file}: run", created=directory):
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
            table.add_row(key, _number(value))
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
) -> None:
    """Check scenario and sweep files without running them (every check run, design, sweep make first)."""
    from .config import _read_yaml, load_scenario
    from .errors import ConfigError
    from .sweep.spec import is_sweep_file, load_sweep

    bad = 0
    for path in files:
        try:
            if is_sweep_file(_read_yaml(path, path)):
                spec = load_sweep(path, overrides=set_)
                typer.echo(f"ok: {path} (sweep {spec.name}: {_sweep_footprint_text(spec)})")
                continue
            scenario = load_scenario(path, set_ or [])
        except ConfigError as exc:
            bad += 1
            typer.echo(f"error: {exc}", err=True)
        else:
            typer.echo(f"ok: {path} ({scenario.name}, {scenario.controller.kind}; {_footprint_text(scenario)})")
    raise typer.Exit(2 if bad else 0)


@app.command()
def design(
    file: Annotated[Path, typer.Argument(metavar="FILE", help="Scenario YAML file.")],
    set_: SetOption = None,
    json_: JsonFlag = False,
) -> None:
    """Print the controller design computed from the scenario (Kr, K, P, PB, ...)."""
    from .api import design_summary

    scenario = _load(file, set_)
    with _guard(f"{file}: design"):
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
    from .plotting import compare_runs
    from .storage import check_writable, read_result
    from .errors import OutputError

    runs, labels = [], []
    for path in files:
        try:
            runs.append(read_result(path))
        except (OSError, KeyError) as exc:
            _fail(f"{path}: not a readable fsmrac run file ({exc}). Fix: pass .h5 files written by 'fsmrac run'.")
        attrs = runs[-1]["attrs"]
        labels.append(f"{attrs.get('name')}: {attrs.get('controller_label') or attrs.get('controller')}")
    try:
        check_writable(out.parent)
    except OutputError as exc:
        _fail(str(exc))
    compare_runs(runs, labels, out, title)
    for label, run_ in zip(labels, runs):
        m = run_["metrics"]
        typer.echo(f"{label}: status {run_['attrs'].get('status')}, rms_error_deg {_number(m.get('rms_error_deg'))}")
    typer.echo(f"wrote {out}")


class _Counter:
    """A rich bar with counts and ETA for many runs, only on a TTY."""

    def __init__(self, label: str, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.label = label
        self.bar = None

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled:
            return
        if self.bar is None:
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

            self.bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                                TimeRemainingColumn(), transient=True)
            self.bar.start()
            self.task = self.bar.add_task(self.label, total=total)
        self.bar.update(self.task, completed=done, total=total)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()


def _metrics_table(title: str, header: list[str], rows: list[list[str]]):
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    for name in header:
        table.add_column(name, justify="right" if name not in ("status", "file", "scenario", "result") else "left")
    for row in rows:
        table.add_row(*row)
    Console(width=None if sys.stdout.isatty() else 160).print(table)


@app.command()
def sweep(
    file: Annotated[Path, typer.Argument(metavar="FILE", help="Sweep file (base: + grid: + seeds:) or a scenario file.")],
    grid: Annotated[Optional[List[str]], typer.Option("--grid", metavar="KEY=VALUES", help="Axis KEY=V1,V2,... or KEY=logspace(a,b,n); repeatable.")] = None,
    seeds: Annotated[Optional[str], typer.Option("--seeds", metavar="SEEDS", help="Replicate every point over gust/noise seeds: 0:32, [1,2] or a count.")] = None,
    set_: SetOption = None,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1, metavar="N", help="Local worker processes (default: all cores).")] = None,
    scheduler: Annotated[Optional[str], typer.Option("--scheduler", metavar="ADDRESS", help="Dask scheduler address tcp://HOST:PORT.")] = None,
    out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Sweep directory (default results/sweeps/<name>).")] = None,
    max_runs: Annotated[Optional[int], typer.Option("--max-runs", min=1, metavar="N", help="Refuse sweeps of more runs (default 10000).")] = None,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Do not draw the sweep plots.")] = False,
    json_: JsonFlag = False,
    no_progress: NoProgress = False,
) -> None:
    """Run a grid of scenarios (Cartesian product of axes x seeds) in parallel, resumably."""
    from .errors import ConfigError, OutputError
    from .sweep.run import run_sweep
    from .sweep.spec import load_sweep

    try:
        spec = load_sweep(file, grid, seeds, set_, out, max_runs=max_runs)
    except ConfigError as exc:
        _fail(str(exc))
    if not json_:
        typer.echo(f"sweep {spec.name}: {_sweep_footprint_text(spec)}", err=True)
    counter = _Counter(f"sweep {spec.name}", not no_progress and not json_)
    try:
        outcome = run_sweep(spec, workers=workers, scheduler=scheduler, progress=counter, plots=not no_plots)
    except (OutputError, ConfigError) as exc:
        counter.close()
        _fail(str(exc))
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
            _number(r["rms_error_deg"]), _number(r["max_error_deg"]), _number(r["rms_aileron_deg"])]
            for r in outcome.rows]
        if len(rows) <= 60:
            _metrics_table(f"sweep {spec.name}", header, rows)
        else:  # one row per grid point, aggregated over its seeds
            points: dict = {}
            for r in outcome.rows:
                points.setdefault(tuple(str(r.get(k, "")) for k in axis_keys), []).append(r)
            body = []
            for point, group in points.items():
                ok = [r["rms_error_deg"] for r in group if r["status"] == "ok"]
                body.append([*point, str(len(group)), str(len(ok)), str(len(group) - len(ok)),
                             _number(sum(ok) / len(ok)) if ok else "n/a", _number(max(ok)) if ok else "n/a"])
            _metrics_table(f"sweep {spec.name} (per point, over seeds)",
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
    from .batch import run_batch, write_junit
    from .config import load_scenario
    from .errors import ConfigError, OutputError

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
        _fail("\n".join(problems))
    counter = _Counter("batch", not no_progress)
    started = time.perf_counter()
    try:
        results = run_batch(cases, out, workers=workers, progress=counter)
        seconds = time.perf_counter() - started
        if junit is not None:
            write_junit(results, seconds, junit)
    except OutputError as exc:
        _fail(str(exc))
    finally:
        counter.close()
    rows = [[r.scenario.name, r.row["status"], _number(r.row["rms_error_deg"]), _number(r.row["max_error_deg"]),
             "pass" if r.passed else "FAIL: " + "; ".join(r.failures)] for r in results]
    _metrics_table(f"batch: {sum(r.passed for r in results)} of {len(results)} pass ({seconds:.1f} s)",
                   ["scenario", "status", "rms_error_deg", "max_error_deg", "result"], rows)
    raise typer.Exit(0 if all(r.passed for r in results) else 1)


def _jsonable(value):
    if isinstance(value, complex):
        return [value.real, value.imag]
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items() if not k.startswith("_")}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    return value


def _print_tree(data, indent: int = 0) -> None:
    pad = "  " * indent
    for key, value in data.items():
        if key.startswith("_"):
            continue
        if isinstance(value, dict):
            typer.echo(f"{pad}{key}:")
            _print_tree(value, indent + 1)
        elif isinstance(value, list) and value and isinstance(value[0], complex):
            typer.echo(f"{pad}{key}: " + ", ".join(f"{v.real:.6g}{v.imag:+.6g}j" for v in value))
        elif isinstance(value, list) and value and isinstance(value[0], list):
            typer.echo(f"{pad}{key}: " + "; ".join("[" + ", ".join(f"{x:.6g}" for x in row) + "]" for row in value))
        elif isinstance(value, list):
            typer.echo(f"{pad}{key}: [" + ", ".join(f"{x:.6g}" if isinstance(x, float) else str(x) for x in value) + "]")
        elif isinstance(value, float):
            typer.echo(f"{pad}{key}: {value:.6g}")
        else:
            typer.echo(f"{pad}{key}: {value}")


@app.command()
def analyze(
    file: Annotated[Path, typer.Argument(metavar="FILE", help="Scenario YAML file.")],
    run_file: Annotated[Optional[Path], typer.Option("--run", metavar="FILE", help="FS-MRAC run (.h5) for the Lyapunov bounds (4.32), (4.33).")] = None,
    set_: SetOption = None,
    out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Directory for the Bode plots (default results/analysis/<name>).")] = None,
    json_: JsonFlag = False,
    open_loop_angle_deg: Annotated[Optional[float], typer.Option("--open-loop-angle-deg", help="Initial roll angle (deg) of the open-loop analysis (default: the plant's, or 0.1 rad if it starts at rest at the origin).")] = None,
    open_loop_rate_deg_s: Annotated[Optional[float], typer.Option("--open-loop-rate-deg-s", help="Initial roll rate (deg/s) of the open-loop analysis.")] = None,
) -> None:
    """Design, open-loop wing rock, MFC transfer functions and Bode plots, sampled and linearised loop stability, Lyapunov bounds."""
    from .analysis import frequency, stability
    from .analysis.open_loop import open_loop_analysis
    from .api import design_summary
    from .errors import OutputError
    from .storage import check_writable, read_result

    scenario = _load(file, set_)
    directory = out or Path("results") / "analysis" / scenario.name
    run_data = None
    if run_file is not None:  # read and check the run before anything is written
        try:
            run_data = read_result(run_file)
        except (OSError, KeyError, ValueError) as exc:
            _fail(f"{run_file}: not a readable fsmrac run file ({type(exc).__name__}). "
                  "Fix: pass a .h5 written by 'fsmrac run'.")
        ran = run_data["attrs"].get("controller")
        if ran != scenario.controller.kind:
            _fail(f"{run_file}: --run: a run of controller {ran!r}, but {file} has controller "
                  f"{scenario.controller.kind!r}. Fix: pass a run of this scenario (fsmrac run {file}).")
    try:
        check_writable(directory)
    except OutputError as exc:
        _fail(str(exc))
    report = {"design": design_summary(scenario)}
    report["open_loop"] = open_loop_analysis(
        scenario, None if open_loop_angle_deg is None else math.radians(open_loop_angle_deg),
        None if open_loop_rate_deg_s is None else math.radians(open_loop_rate_deg_s))
    mfc = frequency.mfc_frequency_analysis(scenario)
    report["mfc_frequency"] = mfc
    d, n = mfc["disturbance_to_roll_angle"], mfc["noise_to_roll_angle"]
    report["plots"] = [
        str(frequency.bode_plot(mfc["_tf"]["disturbance"], directory / "fig_2_5.png",
                                "disturbance to roll angle (2.38)", (d["peak_frequency_rad_s"], d["peak_magnitude_db"]))),
        str(frequency.bode_plot(mfc["_tf"]["noise"], directory / "fig_2_7.png",
                                "roll-rate noise to roll angle (2.46)", (n["peak_frequency_rad_s"], n["peak_magnitude_db"]))),
    ]
    report["mfc_sampled_loop"] = stability.mfc_sampled_analysis(scenario)
    from .simulation import design_law

    if design_law(scenario).adaptive:
        report["adaptive_loop_linearised"] = stability.adaptive_loop_analysis(scenario)
    from .analysis.l1_margin import l1_analysis

    l1 = l1_analysis(scenario)
    if l1 is not None:
        report["l1_delay_margin"] = l1
    if run_file is not None:
        from .analysis.bounds import lyapunov_bounds

        try:
            report["lyapunov_bounds"] = lyapunov_bounds(run_data)
        except (KeyError, ValueError) as exc:
            _fail(f"{run_file}: {exc}. Fix: pass a run of an fsmrac scenario.")
    if json_:
        typer.echo(json.dumps(_jsonable(report), indent=2))
    else:
        _print_tree(report)


def _is_sweep_file(path: Path) -> bool:
    import yaml

    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError):
        return False  # the scenario loader reports it
    return isinstance(data, dict) and "base" in data and "grid" in data


def _sweep_margins(file, set_, workers, rms_factor, only, out, json_, no_progress) -> None:
    from .analysis.margins import measure_sweep_margins, plot_sweep_margins
    from .errors import ConfigError, OutputError
    from .storage import atomic_path, check_writable
    from .sweep.spec import load_sweep

    try:
        spec = load_sweep(file, None, None, set_, out)
        check_writable(spec.out)
    except (ConfigError, OutputError) as exc:
        _fail(str(exc))
    counter = _Counter("margins: sweep points", not no_progress and not json_)
    try:
        sweep = measure_sweep_margins(spec, workers, rms_factor, only, progress=counter)
    finally:
        counter.close()
    with atomic_path(spec.out / "margins.json") as tmp:
        tmp.write_text(json.dumps(_jsonable(sweep), indent=2))
    names = sorted({name for p in sweep["points"] for name in p.get("margins", {})})
    figures = []
    for name in names:
        try:
            figures.append(str(plot_sweep_margins(sweep, name, spec.out / f"{name}.png",
                                                  spec.runs[0].scenario if spec.runs else None)))
        except ValueError:
            pass
    if json_:
        typer.echo(json.dumps(_jsonable(sweep), indent=2))
        return
    rows = []
    for p in sweep["points"]:
        where = ", ".join(f"{k}={v}" for k, v in p["point"].items())
        for name, m in p.get("margins", {}).items():
            low, high = m["bracket"]
            prediction = (m.get("linear_prediction") or {}).get("value")
            rows.append([where, name, f"[{_number(low)}, {_number(high) if high is not None else 'open'}]",
                         _number(prediction) if prediction is not None else "-"])
        if p.get("note"):
            rows.append([where, "-", p["note"], "-"])
    _metrics_table(f"margins over {spec.name}", ["point", "margin", "bracket", "linear"], rows)
    typer.echo(f"wrote {spec.out / 'margins.json'}" + (f" and {', '.join(figures)}" if figures else ""))


@app.command()
def margins(
    files: Annotated[List[Path], typer.Argument(metavar="FILE...", help="Scenario YAML files (their laws are studied), or one sweep file.")],
    set_: SetOption = None,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1, help="Worker processes (default: all cores).")] = None,
    rms_factor: Annotated[float, typer.Option("--rms-factor", min=1.0, help="A run is acceptable while its RMS error is at most this times the nominal run's.")] = 2.0,
    only: Annotated[Optional[List[str]], typer.Option("--only", help="Measure only this margin (repeatable): delay_measurement, delay_command, effectiveness_down, effectiveness_up, actuator_omega, sample_time, limit_deg.")] = None,
    out: Annotated[Optional[Path], typer.Option("--out", help="Sweep files only: directory for margins.json and one figure per margin (default: the sweep's out).")] = None,
    markdown: Annotated[Optional[Path], typer.Option("--markdown", help="Also write the tables as Markdown to this file.")] = None,
    json_: JsonFlag = False,
    no_progress: NoProgress = False,
) -> None:
    """Margins by bisection on simulations (each with its bracket) next to the linear predictions.

    FILE may be a sweep file (base: + grid:): then the margins of every grid point,
    a table, DIR/margins.json and DIR/<margin>.png against the first numeric axis."""
    from .analysis.margins import markdown_tables, measure_margins
    from .storage import atomic_path

    if len(files) == 1 and _is_sweep_file(files[0]):
        _sweep_margins(files[0], set_, workers, rms_factor, only, out, json_, no_progress)
        return
    scenarios = [_load(file, set_) for file in files]
    reports = []
    for scenario in scenarios:
        counter = _Counter(f"margins of {scenario.name}: searches done", not no_progress and not json_)
        try:
            reports.append(measure_margins(scenario, workers=workers, rms_factor=rms_factor, only=only,
                                           progress=lambda rounds, done, total: counter(done, total)))
        finally:
            counter.close()
    if markdown is not None:
        with atomic_path(markdown) as tmp:
            tmp.write_text(markdown_tables(reports))
    if json_:
        typer.echo(json.dumps(_jsonable(reports[0] if len(reports) == 1 else reports), indent=2))
    else:
        for scenario, report in zip(scenarios, reports):
            rows = []
            for name, m in report["margins"].items():
                low, high = m["bracket"]
                bracket = f"[{_number(low)}, {_number(high) if high is not None else 'open'}]"
                prediction = (m.get("linear_prediction") or {}).get("value")
                rows.append([name, m["unit"], _number(m["nominal"]), _number(m["margin"]) if m["margin"] is not None else "-",
                             bracket, _number(prediction) if prediction is not None else "-", str(m["runs"])])
            _metrics_table(f"margins: {scenario.name} ({scenario.controller.kind}); {report['criterion']}",
                           ["margin", "unit", "nominal", "measured", "bracket", "linear", "runs"], rows)
            if report.get("note"):
                typer.echo(report["note"])
    raise typer.Exit(0 if all(r["nominal"]["status"] == "ok" for r in reports) else 1)


@app.command()
def rejection(
    file: Annotated[Path, typer.Argument(metavar="FILE", help="Scenario YAML file (its controller is studied).")],
    set_: SetOption = None,
    out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Directory (default results/rejection/<name>).")] = None,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1, metavar="N", help="Worker processes (default: all cores).")] = None,
    no_progress: NoProgress = False,
) -> None:
    """Empirical disturbance rejection (section 4.5, Figure 4.11) against the MFC's analytic magnitude."""
    from .analysis.rejection import AMPLITUDES, FREQUENCIES, plot_rejection, run_rejection, write_table
    from .errors import ConfigError, OutputError

    scenario = _load(file, set_)
    directory = out or Path("results") / "rejection" / scenario.name
    counter = _Counter("rejection", not no_progress)
    done = []
    existed = directory.exists()
    try:
        rows = run_rejection(scenario, directory, workers=workers,
                             progress=lambda k, r: (done.append(k), counter(len(done), len(FREQUENCIES) * len(AMPLITUDES))))
    except (OutputError, ConfigError) as exc:
        _fail(str(exc))
    finally:
        counter.close()
    failed = [r for r in rows if r["status"] == "failed"]
    if len(failed) == len(rows):
        if not existed:  # nothing was written but the empty run directory
            for empty in (directory / "runs", directory):
                with contextlib.suppress(OSError):
                    empty.rmdir()
        _fail(f"{file}: rejection: every one of the {len(rows)} runs failed, no table or figure written. "
              f"Fix: check the scenario with 'fsmrac run {file}'.", 1)
    table = write_table(rows, directory / "rejection.csv")
    figure = plot_rejection(rows, scenario, directory / "fig_4_11.png",
                            f"disturbance rejection, {scenario.name} ({scenario.controller.kind})")
    header = ["omega", "ratio_db A=100", "ratio_db A=1", "ratio_db A=0.01", "MFC analytic dB"]
    body = []
    for omega in FREQUENCIES:
        cells = {r["amplitude"]: r for r in rows if r["omega"] == omega}
        body.append([f"{omega:.4g}"] + [_number(cells[a]["ratio_db"]) if cells[a]["status"] == "ok" else cells[a]["status"]
                                        for a in AMPLITUDES] + [f"{cells[AMPLITUDES[0]]['mfc_analytic_db']:.4g}"])
    _metrics_table(f"rejection: {scenario.name} ({scenario.controller.kind})", header, body)
    typer.echo(f"wrote {table} and {figure}")
    if failed:
        typer.echo(f"{len(failed)} of {plural(len(rows), 'run')} failed (status failed in the table)", err=True)
    raise typer.Exit(1 if failed else 0)


@app.command()
def fourier(
    window: Annotated[float, typer.Option(metavar="SECONDS", help="Window t_f (s) on which f(t) = t is approximated.")] = 50.0,
    out: Annotated[Path, typer.Option("--out", metavar="DIR", help="Directory for fig_4_2.png and fig_4_3.png.")] = Path("results/fourier"),
    json_: JsonFlag = False,
) -> None:
    """Fourier approximation of f(t) = t on a window: error against N and T / window (Figures 4.2, 4.3)."""
    from .analysis.fourier import errors, plot_lengths, plot_periods
    from .errors import OutputError
    from .storage import check_writable

    if not (math.isfinite(window) and 0 < window <= 1e6):
        _fail(f"--window: must be a finite number of seconds in (0, 1e6], got {window}. Fix: e.g. --window 50")
    try:
        check_writable(out)
    except OutputError as exc:
        _fail(str(exc))
    ns, ratios = [1, 2, 5, 10, 20, 50], [1.0, 2.0, 3.0, 4.0, 6.0]
    table = errors(window, ns, ratios)
    table["plots"] = [str(plot_periods(window, out / "fig_4_2.png")), str(plot_lengths(window, out / "fig_4_3.png"))]
    if json_:
        typer.echo(json.dumps(table, indent=2))
        return
    for reading in ("classical", "least_squares"):
        _metrics_table(f"max |t - F(t)| on [0, {window:g}] s, {reading}", ["T / window", *[f"N={n}" for n in ns]],
                       [[f"{r:g}", *[f"{v:.3g}" for v in row]] for r, row in zip(ratios, table[reading])])
    typer.echo("wrote " + " and ".join(table["plots"]))


@app.command()
def reproduce(
    out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Report directory (default results/reproduction, "
                                                "with --quick results/reproduction-quick).")] = None,
    quick: Annotated[bool, typer.Option("--quick", help="Reduced grids, 2 seeds, 25 s seeded runs (CI: under a minute).")] = False,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1, metavar="N", help="Worker processes (default: all cores).")] = None,
    no_progress: NoProgress = False,
) -> None:
    """Regenerate every thesis experiment into figures and REPRODUCTION.md, with verdicts."""
    from .errors import OutputError
    from .reproduce import reproduce as run_reproduction

    if out is None:  # a quick report never overwrites the committed full one by default
        out = Path("results/reproduction-quick" if quick else "results/reproduction")
    log = (lambda message: None) if no_progress else (lambda message: typer.echo(message, err=True))
    try:
        path, sections = run_reproduction(out, quick=quick, workers=workers, log=log)
    except OutputError as exc:
        _fail(str(exc))
    rows = [[s.figure, c.verdict, c.text[:90]] for s in sections for c in s.claims]
    _metrics_table("verdicts", ["figure", "verdict", "claim"], rows)
    typer.echo(f"wrote {path}")


study_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None,
                        help="Studies beyond the thesis, each writing a report under results/.")
app.add_typer(study_app, name="study")


@study_app.command("laws")
def study_laws(
    out: Annotated[Path, typer.Option("--out", metavar="DIR", help="Report directory.")] = Path("results/laws"),
    tune: Annotated[bool, typer.Option("--tune", help="Also rerun the gain-tuning sweeps (their table goes into LAWS.md).")] = False,
    quick: Annotated[bool, typer.Option("--quick", help="Step, sine and wing-rock runs only (no Monte Carlo, no robustness sweeps).")] = False,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1, metavar="N", help="Worker processes (default: all cores).")] = None,
    no_progress: NoProgress = False,
) -> None:
    """Every law of configs/laws/ on the challenging case (step, sine, Monte Carlo, wing rock only, actuator and
    sample-time sweeps): results/laws/LAWS.md with tables and figures."""
    from .errors import OutputError
    from .studies.laws import study_laws as run_study

    log = (lambda message: None) if no_progress else (lambda message: typer.echo(message, err=True))
    try:
        path = run_study(out, workers=workers, quick=quick, tune_gains=tune, log=log)
    except OutputError as exc:
        _fail(str(exc))
    typer.echo(f"wrote {path}")


@app.command("list")
def list_components(
    family: Annotated[Optional[str], typer.Argument(metavar="FAMILY", help="A component family: plant, actuator, command, disturbance, noise, controller, or one a registry adds (default: all).")] = None,
    json_: JsonFlag = False,
) -> None:
    """Every registered component with its keys, types, defaults, units and summary."""
    from .api import components
    from .errors import ConfigError

    try:
        listing = components(family)
    except ConfigError as exc:
        _fail(str(exc))
    if json_:
        typer.echo(json.dumps(listing, indent=2, ensure_ascii=False))
        return
    for name, specs in listing.items():
        typer.echo(f"{name}:")
        for spec in specs:
            title = f"{spec['title']}: " if spec["title"] != spec["kind"] else ""
            typer.echo(f"  {spec['kind']}{' (default)' if spec['default'] else ''} - {title}{spec['summary']}")
            rows = [[k["key"], k["type"], _default_text(k), k["units"], k["constraints"], k["description"]]
                    for k in spec["keys"]]
            if not rows:
                typer.echo("      (no keys)")
                continue
            widths = [max(len(r[i]) for r in rows) for i in range(5)]
            for row in rows:
                cells = [cell.ljust(width) for cell, width in zip(row, widths)] + [row[5]]
                typer.echo(("      " + "  ".join(cells)).rstrip())


def _default_text(key: dict) -> str:
    if key["required"]:
        return "(required)"
    value = key["default"]
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, list):
        return "[" + ", ".join(f"{v:g}" if isinstance(v, float) else str(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, float) else str(value)


@app.command()
def schema() -> None:
    """Print the JSON Schema of scenario files (for editors: fsmrac schema > fsmrac.schema.json)."""
    from .api import scenario_schema

    typer.echo(json.dumps(scenario_schema(), indent=2, ensure_ascii=False))


def main() -> None:  # pragma: no cover - entry point
    app()
