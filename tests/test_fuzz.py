"""Generated malformed inputs (tests/fuzz_inputs.py, fixed seed): every one ends as exit
code 2, one message naming the file and the field with a fix, no traceback, nothing written."""

import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from fsmrac_cli.cli import app

import fuzz_inputs  # tests/ is on the path: pytest puts a test file's folder there (rootdir conftest)

#: A few hundred inputs: all structural, file, encoding and command cases plus a seeded sample of values.
CASES = fuzz_inputs.all_cases(fuzz_inputs.SEED, count=300)
IN_PROCESS = [c for c in CASES if not c.subprocess and "scheduler" not in c.label]
SUBPROCESS = [c for c in CASES if c.subprocess]


def _check_in_process(case, directory: Path, commands) -> list[str]:
    fuzz_inputs.materialise(case, directory)
    runner = CliRunner()
    problems = []
    for command in commands:
        before = fuzz_inputs.snapshot(directory)
        result = runner.invoke(app, fuzz_inputs.argv_for(case, command, directory))
        stderr = result.stderr
        if result.exception is not None and not isinstance(result.exception, SystemExit):
            stderr += f"\nTraceback: {type(result.exception).__name__}: {result.exception}"
        found = fuzz_inputs.problems_of(case, command, result.exit_code, result.stdout, stderr, before,
                                        fuzz_inputs.snapshot(directory), directory)
        problems += [f"{case.label} [{command}]: {p}" for p in found]
    return problems


def test_the_generator_is_deterministic_and_covers_every_class():
    again = fuzz_inputs.all_cases(fuzz_inputs.SEED, count=300)
    assert [c.label for c in again] == [c.label for c in CASES]
    assert len(CASES) >= 250
    assert {c.cls for c in CASES} >= {"value", "set", "structure", "duplicate", "tag", "depth", "alias", "encoding",
                                      "file", "extends", "resource", "sweep", "other", "margins", "study", "compare",
                                      "list", "schema"}


def test_every_malformed_input_exits_2_with_a_message_and_writes_nothing(tmp_path):
    rss_before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    problems = []
    for i, case in enumerate(IN_PROCESS):
        # validate and run for every case; design (the same loading path) for every third
        commands = [c for c in case.commands if c != "design" or i % 3 == 0] or ["argv"]
        problems += _check_in_process(case, tmp_path / f"c{i:03d}", commands)
    grown_mb = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss_before) / 1024
    assert problems == [], f"{len(problems)} failures:\n" + "\n".join(problems[:40])
    assert grown_mb < 500  # the bombs and huge runs were refused, not expanded


@pytest.mark.parametrize("case", SUBPROCESS, ids=[c.label for c in SUBPROCESS])
def test_special_files_neither_block_nor_eat_memory(tmp_path, case):
    """FIFOs and /dev/zero, in a child with a memory limit and a timeout: a hang or a
    runaway read would fail here instead of stalling the suite."""
    fuzz_inputs.materialise(case, tmp_path)

    def limit():  # 3 GB of address space: reading /dev/zero to the end would need far more
        resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))

    before = fuzz_inputs.snapshot(tmp_path)
    for command in case.commands:
        done = subprocess.run([sys.executable, "-c", "from fsmrac_cli.cli import main; main()",
                               *fuzz_inputs.argv_for(case, command, tmp_path)],
                              capture_output=True, text=True, timeout=120, preexec_fn=limit,
                              env={**os.environ, "COLUMNS": "200"})
        found = fuzz_inputs.problems_of(case, command, done.returncode, done.stdout, done.stderr, before,
                                        fuzz_inputs.snapshot(tmp_path), tmp_path)
        assert found == [], (command, found, done.stderr[-500:])
