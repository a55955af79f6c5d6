"""Report commands: ``reproduce`` (the thesis) and ``study ...`` (studies beyond it)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from .common import NoProgress, fail, print_table, app


@app.command()
def reproduce(
    out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Report directory (default results/reproduction, "
                                                "with --quick results/reproduction-quick).")] = None,
    quick: Annotated[bool, typer.Option("--quick", help="Reduced grids, 2 seeds, 25 s seeded runs (CI: under a minute).")] = False,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1, metavar="N", help="Worker processes (default: all cores).")] = None,
    no_progress: NoProgress = False,
) -> None:
    """Regenerate every thesis experiment into figures and REPRODUCTION.md, with verdicts."""
    from ..errors import OutputError
    from ..reproduce import reproduce as run_reproduction

    if out is None:  # a quick report never overwrites the committed full one by default
        out = Path("results/reproduction-quick" if quick else "results/reproduction")
    log = (lambda message: None) if no_progress else (lambda message: typer.echo(message, err=True))
    try:
        path, sections = run_reproduction(out, quick=quick, workers=workers, log=log)
    except OutputError as exc:
        fail(str(exc))
    rows = [[s.figure, c.verdict, c.text[:90]] for s in sections for c in s.claims]
    print_table("verdicts", ["figure", "verdict", "claim"], rows)
    typer.echo(f"wrote {path}")


study_app = typer.Typer(no_args_is_help=True, rich_markup_mode=None,
                        help="Studies beyond the thesis, each writing a report under results/.")
app.add_typer(study_app, name="study")


@study_app.command("laws")
def study_laws(
    out: Annotated[Optional[Path], typer.Option("--out", metavar="DIR", help="Report directory (default results/laws, "
                                                "with --quick results/laws-quick).")] = None,
    quick: Annotated[bool, typer.Option("--quick", help="The same protocol small: 5 s runs, 2 tuning and 3 evaluation "
                                                        "seeds, thinned grids, three scenarios (tests).")] = False,
    workers: Annotated[Optional[int], typer.Option("--workers", min=1, metavar="N", help="Worker processes (default: all cores).")] = None,
    protocol: Annotated[Optional[Path], typer.Option("--protocol", metavar="FILE", help="Study protocol (default "
                                                     "configs/laws/study/protocol.yaml).")] = None,
    note: Annotated[str, typer.Option("--note", metavar="TEXT", help="A remark on the machine put beside the wall "
                                      "time in the report (e.g. 'under load').")] = "",
    linearisation: Annotated[bool, typer.Option("--linearisation", help="Only regenerate linearisation.md (the loop "
                                                "linearised along one diverging MRAC + e-mod run, a few seconds), not "
                                                "the study; LAWS.md includes it at its next generation.")] = False,
    no_progress: NoProgress = False,
) -> None:
    """Every law of configs/laws/ tuned by one protocol (constraints: no divergence, delay margin, command
    activity), then ranked on a matrix of scenarios with paired intervals: LAWS.md with tables and figures."""
    from ..errors import ConfigError, OutputError
    from ..studies.laws import PROTOCOL, default_out, write_linearisation
    from ..studies.laws import study_laws as run_study
    from ..storage import check_writable

    if out is None:  # a quick report never overwrites the committed full one by default
        out = default_out(quick)
    if linearisation:
        try:
            check_writable(out)
        except OutputError as exc:
            fail(str(exc))
        typer.echo(f"wrote {write_linearisation(out)}")
        return
    log = (lambda message: None) if no_progress else (lambda message: typer.echo(message, err=True))
    try:
        path = run_study(out, workers=workers, quick=quick, log=log, protocol_path=protocol or PROTOCOL,
                         load_note=note)
    except (OutputError, ConfigError) as exc:
        fail(str(exc))
    typer.echo(f"wrote {path}")
