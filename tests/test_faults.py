"""The last fault classes (issue 20). Each injected fault loses no completed run, leaves no
debris, and a rerun completes to the same summary as an uninterrupted sweep: a run file
damaged after a sweep, two sweeps into one directory at once, no space left on the device,
no permission, Ctrl-C and SIGKILL at random moments, a Dask client killed while its
workers run; and the guards: a delay line longer than the run, the wall-time limit."""

from __future__ import annotations

import csv
import errno
import os
import random
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from fsmrac_cli.cli import app
from fsmrac_cli.sweep.execute import read_row
from fsmrac_cli.sweep.run import run_sweep
from fsmrac_cli.sweep.spec import load_sweep

from conftest import CONFIGS, ROOT

runner = CliRunner()
AXIS = ["actuator.omega=40,45,50,55"]
SHORT = ["duration=0.5", "output.decimate=100"]
FSMRAC = Path(sys.executable).parent / "fsmrac"


def sweep(out: Path, overrides=SHORT, axis=AXIS, workers: int = 1):
    return run_sweep(load_sweep(CONFIGS / "challenge.yaml", axis, None, list(overrides), out), workers=workers,
                     plots=False)


def summary(out: Path) -> list[dict]:
    """summary.csv without the timing column, in key order."""
    with open(out / "summary.csv", newline="") as f:
        rows = [{k: v for k, v in row.items() if k != "seconds"} for row in csv.DictReader(f)]
    return sorted(rows, key=lambda r: r["key"])


