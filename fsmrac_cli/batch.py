"""CI batches: run scenarios, check their ``expect:`` blocks, report (table, JUnit XML)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Optional
from xml.sax.saxutils import escape, quoteattr

from .config import Scenario
from .storage import atomic_path, check_writable
from .sweep.execute import execute


@dataclass
class CaseResult:
    file: Path
    scenario: Scenario
    row: dict
    failures: list[str]

    @property
    def passed(self) -> bool:
        return not self.failures


def run_batch(cases: list[tuple[Path, Scenario]], out: Path, workers: Optional[int] = None,
              progress=None) -> list[CaseResult]:
    """Run every scenario into ``out/<name>.h5`` and check its expectations."""
    check_writable(out)
    jobs = [(str(i), scenario.to_dict(), str(out / f"{scenario.name}.h5")) for i, (_, scenario) in enumerate(cases)]
    done = {}

    def on_row(key, row):
        done[key] = row
        if progress:
            progress(len(done), len(jobs))

    rows = execute(jobs, "batch", workers=workers, on_row=on_row)
    results = []
    for i, (path, scenario) in enumerate(cases):
        row = rows[str(i)]
        if row["status"] == "failed":
            failures = [f"the run raised: {row['message']}"]
        elif scenario.expect is None:
            failures = [] if row["status"] == "ok" else [f"status is {row['status']} and no expectation allows it"]
        else:
            failures = scenario.expect.failures(row["status"], row["diverged_at"], row)
            if scenario.expect.status is None and row["status"] != "ok":
                failures.insert(0, f"status is {row['status']}, expected ok")
        results.append(CaseResult(path, scenario, row, failures))
    return results


def junit_xml(results: list[CaseResult], seconds: float) -> str:
    failures = sum(1 for r in results if not r.passed)
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<testsuite name="fsmrac batch" tests="{len(results)}" failures="{failures}" errors="0" time="{seconds:.3f}">']
    for r in results:
        attrs = f"classname={quoteattr(str(r.file))} name={quoteattr(r.scenario.name)} time=\"{r.row.get('seconds', 0.0):.3f}\""
        if r.passed:
            lines.append(f"  <testcase {attrs}/>")
        else:
            message = "; ".join(r.failures)
            lines.append(f"  <testcase {attrs}>")
            lines.append(f"    <failure message={quoteattr(message)}>{escape(message)}</failure>")
            lines.append("  </testcase>")
    lines.append("</testsuite>")
    return "\n".join(lines) + "\n"


def write_junit(results: list[CaseResult], seconds: float, path: Path) -> Path:
    check_writable(path.parent)
    with atomic_path(path) as tmp:
        tmp.write_text(junit_xml(results, seconds))
    return path

