"""Analysis commands: ``analyze``, ``margins``, ``rejection``, ``fourier``."""

from __future__ import annotations

import contextlib
import json
import math
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from .common import JsonFlag, NoProgress, SetOption, UnsetOption, with_unset, fail, read_scenario, print_table, number_text, app, plural
from .progress import CountProgress


def jsonable(value):
    if isinstance(value, complex):
        return [value.real, value.imag]
    if isinstance(value, dict):
        return {k: jsonable(v) for k, v in value.items() if not k.startswith("_")}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    return value


def print_tree(data, indent: int = 0) -> None:
    pad = "  " * indent
    for key, value in data.items():
        if key.startswith("_"):
            continue
        if isinstance(value, dict):
            typer.echo(f"{pad}{key}:")
            print_tree(value, indent + 1)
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


def parse_times(values: List[str]) -> list[float]:
    """``--at 1 --at 2,3`` -> [1.0, 2.0, 3.0] (seconds; exit 2 on a word that is not a number)."""
    out = []
    for value in values:
        for word in value.replace(",", " ").split():
            try:
                out.append(float(word))
            except ValueError:
                fail(f"--at {word}: not a time in seconds. Fix: e.g. --at 2.5 (repeatable, or --at 1,2,3).")
    return out


def print_linearisation(report: dict) -> None:
    """``analyze --run FILE --at T``: one row per time, then the fastest mode's states."""
    typer.echo(f"{report['run']}: {report['scenario']} ({report['controller']}), {report['status']}"
               + (f" at {report['diverged_at_s']:g} s" if report["status"] == "diverged" else "")
               + "; rerun reproduces the file bit for bit")
    rows = []
    for entry in report["times"]:
        mode = entry["fastest_mode"]
        rows.append([f"{entry['time_s']:g}", str(entry["loop_states"]), f"{entry['spectral_radius']:.9f}",
                     str(entry["unstable_modes"]), f"{mode['growth_rate_1_s']:.4g}", f"{mode['frequency_hz']:.4g}",
                     ", ".join(f"{p['state']} {p['share']:.2f}" for p in mode["participation"][:3])])
    print_table(f"loop linearised about the run (sample map {report['sample_map_s']:g} s; unstable: growth > "
                f"{report['unstable_rate_1_s']:g} 1/s)",
                ["t (s)", "loop states", "spectral radius", "unstable", "fastest growth (1/s)", "its frequency (Hz)",
                 "participation (largest)"], rows)


