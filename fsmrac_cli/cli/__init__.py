"""Command-line interface, one module per command group. Thin: parse, call
:mod:`fsmrac_cli.api` (or the run layer), print.

- :mod:`.common` the Typer ``app``, shared options, failure messages, tables;
- :mod:`.progress` the progress bars;
- :mod:`.single` ``run``, ``validate``, ``design``, ``compare``;
- :mod:`.grid` ``sweep``, ``batch``;
- :mod:`.analyses` ``analyze``, ``margins``, ``rejection``, ``fourier``;
- :mod:`.reports` ``reproduce``, ``study ...``;
- :mod:`.components` ``list``, ``schema``;
- :mod:`.info` ``info``.

A new command goes into the module of its group (or a new one imported below) as a
function decorated with ``@app.command()``; the order of the imports is the order of ``fsmrac --help``.

Exit codes: 0 ok, 1 a run diverged (or an expectation failed), 2 bad input.
"""

from __future__ import annotations

# each module registers its commands on import, in this order (the order of fsmrac --help)
from . import single  # noqa: F401  (isort: skip)
from . import grid  # noqa: F401
from . import analyses  # noqa: F401
from . import reports  # noqa: F401
from . import components  # noqa: F401
from . import info  # noqa: F401
from .common import app

__all__ = ["app", "main"]


def main() -> None:  # pragma: no cover - entry point
    app()
