"""``fsmrac study laws``: the field's adaptive laws side by side on the thesis's testbed (issues 9, 16).

Rooms:

- :mod:`.protocol`: the protocol file (``configs/laws/study/protocol.yaml``), the laws (every
  ``configs/laws/*.yaml``), the tuning rule and the grid extension rule;
- :mod:`.runs`: the runs (tuning rounds, trade-off margins, the evaluation matrix), cached;
- :mod:`.statistics`: success rates (Wilson), rank statistics with failures counted, paired
  intervals against the reference, agreement between scenarios;
- :mod:`.figures`: the trade-off curves and the scenario matrix;
- :mod:`.linearisation`: the loop linearised along one diverging MRAC + e-mod run (``linearisation.md``);
- :mod:`.report`: ``LAWS.md``.

``--quick`` runs the same pipeline small (short runs, few seeds, thinned grids) and writes to
``results/laws-quick`` unless told otherwise: a quick run never overwrites the full report.
"""

from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Callable, Optional

from ...storage import check_writable
from .linearisation import write as write_linearisation
from .protocol import PROTOCOL, Protocol, load_protocol
from .runs import Runner, chowdhary, entries, evaluate, l1_details, plan, reference_entry, tradeoffs, tune
from .statistics import ranking

FULL_OUT = Path("results/laws")
QUICK_OUT = Path("results/laws-quick")


def default_out(quick: bool) -> Path:
    """Where the report goes when no ``--out`` is given: the quick one never onto the full one."""
    return QUICK_OUT if quick else FULL_OUT


def study_laws(out: Optional[Path] = None, workers: Optional[int] = None, quick: bool = False,
               log: Callable[[str], None] = print, protocol_path: Path = PROTOCOL,
               load_note: str = "") -> Path:
    """Tune every law, run the trade-offs and the scenario matrix, draw and write ``out/LAWS.md``."""
    from .figures import plot_matrix, plot_tradeoffs
    from .report import write_report

    started = time.perf_counter()
    out = Path(out) if out is not None else default_out(quick)
    protocol: Protocol = load_protocol(protocol_path, quick=quick)  # bad input: nothing written
    check_writable(out)
    runner = Runner(out, workers, log)
    planned = plan(protocol)
    log(f"study laws: {planned['total']} runs planned before any grid extension (tuning {planned['tuning']}, "
        f"trade-off margins about {planned['margins']}, evaluation {planned['evaluation']})")
    tuning = tune(protocol, runner, out)
    curves = tradeoffs(protocol, tuning, out, workers, log)
    entry_list = entries(protocol, tuning)
    results = evaluate(protocol, entry_list, runner, out)
    labels = {e.name: e.label for e in entry_list}
    reference = reference_entry(protocol, list(labels))
    rankings = {scenario: ranking(by_entry, reference) for scenario, by_entry in results.items()}
    plot_tradeoffs(curves, {law.name: law.label for law in protocol.laws}, protocol.constraints, out)
    plot_matrix(rankings, labels, {s: t for s, (t, _) in protocol.scenarios.items()}, out)
    if not quick:  # its run diverges at 6.6 s, after the quick runs' 5 s
        write_linearisation(out)
    parts = {"labels": labels, "reference": reference, "rankings": rankings, "tuning": tuning, "curves": curves,
             "l1": l1_details(protocol, entry_list, log), "chowdhary": chowdhary(log),
             "counts": {"ran": runner.ran, "done": runner.done, "failed": dict(runner.failed)}, "plan": planned, "workers": workers or os.cpu_count() or 1,
             "load_note": load_note}
    return write_report(out, protocol, parts, quick, time.perf_counter() - started)


__all__ = ["FULL_OUT", "PROTOCOL", "QUICK_OUT", "default_out", "load_protocol", "study_laws", "write_linearisation"]