@app.command()
def analyze(
    file: Annotated[Optional[Path], typer.Argument(metavar="FILE", help="Scenario YAML file (optional with --at: the run's own scenario is used).")] = None,
    run_file: Annotated[Optional[Path], typer.Option("--run", metavar="FILE", help="Run (.h5 of 'fsmrac run'): for the Lyapunov bounds (4.32), (4.33) of an FS-MRAC run, or the run to linearise with --at.")] = None,
    at: Annotated[Optional[List[str]], typer.Option("--at", metavar="T", help="Linearise the loop about the --run's state and weights at these times (s; repeatable or comma-separated): eigenvalues, the fastest unstable mode, the states in it.")] = None,
    set_: SetOption = None,
    unset: UnsetOption = None,
    out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Directory for the Bode plots (default results/analysis/<name>).")] = None,
    json_: JsonFlag = False,
    open_loop_angle_deg: Annotated[Optional[float], typer.Option("--open-loop-angle-deg", help="Initial roll angle (deg) of the open-loop analysis (default: the plant's, or 0.1 rad if it starts at rest at the origin).")] = None,
    open_loop_rate_deg_s: Annotated[Optional[float], typer.Option("--open-loop-rate-deg-s", help="Initial roll rate (deg/s) of the open-loop analysis.")] = None,
) -> None:
    """Design, open-loop wing rock, MFC transfer functions and Bode plots, sampled and linearised loop stability, Lyapunov bounds.

    With --run FILE --at T: the loop linearised about that run's state and weights at T (writes nothing)."""
    set_ = with_unset(set_, unset)
    from ..analysis.run_linearisation import LinearisationError
    from ..api import analysis_report, lyapunov_bounds, run_linearisation
    from ..errors import OutputError
    from ..storage import check_writable, read_result

    times = parse_times(at) if at is not None else []
    if at is not None and (file is None or run_file is None):
        if file is None and set_:
            fail("--set/--unset: change a scenario FILE; --run FILE --at T linearises the run's own stored scenario. "
                 "Fix: drop --set, or run the changed scenario with 'fsmrac run' and analyse that file.")
        _linearise(file, run_file, times, json_, run_linearisation)
        return
    if file is None:
        fail("analyze: missing FILE (a scenario YAML file). Fix: fsmrac analyze configs/challenge.yaml, "
             "or linearise a run with fsmrac analyze --run RUN.h5 --at T.")
    scenario = read_scenario(file, set_)
    directory = out or Path("results") / "analysis" / scenario.name
    run_data = None
    if run_file is not None:  # read and check the run before anything is written
        try:
            run_data = read_result(run_file)
        except (OSError, KeyError, ValueError) as exc:
            fail(f"{run_file}: not a readable fsmrac run file ({type(exc).__name__}). "
                  "Fix: pass a .h5 written by 'fsmrac run'.")
        ran = run_data["attrs"].get("controller")
        if ran != scenario.controller.kind:
            fail(f"{run_file}: --run: a run of controller {ran!r}, but {file} has controller "
                  f"{scenario.controller.kind!r}. Fix: pass a run of this scenario (fsmrac run {file}).")
    try:
        check_writable(directory)
    except OutputError as exc:
        fail(str(exc))
    try:
        report = analysis_report(scenario, directory,
                                 None if open_loop_angle_deg is None else math.radians(open_loop_angle_deg),
                                 None if open_loop_rate_deg_s is None else math.radians(open_loop_rate_deg_s),
                                 run_file, times)
    except LinearisationError as exc:
        fail(str(exc))
    if run_file is not None and not times:  # with --at the run is the linearisation's
        try:
            report["lyapunov_bounds"] = lyapunov_bounds(run_data)
        except (KeyError, ValueError) as exc:
            fail(f"{run_file}: {exc}. Fix: pass a run of an fsmrac scenario.")
    if json_:
        typer.echo(json.dumps(jsonable(report), indent=2))
    else:
        linearised = report.pop("run_linearisation", None)
        print_tree(report)
        if linearised is not None:
            print_linearisation(linearised)


def _linearise(file, run_file, times, json_, run_linearisation) -> None:
    """``analyze --run FILE --at T``: only the run's linearisation (its own stored scenario)."""
    from ..analysis.run_linearisation import LinearisationError

    if run_file is None:
        fail("--at: needs the run to linearise. Fix: fsmrac analyze --run RUN.h5 --at T (RUN.h5 written by 'fsmrac run').")
    try:
        report = run_linearisation(run_file, times)
    except LinearisationError as exc:
        fail(str(exc))
    if json_:
        typer.echo(json.dumps(jsonable(report), indent=2))
    else:
        print_linearisation(report)


