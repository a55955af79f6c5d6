"""What every command shares: the Typer app, the common options, failure messages and exit
codes, the footprint texts printed before a run, number formatting and tables.

Exit codes: 0 ok, 1 a run diverged (or an expectation failed), 2 bad input.
Heavy modules (numba, scipy, python-control, matplotlib, h5py) are imported
inside the commands that need them, so ``fsmrac --help`` stays fast.
"""

from __future__ import annotations

import contextlib
import math
import sys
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


def _usage_error(self, file=None) -> None:
    """A command-line usage error (unknown option, a value out of an option's range, a missing
    argument) as one line like every other bad input: ``error: ... Fix: ...`` (exit code 2)."""
    path = self.ctx.command_path.split(" ", 1) if self.ctx is not None else ["fsmrac"]
    command = " ".join(["fsmrac", *path[1:]])  # the program's name, however it was started
    message = self.format_message().rstrip(".")
    typer.echo(f"error: {command}: {message}. Fix: see '{command} --help'.", err=True)


#: the click typer runs on (typer >= 0.16 vendors it as ``typer._click``)
_CLICK = getattr(typer.core, "_click", None) or typer.core.click
_CLICK.exceptions.UsageError.show = _usage_error


def _version(value: bool) -> None:
    if value:
        from .. import __version__

        typer.echo(f"fsmrac {__version__}")
        raise typer.Exit(0)


@app.callback()
def _main(
    version: Annotated[bool, typer.Option("--version", callback=_version, is_eager=True,
                                          help="Print the version and exit.")] = False,
) -> None:
    """Fourier-series MRAC experiment tool: scenarios, simulation, traces, plots."""


SetOption = Annotated[Optional[List[str]], typer.Option("--set", metavar="KEY=VALUE", help="Override a scenario key: KEY=VALUE (YAML value; KEY=null removes the key), repeatable.")]
UnsetOption = Annotated[Optional[List[str]], typer.Option("--unset", metavar="KEY", help="Remove a scenario key before validation (its default applies), before every --set; repeatable.")]


def with_unset(overrides: Optional[List[str]], unset: Optional[List[str]]) -> List[str]:
    """``--unset`` keys (as ``KEY=null``, applied first) and then the ``--set`` texts."""
    from ..config import unset_overrides
    from ..errors import ConfigError

    try:
        return [*unset_overrides(unset), *(overrides or [])]
    except ConfigError as exc:
        fail(str(exc))
NoProgress = Annotated[bool, typer.Option("--no-progress", help="Never show a progress bar.")]
JsonFlag = Annotated[bool, typer.Option("--json", help="Print a JSON object instead of a table.")]


def fail(message: str, code: int = 2) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code)


@contextlib.contextmanager
def guarded(label: str, created: Optional[Path] = None):
    """Every failure after validation ends as one message and exit 2, never a traceback;
    ``created`` (a directory this command made) is removed again if it stayed empty."""
    from ..errors import FsmracError

    existed = created is None or created.exists()
    try:
        yield
    except (FsmracError, MemoryError, ValueError, ArithmeticError, OSError) as exc:
        if not existed:
            with contextlib.suppress(OSError):
                created.rmdir()
        if isinstance(exc, FsmracError):
            fail(str(exc))
        if isinstance(exc, MemoryError):
            fail(f"{label}: out of memory. Fix: lower limits.memory_mb so that validation refuses such runs, "
                  "raise output.decimate or shorten duration.")
        text = str(exc) if len(str(exc)) <= 160 else str(exc)[:160] + "..."
        fail(f"{label}: failed after validation ({type(exc).__name__}: {text}). Fix: this input passed every check "
              "but cannot be run; check its extreme values (and please report it).")



def sweep_footprint_text(spec) -> str:
    """What a sweep will hold (the largest run) and write (all runs), before it starts."""
    from ..api import sweep_footprint
    from ..running.preflight import size_text

    largest, written = sweep_footprint(spec)
    return (f"{plural(len(spec.runs), 'run')}; the largest keeps about {size_text(largest)} in memory; all together write "
            f"about {size_text(written)} to {spec.out / 'runs'}")


def footprint_text(scenario, file: Optional[Path] = None) -> str:
    from ..api import footprint
    from ..running.preflight import size_text

    f = footprint(scenario)
    where = f" to {file}" if file is not None else ""
    return (f"{f['steps']:.0f} plant steps; keeps {f['rows']} rows x {f['columns']} columns "
            f"(about {size_text(f['memory_bytes'])} in memory) and writes about {size_text(f['file_bytes'])}{where}")


def read_scenario(path: Path, overrides=None):
    from ..config import load_scenario
    from ..errors import ConfigError

    try:
        return load_scenario(path, overrides or [])
    except ConfigError as exc:
        fail(str(exc))



def plural(count: int, noun: str) -> str:
    """``plural(1, "plot")`` -> ``"1 plot"``, ``plural(3, "plot")`` -> ``"3 plots"``."""
    return f"{count} {noun}" if count == 1 else f"{count} {noun}s"


def number_text(value: float) -> str:
    return "n/a" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.6g}"

def print_table(title: str, header: list[str], rows: list[list[str]]):
    from rich.console import Console
    from rich.table import Table

    table = Table(title=title)
    for name in header:
        table.add_column(name, justify="right" if name not in ("status", "file", "scenario", "result") else "left")
    for row in rows:
        table.add_row(*row)
    Console(width=None if sys.stdout.isatty() else 160).print(table)


