"""``fsmrac reproduce``: every thesis experiment of SPEC §5, checked with numbers.

Runs the shipped scenarios and sweeps, the analyses and studies, draws one PNG
per thesis figure (``fig_4_6.png``) and writes ``REPRODUCTION.md``: per figure
the scenario files, the picture, the numbers, the thesis's claim in one line and
a verdict (holds, does not hold, cannot tell) with its reason in numbers. Run
data (HDF5) goes to ``<out>/data`` and is not part of the report.

The rooms: :mod:`.jobs` runs the runs, :mod:`.verdicts` judges, :mod:`.figures` draws,
:mod:`.chapter2`, :mod:`.chapter3`, :mod:`.chapter4` and :mod:`.beyond` hold one section builder per
figure, :mod:`.report` writes the Markdown. A new check of a thesis figure is a function in its chapter
returning sections, called from :func:`reproduce` in the report's order.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Callable, Optional

from . import beyond, chapter2, chapter3, chapter4
from .jobs import Jobs
from .report import write_report
from .verdicts import FAILS, HOLDS, UNSURE, Claim, Section, overall


def reproduce(out: Path, quick: bool = False, workers: Optional[int] = None,
              log: Callable[[str], None] = lambda message: None) -> tuple[Path, list[Section]]:
    """Run everything into ``out`` and write ``out/REPRODUCTION.md``; returns its path and the sections."""
    jobs = Jobs(Path(out), quick, workers, log)
    started = time.perf_counter()
    shared = jobs.gather()
    sections = chapter2.reference_and_mfc(jobs, shared)
    readings, gust_rms = chapter2.gust_readings(jobs, shared)
    sections += readings
    sections += chapter2.mfc_challenge(jobs, shared)
    sections += chapter3.mrac(jobs, shared)
    sections += chapter4.fourier(jobs)
    sections += chapter4.fsmrac(jobs, shared, gust_rms)
    sections += chapter4.actuator(jobs)
    sections += chapter4.sample_time(jobs)
    sections += chapter4.rejection(jobs)
    sections += chapter4.gusts(jobs, shared)
    sections += beyond.gust_spectrum(jobs, shared)
    sections += beyond.monte_carlo(jobs, shared)
    seconds = time.perf_counter() - started
    path = write_report(jobs.out, sections, shared.seeds, quick, shared.phi, seconds, jobs.ran, jobs.reused)
    return path, sections


__all__ = ["FAILS", "HOLDS", "UNSURE", "Claim", "Section", "overall", "reproduce"]