def _sweep_margins(file, set_, workers, rms_factor, only, out, json_, no_progress) -> None:
    from ..analysis.margins import measure_sweep_margins, plot_sweep_margins
    from ..errors import ConfigError, OutputError
    from ..storage import atomic_path, check_writable
    from ..sweep.spec import load_sweep

    from ..analysis.margins import check_only

    try:
        spec = load_sweep(file, None, None, set_, out)
        check_only([run.scenario for run in spec.runs[:1]], only)
        check_writable(spec.out)
    except (ConfigError, OutputError) as exc:
        fail(str(exc))
    counter = CountProgress("margins: sweep points", not no_progress and not json_)
    try:
        sweep = measure_sweep_margins(spec, workers, rms_factor, only, progress=counter)
    finally:
        counter.close()
    with atomic_path(spec.out / "margins.json") as tmp:
        tmp.write_text(json.dumps(jsonable(sweep), indent=2))
    names = sorted({name for p in sweep["points"] for name in p.get("margins", {})})
    figures = []
    for name in names:
        try:
            figures.append(str(plot_sweep_margins(sweep, name, spec.out / f"{name}.png",
                                                  spec.runs[0].scenario if spec.runs else None)))
        except ValueError:
            pass
    if json_:
        typer.echo(json.dumps(jsonable(sweep), indent=2))
        return
    rows = []
    for p in sweep["points"]:
        where = ", ".join(f"{k}={v}" for k, v in p["point"].items())
        for name, m in p.get("margins", {}).items():
            low, high = m["bracket"]
            prediction = (m.get("linear_prediction") or {}).get("value")
            rows.append([where, name, f"[{number_text(low)}, {number_text(high) if high is not None else 'open'}]",
                         number_text(prediction) if prediction is not None else "-"])
        if p.get("note"):
            rows.append([where, "-", p["note"], "-"])
    print_table(f"margins over {spec.name}", ["point", "margin", "bracket", "linear"], rows)
    typer.echo(f"wrote {spec.out / 'margins.json'}" + (f" and {', '.join(figures)}" if figures else ""))