def debris(out: Path) -> list[str]:
    return sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.name.startswith(".") or p.suffix == ".tmp")


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The summary of an uninterrupted sweep (paths made relative to its directory)."""
    out = tmp_path_factory.mktemp("reference")
    sweep(out)
    return out


def same_summary(out: Path, reference: Path) -> bool:
    mine = [{**r, "file": Path(r["file"]).name} for r in summary(out)]
    theirs = [{**r, "file": Path(r["file"]).name} for r in summary(reference)]
    return mine == theirs


# ---------------------------------------------------------------------------
# input guards
# ---------------------------------------------------------------------------
def test_a_delay_longer_than_the_run_is_an_input_error_found_by_validate():
    result = runner.invoke(app, ["validate", str(CONFIGS / "challenge.yaml"), "--set", "delay.measurement=3.7e19"])
    assert result.exit_code == 2
    assert result.stderr.strip() == (
        f"error: {CONFIGS / 'challenge.yaml'}: delay.measurement: 3.7e+19 s is longer than the run (50 s): the "
        "delayed signal would never arrive. Fix: use a delay of at most duration, e.g. 0.05.")


def test_the_memory_guard_counts_delay_lines():
    result = runner.invoke(app, ["validate", str(CONFIGS / "challenge.yaml"), "--set", "delay.measurement=50",
                                 "--set", "output.decimate=1000", "--set", "limits.memory_mb=4"])
    assert result.exit_code == 2
    assert result.stderr.strip() == (
        f"error: {CONFIGS / 'challenge.yaml'}: delay.measurement: the run would hold about 8.26 MB (its measurement "
        "delay line of 1e+06 values), more than limits.memory_mb (4 MiB). Fix: shorten the delay, or raise "
        "plant_step, or raise the limit with --set limits.memory_mb=N.")
    # 2 buffers x 500000 steps x 8 bytes = 8 MB: with 16 MiB allowed it validates
    assert runner.invoke(app, ["validate", str(CONFIGS / "challenge.yaml"), "--set", "delay.measurement=50",
                               "--set", "output.decimate=1000", "--set", "limits.memory_mb=16"]).exit_code == 0


def test_the_wall_time_limit_stops_a_run_and_writes_nothing(tmp_path):
    """1e-6 s cannot be met by any run of two chunks or more: no timing enters the assert."""
    result = runner.invoke(app, ["run", str(CONFIGS / "challenge.yaml"), "--set", "duration=10", "--set",
                                 "limits.seconds=1e-6", "--out", str(tmp_path / "out"), "--no-plots"])
    assert result.exit_code == 2
    message = result.stderr.strip().splitlines()[-1]
    assert message.startswith("error: challenge: stopped after ") and message.endswith(
        "more than limits.seconds (1e-06 s). Fix: raise the limit with --set limits.seconds=N, or shorten the run "
        "(duration, plant_step)")
    assert not (tmp_path / "out").exists()
    ok = runner.invoke(app, ["run", str(CONFIGS / "challenge.yaml"), "--set", "duration=10", "--set",
                             "limits.seconds=3600", "--out", str(tmp_path / "out"), "--no-plots"])
    assert ok.exit_code == 0, ok.output


def test_in_a_sweep_runs_over_the_wall_time_limit_fail_and_a_rerun_with_more_time_completes(tmp_path):
    slow = sweep(tmp_path, ["duration=10", "output.decimate=1000", "limits.seconds=1e-6"])
    assert [r["status"] for r in slow.rows] == ["failed"] * 4
    assert all("more than limits.seconds (1e-06 s per run, 2 runs in lockstep)" in r["message"] for r in slow.rows)
    assert not list((tmp_path / "runs").iterdir())
    again = sweep(tmp_path, ["duration=10", "output.decimate=1000", "limits.seconds=3600"])
    assert (again.ran, again.count("ok")) == (4, 4)  # limits are not part of a run's identity


# ---------------------------------------------------------------------------
# damaged, concurrent, full, forbidden
# ---------------------------------------------------------------------------
def test_a_run_file_damaged_after_a_sweep_is_rerun(tmp_path, reference):
    sweep(tmp_path)
    files = sorted((tmp_path / "runs").glob("*.h5"))
    files[0].write_bytes(files[0].read_bytes()[:1000])  # truncated
    files[1].write_bytes(b"\0" * 4096)  # overwritten
    assert read_row(files[0]) is None and read_row(files[1]) is None
    again = sweep(tmp_path)
    assert (again.ran, again.skipped) == (2, 2)
    assert same_summary(tmp_path, reference) and debris(tmp_path) == []


def _sweep_process(out: Path, *extra, workers: int = 1):
    return subprocess.Popen([str(FSMRAC), "sweep", str(CONFIGS / "challenge.yaml"), "--grid", AXIS[0],
                             *[a for s in SHORT for a in ("--set", s)], *extra, "--workers", str(workers),
                             "--out", str(out), "--no-plots", "--no-progress"],
                            cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def test_two_sweeps_into_one_directory_at_once_both_complete_to_the_same_summary(tmp_path, reference):
    first, second = _sweep_process(tmp_path), _sweep_process(tmp_path)
    for process in (first, second):
        out, err = process.communicate(timeout=600)
        assert process.returncode == 0, err[-2000:]
    assert len(list((tmp_path / "runs").glob("*.h5"))) == 4
    assert all(read_row(p) is not None for p in (tmp_path / "runs").glob("*.h5"))
    assert same_summary(tmp_path, reference) and debris(tmp_path) == []


def test_no_space_left_on_the_device_fails_those_runs_and_a_rerun_completes(tmp_path, reference, monkeypatch):
    from fsmrac_cli import storage

    original = storage.write_result
    calls = []

    def full(result, path, attrs=None):  # the disk fills up after the second run
        calls.append(path)
        if len(calls) > 2:
            with storage.atomic_path(Path(path)) as tmp:
                tmp.write_bytes(b"partial")
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(tmp))
        return original(result, path, attrs)

    monkeypatch.setattr(storage, "write_result", full)
    outcome = sweep(tmp_path)
    assert [r["status"] for r in outcome.rows].count("failed") == 2
    assert all(r["message"].startswith("OSError: [Errno 28] No space left on device")
               for r in outcome.rows if r["status"] == "failed")
    assert len(list((tmp_path / "runs").glob("*.h5"))) == 2 and debris(tmp_path) == []
    monkeypatch.setattr(storage, "write_result", original)
    again = sweep(tmp_path)
    assert (again.ran, again.skipped) == (2, 2)
    assert same_summary(tmp_path, reference) and debris(tmp_path) == []


def _without_privileges() -> list[str]:
    """A prefix under which root obeys file permissions (no capabilities); [] for a normal user."""
    if os.geteuid() != 0:
        return []
    setpriv = shutil.which("setpriv")
    if setpriv is None:
        pytest.skip("running as root without setpriv: root ignores file permissions")
    return [setpriv, "--bounding-set=-all", "--inh-caps=-all", "--no-new-privs"]


def test_no_permission_is_one_message_and_a_rerun_with_permission_completes(tmp_path, reference):
    prefix = _without_privileges()
    sweep(tmp_path, axis=["actuator.omega=40,45"])  # half of it done
    runs = tmp_path / "runs"
    runs.chmod(0o555)
    try:
        done = subprocess.run([*prefix, str(FSMRAC), "sweep", str(CONFIGS / "challenge.yaml"), "--grid", AXIS[0],
                               *[a for s in SHORT for a in ("--set", s)], "--workers", "1", "--out", str(tmp_path),
                               "--no-plots"], cwd=ROOT, capture_output=True, text=True, timeout=600)
    finally:
        runs.chmod(0o755)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines()[-1] == (
        f"error: {runs}: output directory is not writable (Permission denied). Fix: choose another directory with "
        "--out DIR or output.dir, or fix its permissions.")
    assert len(list(runs.glob("*.h5"))) == 2  # nothing lost
    again = sweep(tmp_path)
    assert (again.ran, again.skipped) == (2, 2)
    assert same_summary(tmp_path, reference) and debris(tmp_path) == []


# ---------------------------------------------------------------------------
# Ctrl-C and SIGKILL at random moments
# ---------------------------------------------------------------------------
#: when to interrupt: during start-up (no run written yet), or once 1 or 2 of the 4 runs are written;
#: plus a jitter drawn from a seeded generator, so the signal lands at a different point of the work
CUTS = [0, 1, 2]
JITTER = random.Random(20)
LONGER = ["duration=200", "output.decimate=1000"]


@pytest.fixture(scope="module")
def reference_longer(tmp_path_factory):
    out = tmp_path_factory.mktemp("reference-longer")
    sweep(out, LONGER)
    return out


def _longer_process(out: Path):
    return _sweep_process(out, *[a for s in LONGER for a in ("--set", s)], workers=2)


@pytest.mark.parametrize("how", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "sigkill"])
@pytest.mark.parametrize("cut", CUTS, ids=lambda c: f"after-{c}-runs")
def test_an_interrupted_sweep_loses_no_completed_run_and_a_rerun_completes(tmp_path, reference_longer, how, cut):
    process = _longer_process(tmp_path)
    runs = tmp_path / "runs"
    for _ in range(6000):  # until `cut` runs are written (bounded: 600 s)
        if process.poll() is not None or (runs.exists() and len(list(runs.glob("*.h5"))) >= cut):
            break
        time.sleep(0.1)
    time.sleep(JITTER.uniform(0.2, 1.5) if cut == 0 else JITTER.uniform(0.0, 0.2))
    process.send_signal(how)
    _, err = process.communicate(timeout=600)
    if how == signal.SIGINT and process.returncode not in (0, -signal.SIGINT):
        assert process.returncode == 130, err[-2000:]  # "interrupted: completed runs are kept ..."
    completed = sorted(runs.glob("*.h5")) if runs.exists() else []
    assert all(read_row(p) is not None for p in completed)  # every file there is a whole run
    finished = _longer_process(tmp_path)
    out, err = finished.communicate(timeout=600)
    assert finished.returncode == 0, err[-2000:]
    assert f"{len(completed)} already complete" in out  # none of them was lost or redone
    assert debris(tmp_path) == []
    assert same_summary(tmp_path, reference_longer)


# ---------------------------------------------------------------------------
# a Dask client killed while its tasks run
# ---------------------------------------------------------------------------
def _executing(dask_worker) -> list[str]:
    return sorted(str(task.key) for task in dask_worker.state.executing)


def test_a_killed_dask_client_s_running_task_stops_and_writes_nothing(tmp_path):
    distributed = pytest.importorskip("distributed")
    out = tmp_path / "out"
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, host="127.0.0.1", processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as watcher:
        # 2 tasks of 2 runs of 200 M plant steps each: minutes of work if nothing stops them
        client = subprocess.Popen([str(FSMRAC), "sweep", str(CONFIGS / "challenge.yaml"), "--grid", AXIS[0],
                                   "--set", "duration=20000", "--set", "output.decimate=1000000",
                                   "--scheduler", cluster.scheduler_address, "--out", str(out), "--no-plots",
                                   "--no-progress"], cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                  text=True)
        try:
            running: list[str] = []
            for _ in range(3000):  # until the worker runs one of the sweep's tasks (bounded: 300 s)
                running = [k for keys in watcher.run(_executing).values() for k in keys if k.startswith("fsmrac-")]
                if running or client.poll() is not None:
                    break
                time.sleep(0.1)
            assert running, client.communicate(timeout=60)[1][-2000:]
            time.sleep(1.0)  # well inside its first batch
            client.kill()
            client.communicate(timeout=60)
            for _ in range(1200):  # until the worker is idle again (bounded: 120 s)
                if not any(watcher.run(_executing).values()):
                    break
                time.sleep(0.1)
            assert not any(watcher.run(_executing).values())
        finally:
            if client.poll() is None:
                client.kill()
    assert list((out / "runs").glob("*.h5")) == []  # the batch stopped: nobody waits for its files
    assert debris(out) == []
