"""Run a resolved :class:`~.spec.SweepSpec`: skip complete runs, execute the rest,
write the summary table and plots.

A complete run is a readable ``runs/<key>.h5`` or a row of a batch record
``runs/batch-*.h5`` (runs without traces, :mod:`.execute`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

from .. import __version__
from ..quantities import point_words
from ..storage import check_writable, clean_stale_in
from .execute import execute, read_records, read_row
from .spec import SweepSpec, job_dict
from .summary import write_csv, write_hdf5, write_netcdf


@dataclass
class SweepOutcome:
    rows: list[dict]
    ran: int
    skipped: int
    files: list[Path] = field(default_factory=list)

    def count(self, status: str) -> int:
        return sum(1 for r in self.rows if r["status"] == status)


def run_sweep(spec: SweepSpec, workers: Optional[int] = None, scheduler: Optional[str] = None,
              progress: Optional[Callable[[int, int], None]] = None, plots: bool = True) -> SweepOutcome:
    """Execute the runs of ``spec`` that have no complete file yet; summarise all of them.
    A scheduler is reached before anything is written."""
    if isinstance(scheduler, str):
        from .execute import connect

        scheduler = connect(scheduler)
    check_writable(spec.out)
    runs_dir = spec.out / "runs"
    check_writable(runs_dir)
    clean_stale_in(runs_dir)  # temporaries of killed writers, whichever file they were writing
    recorded = read_records(runs_dir)
    results: dict[str, dict] = {}
    jobs = []
    dumped: dict = {}  # one dict per shared section (spec.job_dict)
    for run in spec.runs:
        path = runs_dir / f"{run.key}.h5"
        row = recorded.get(run.key) or (read_row(path) if path.exists() else None)
        if row is not None:
            results[run.key] = row
        jobs.append((run.key, job_dict(run.scenario, dumped), str(path)))
    skipped = len(results)
    total = len(spec.runs)
    if progress:
        progress(skipped, total)

    def on_row(key, row):
        results[key] = row
        if progress:
            progress(len(results), total)

    try:
        execute(jobs, str(spec.source), workers=workers, scheduler=scheduler, on_row=on_row, records=True,
                complete=set(results), validated={run.key: run.scenario for run in spec.runs})
    except BaseException:  # also on Ctrl-C: what completed is summarised, and the sweep stays resumable
        if results:
            _summarise(spec, results, skipped, plots=False)
        raise
    return _summarise(spec, results, skipped, plots=plots and len(results) == total)


def _summarise(spec: SweepSpec, results: dict, skipped: int, plots: bool) -> SweepOutcome:
    axis_keys = [axis.key for axis in spec.axes]
    rows = []
    for run in spec.runs:
        if run.key not in results:
            continue
        row = {"key": run.key, "seed": run.seed, **results[run.key], "point": run.point, "labels": run.labels,
               "words": {key: point_words(key, value, run.scenario) for key, value in run.point.items()}}
        for key, value in run.point.items():
            row[key] = run.labels[key]
            row[f"{key}__value"] = value
        rows.append(row)
    files = [
        write_csv(rows, axis_keys, spec.out / "summary.csv"),
        write_hdf5(rows, axis_keys, spec.out / "summary.h5",
                   {"fsmrac_version": __version__, "name": spec.name, "base": str(spec.base),
                    "axes": ",".join(axis_keys), "seeds": ",".join(map(str, spec.seeds))}),
        write_netcdf(rows, spec.axes, spec.seeds, spec.out / "summary.nc",
                     {"fsmrac_version": __version__, "name": spec.name, "sweep_file": str(spec.source),
                      "base": str(spec.base), "title": f"fsmrac sweep {spec.name}"},
                     spec.runs[0].scenario if spec.runs else None),
    ]
    if plots and rows:
        from .plots import plot_sweep

        files += plot_sweep(rows, spec.axes, spec.out, scenario=spec.runs[0].scenario if spec.runs else None)
    return SweepOutcome(rows, len(results) - skipped, skipped, files)