@app.command()
def margins(
    files: Annotated[List[Path], typer.Argument(metavar="FILE...", help="Scenario YAML files (their laws are studied), or one sweep file.")],
    set_: SetOption = None,
    unset: UnsetOption = None,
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
    set_ = with_unset(set_, unset)
    from ..analysis.margins import check_only, markdown_tables, measure_margins
    from ..errors import ConfigError, OutputError
    from ..storage import atomic_path, check_writable
    from ..sweep.spec import is_sweep_path

    if not math.isfinite(rms_factor):
        fail(f"--rms-factor: must be a finite number >= 1, got {rms_factor}. Fix: e.g. --rms-factor 2")
    if markdown is not None:
        try:
            check_writable(markdown.parent)
        except OutputError as exc:
            fail(f"--markdown {markdown}: {exc}")
    if len(files) == 1 and is_sweep_path(files[0]):
        _sweep_margins(files[0], set_, workers, rms_factor, only, out, json_, no_progress)
        return
    scenarios = [read_scenario(file, set_) for file in files]
    try:
        check_only(scenarios, only)
    except ConfigError as exc:
        fail(str(exc))
    reports = []
    for scenario in scenarios:
        counter = CountProgress(f"margins of {scenario.name}: searches done", not no_progress and not json_)
        try:
            reports.append(measure_margins(scenario, workers=workers, rms_factor=rms_factor, only=only,
                                           progress=lambda rounds, done, total: counter(done, total)))
        finally:
            counter.close()
    if markdown is not None:
        with atomic_path(markdown) as tmp:
            tmp.write_text(markdown_tables(reports))
    if json_:
        typer.echo(json.dumps(jsonable(reports[0] if len(reports) == 1 else reports), indent=2))
    else:
        for scenario, report in zip(scenarios, reports):
            rows = []
            for name, m in report["margins"].items():
                low, high = m["bracket"]
                bracket = f"[{number_text(low)}, {number_text(high) if high is not None else 'open'}]"
                prediction = (m.get("linear_prediction") or {}).get("value")
                rows.append([name, m["unit"], number_text(m["nominal"]), number_text(m["margin"]) if m["margin"] is not None else "-",
                             bracket, number_text(prediction) if prediction is not None else "-", str(m["runs"])])
            print_table(f"margins: {scenario.name} ({scenario.controller.kind}); {report['criterion']}",
                           ["margin", "unit", "nominal", "measured", "bracket", "linear", "runs"], rows)
            if report.get("note"):
                typer.echo(report["note"])
    raise typer.Exit(0 if all(r["nominal"]["status"] == "ok" for r in reports) else 1)


@app.command()
def rejection(
    file: Annotated[Path, typer.Argument(metavar="FILE", help="Scenario YAML file (its controller is studied).")],
    set_: SetOption = None,
    unset: UnsetOption = None,
    out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Directory (default results/rejection/<name>).")] = None,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1, metavar="N", help="Worker processes (default: all cores).")] = None,
    no_progress: NoProgress = False,
) -> None:
    """Empirical disturbance rejection (section 4.5, Figure 4.11) against the MFC's analytic magnitude."""
    set_ = with_unset(set_, unset)
    from ..analysis.rejection import AMPLITUDES, FREQUENCIES, plot_rejection, run_rejection, write_table
    from ..errors import ConfigError, OutputError

    scenario = read_scenario(file, set_)
    directory = out or Path("results") / "rejection" / scenario.name
    counter = CountProgress("rejection", not no_progress)
    done = []
    existed = directory.exists()
    try:
        rows = run_rejection(scenario, directory, workers=workers,
                             progress=lambda k, r: (done.append(k), counter(len(done), len(FREQUENCIES) * len(AMPLITUDES))))
    except (OutputError, ConfigError) as exc:
        fail(str(exc))
    finally:
        counter.close()
    failed = [r for r in rows if r["status"] == "failed"]
    if len(failed) == len(rows):
        if not existed:  # nothing was written but the empty run directory
            for empty in (directory / "runs", directory):
                with contextlib.suppress(OSError):
                    empty.rmdir()
        fail(f"{file}: rejection: every one of the {len(rows)} runs failed, no table or figure written. "
              f"Fix: check the scenario with 'fsmrac run {file}'.", 1)
    table = write_table(rows, directory / "rejection.csv")
    figure = plot_rejection(rows, scenario, directory / "fig_4_11.png",
                            f"disturbance rejection, {scenario.name} ({scenario.controller.kind})")
    header = ["omega", "ratio_db A=100", "ratio_db A=1", "ratio_db A=0.01", "MFC analytic dB"]
    body = []
    for omega in FREQUENCIES:
        cells = {r["amplitude"]: r for r in rows if r["omega"] == omega}
        body.append([f"{omega:.4g}"] + [number_text(cells[a]["ratio_db"]) if cells[a]["status"] == "ok" else cells[a]["status"]
                                        for a in AMPLITUDES] + [f"{cells[AMPLITUDES[0]]['mfc_analytic_db']:.4g}"])
    print_table(f"rejection: {scenario.name} ({scenario.controller.kind})", header, body)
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
    from ..analysis.fourier import errors, plot_lengths, plot_periods
    from ..errors import OutputError
    from ..storage import check_writable

    if not (math.isfinite(window) and 0 < window <= 1e6):
        fail(f"--window: must be a finite number of seconds in (0, 1e6], got {window}. Fix: e.g. --window 50")
    try:
        check_writable(out)
    except OutputError as exc:
        fail(str(exc))
    ns, ratios = [1, 2, 5, 10, 20, 50], [1.0, 2.0, 3.0, 4.0, 6.0]
    table = errors(window, ns, ratios)
    table["plots"] = [str(plot_periods(window, out / "fig_4_2.png")), str(plot_lengths(window, out / "fig_4_3.png"))]
    if json_:
        typer.echo(json.dumps(table, indent=2))
        return
    for reading in ("classical", "least_squares"):
        print_table(f"max |t - F(t)| on [0, {window:g}] s, {reading}", ["T / window", *[f"N={n}" for n in ns]],
                       [[f"{r:g}", *[f"{v:.3g}" for v in row]] for r, row in zip(ratios, table[reading])])
    typer.echo("wrote " + " and ".join(table["plots"]))
