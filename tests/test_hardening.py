"""Exit codes and debris (issue 13): bad command lines write nothing, kills leave nothing
that a later run does not clean, sweep workers die with their parent, resumed rows keep
their seconds."""

import os
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import h5py
import pytest
from typer.testing import CliRunner

from fsmrac_cli.cli import app
from fsmrac_cli.storage import _HOST, atomic_path, clean_stale

from conftest import CONFIGS, ROOT

runner = CliRunner()
SHORT = ["--set", "duration=0.5", "--set", "output.decimate=100"]


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.mark.parametrize("args, message", [
    (["--seeds", "abc"], "--seeds: cannot read 'abc'. Fix: write START:STOP (e.g. 0:32), a list [0, 1] or a count."),
    (["--seeds", "0:1000000000"], "--seeds: '0:1000000000' is 1000000000 seeds, more than 10000 runs. Fix: fewer seeds, "
                                  "or raise the limit with --max-runs N."),
    (["--seeds", "[1, true]"], "--seeds: seeds must be whole numbers in [0, 2**63), got [1, True]. Fix: write "
                               "START:STOP (e.g. 0:32), a list [0, 1] or a count."),
    (["--grid", "actuator.omega=range(1,1e9,1)"], "--grid actuator.omega: 'range(1,1e9,1)' has 1e+09 values, more than "
                                                  "10000. Fix: fewer values, or raise the limit with --max-runs N."),
    (["--grid", "actuator.omega=range(1,2,0)"], "--grid actuator.omega: 'range(1,2,0)' has step 0. Fix: write "
                                                "logspace(a, b, n), linspace(a, b, n) or range(a, b, step) with finite "
                                                "numbers, step not 0."),
    (["--grid", "duration="], "--grid duration: no values in ''. Fix: list them, e.g. --grid duration=1,2,3."),
])
def test_bad_sweep_command_lines_exit_2_and_write_nothing(tmp_path, args, message):
    result = invoke("sweep", CONFIGS / "challenge.yaml", *args, "--out", tmp_path / "out")
    assert result.exit_code == 2
    assert result.stderr.strip() == f"error: {message}"
    assert not (tmp_path / "out").exists()


def test_the_run_count_is_checked_before_the_grid_is_expanded(tmp_path):
    result = invoke("sweep", CONFIGS / "challenge.yaml", "--grid", "actuator.omega=linspace(40,60,10000)",
                    "--grid", "actuator.zeta=linspace(0.5,0.9,10000)", "--out", tmp_path / "out")
    assert result.exit_code == 2
    assert result.stderr.strip() == (
        f"error: {CONFIGS / 'challenge.yaml'}: runs: the sweep has 100000000 runs (10000 (actuator.omega) x 10000 "
        "(actuator.zeta)), more than the 10000 allowed. Fix: fewer values or seeds, or raise the limit with "
        "--max-runs N (or max_runs: in the sweep file).")
    assert not (tmp_path / "out").exists()
    raised = invoke("sweep", CONFIGS / "challenge.yaml", "--seeds", "0:3", "--max-runs", "2", "--out", tmp_path / "o")
    assert raised.exit_code == 2 and "more than 2 runs" in raised.stderr


def test_an_unreachable_scheduler_writes_nothing(tmp_path, monkeypatch):
    from fsmrac_cli.sweep import execute

    with socket.socket() as probe:  # a port nobody listens on
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    original = execute.connect
    monkeypatch.setattr(execute, "connect", lambda address: original(address, timeout="2s"))
    result = invoke("sweep", CONFIGS / "challenge.yaml", *SHORT, "--scheduler", f"tcp://127.0.0.1:{port}",
                    "--out", tmp_path / "out")
    assert result.exit_code == 2
    assert result.stderr.splitlines()[-1].startswith(
        f"error: --scheduler tcp://127.0.0.1:{port}: cannot connect to a Dask scheduler there")
    assert not (tmp_path / "out").exists()


def test_validate_checks_sweep_files_and_takes_set(tmp_path):
    result = invoke("validate", CONFIGS / "sweeps" / "monte_carlo.yaml", CONFIGS / "challenge.yaml",
                    "--set", "duration=2")
    assert result.exit_code == 0, result.output
    assert (f"ok: {CONFIGS / 'sweeps' / 'monte_carlo.yaml'} (sweep monte_carlo: 96 runs; the largest keeps about "
            "175 kB in memory; all together write about 3.34 MB to results/sweeps/monte_carlo/runs)") in result.stdout
    assert (f"ok: {CONFIGS / 'challenge.yaml'} (challenge, fsmrac; 20000 plant steps; keeps 2001 rows x 34 columns "
            "(about 664 kB in memory) and writes about 544 kB)") in result.stdout
    bad = tmp_path / "bad_sweep.yaml"
    bad.write_text(f"base: {CONFIGS / 'challenge.yaml'}\ngrid: {{duration: [.nan]}}\n")
    result = invoke("validate", bad)
    assert result.exit_code == 2
    assert result.stderr.startswith(f"error: {bad}: duration: input should be a finite number, got nan.")


def test_run_says_what_it_will_store_before_it_runs(tmp_path):
    result = invoke("run", CONFIGS / "mfc_challenge_step.yaml", *SHORT, "--out", tmp_path, "--no-plots")
    assert result.exit_code == 0, result.output
    assert result.stderr.splitlines()[0] == (
        f"mfc_challenge_step: 5000 plant steps; keeps 51 rows x 14 columns (about 126 kB in memory) and writes about "
        f"5.3 kB to {tmp_path / 'mfc_challenge_step.h5'}")


def test_analyze_checks_the_run_before_writing(tmp_path):
    missing = invoke("analyze", CONFIGS / "challenge.yaml", "--run", tmp_path / "missing.h5", "--out", tmp_path / "a")
    assert missing.exit_code == 2
    assert missing.stderr.strip() == (f"error: {tmp_path / 'missing.h5'}: not a readable fsmrac run file "
                                      "(FileNotFoundError). Fix: pass a .h5 written by 'fsmrac run'.")
    assert invoke("run", CONFIGS / "mfc_challenge_step.yaml", *SHORT, "--out", tmp_path, "--no-plots").exit_code == 0
    other = invoke("analyze", CONFIGS / "challenge.yaml", "--run", tmp_path / "mfc_challenge_step.h5",
                   "--out", tmp_path / "a")
    assert other.exit_code == 2
    assert other.stderr.strip() == (
        f"error: {tmp_path / 'mfc_challenge_step.h5'}: --run: a run of controller 'mfc', but "
        f"{CONFIGS / 'challenge.yaml'} has controller 'fsmrac'. Fix: pass a run of this scenario "
        f"(fsmrac run {CONFIGS / 'challenge.yaml'}).")
    assert not (tmp_path / "a").exists()


@pytest.mark.parametrize("window", ["inf", "nan", "-1", "1e308"])
def test_fourier_window_must_be_finite(tmp_path, window):
    result = invoke("fourier", "--window", window, "--out", tmp_path / "f")
    assert result.exit_code == 2
    assert result.stderr.startswith("error: --window: must be a finite number of seconds in (0, 1e6]")
    assert not (tmp_path / "f").exists()


def test_rejection_with_every_run_failed_exits_1_and_writes_nothing(tmp_path, monkeypatch):
    from fsmrac_cli.analysis import rejection

    def all_fail(jobs, source, workers=None, on_row=None):
        return {key: {"status": "failed", "message": "RuntimeError: injected", "diverged_at": None}
                for key, _, _ in jobs}

    monkeypatch.setattr(rejection, "execute", all_fail)
    result = invoke("rejection", CONFIGS / "mfc_challenge_step.yaml", "--out", tmp_path / "r", "--no-progress")
    assert result.exit_code == 1
    assert result.stderr.strip() == (
        f"error: {CONFIGS / 'mfc_challenge_step.yaml'}: rejection: every one of the 60 runs failed, no table or figure "
        f"written. Fix: check the scenario with 'fsmrac run "
        f"{CONFIGS / 'mfc_challenge_step.yaml'}'.")
    assert not (tmp_path / "r").exists()


def test_reproduce_quick_never_overwrites_the_full_report_by_default(monkeypatch):
    from fsmrac_cli import reproduce

    seen = []
    monkeypatch.setattr(reproduce, "reproduce", lambda out, **kw: (seen.append((out, kw["quick"])), (out / "R.md", []))[1])
    assert invoke("reproduce", "--quick", "--no-progress").exit_code == 0
    assert invoke("reproduce", "--no-progress").exit_code == 0
    assert seen == [(Path("results/reproduction-quick"), True), (Path("results/reproduction"), False)]


# ---------------------------------------------------------------------------
# kills
# ---------------------------------------------------------------------------
def test_stale_temporary_files_of_dead_writers_are_cleaned_on_the_next_write(tmp_path):
    target = tmp_path / "run.h5"
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_pid = int(dead.stdout)
    names = {
        f".run.h5.{_HOST}-{dead_pid}.abcd1234.tmp": False,      # a killed writer on this host: removed
        ".run.h5.k3j4h5g6.tmp": False,                          # written before owners were recorded: removed
        f".run.h5.{_HOST}-{os.getpid()}.live0000.tmp": True,    # a live writer: kept
        f".run.h5.otherhost-{dead_pid}.x1y2z3w4.tmp": True,     # another host's writer: kept
        f".other.h5.{_HOST}-{dead_pid}.abcd1234.tmp": True,     # another target: kept
    }
    for name in names:
        (tmp_path / name).write_bytes(b"x" * 1000)
    with atomic_path(target) as tmp:
        tmp.write_bytes(b"new")
    assert target.read_bytes() == b"new"
    assert {n for n in names if (tmp_path / n).exists()} == {n for n, kept in names.items() if kept}
    assert clean_stale(target) == []


@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="reads /proc")
def test_a_zombie_or_a_reused_pid_keeps_no_dead_writer_s_temporary(tmp_path):
    """A sweep's worker killed with its parent stays a zombie until its new parent reaps it, and
    a pid comes round again (at 32768 by default): neither is the writer. A clean-clone run of
    test_faults left such a temporary behind after a SIGKILL and a rerun."""
    target = tmp_path / "run.h5"
    zombie = os.fork()
    if zombie == 0:
        os._exit(0)
    try:
        for _ in range(500):  # until the child has exited (it is not reaped yet)
            if Path(f"/proc/{zombie}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z":
                break
            time.sleep(0.01)
        of_zombie = tmp_path / f".run.h5.{_HOST}-{zombie}.zzzz0000.tmp"
        reused = tmp_path / f".run.h5.{_HOST}-{os.getpid()}.rrrr0000.tmp"  # written long before we started
        live = tmp_path / f".run.h5.{_HOST}-{os.getpid()}.live0000.tmp"
        for path in (of_zombie, reused, live):
            path.write_bytes(b"x")
        os.utime(reused, (1_000_000_000, 1_000_000_000))  # September 2001
        assert sorted(clean_stale(target)) == sorted([of_zombie, reused])
        assert live.exists()
    finally:
        os.waitpid(zombie, 0)


def test_kill_9_during_the_hdf5_write_leaves_a_temporary_that_the_next_run_removes(tmp_path):
    """A real kill -9 in the middle of write_result; the rerun of the same target cleans up."""
    code = textwrap.dedent(f"""
        import os, signal
        import h5py
        from fsmrac_cli.config import load_scenario
        from fsmrac_cli.running import simulate
        from fsmrac_cli import storage

        result = simulate(load_scenario({str(CONFIGS / 'mfc_challenge_step.yaml')!r}, ["duration=0.5"]))
        create_group = h5py.Group.create_group

        def killed(self, name, *args, **kwargs):  # the signals are written; die before the metrics
            if name == "metrics":
                os.kill(os.getpid(), signal.SIGKILL)
            return create_group(self, name, *args, **kwargs)

        h5py.Group.create_group = killed
        storage.write_result(result, {str(tmp_path / 'run.h5')!r})
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert done.returncode == -signal.SIGKILL, done.stderr[-500:]
    left = [p.name for p in tmp_path.iterdir()]
    assert len(left) == 1 and left[0].startswith(".run.h5.") and left[0].endswith(".tmp")
    assert not (tmp_path / "run.h5").exists()
    result = invoke("run", CONFIGS / "mfc_challenge_step.yaml", "--set", "duration=0.5", "--set", "name=run",
                    "--out", tmp_path, "--no-plots")
    assert result.exit_code == 0, result.output
    assert [p.name for p in tmp_path.iterdir()] == ["run.h5"]
    with h5py.File(tmp_path / "run.h5") as f:
        assert f.attrs["status"] == "ok"


def _children(pid: int) -> set[int]:
    out = set()
    for task in Path(f"/proc/{pid}/task").iterdir():
        text = (task / "children").read_text().split()
        out |= {int(t) for t in text}
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state != "Z"


@pytest.mark.skipif(not Path("/proc/self/task").exists(), reason="needs Linux /proc")
def test_sweep_workers_die_with_a_killed_parent(tmp_path):
    code = textwrap.dedent(f"""
        from fsmrac_cli.sweep.run import run_sweep
        from fsmrac_cli.sweep.spec import load_sweep
        spec = load_sweep({str(CONFIGS / 'challenge.yaml')!r}, ["actuator.omega=40,45,50,55,60,65"], None,
                          ["duration=2000", "output.decimate=10000"], {str(tmp_path / 'sweep')!r})
        run_sweep(spec, workers=2, plots=False)
    """)
    parent = subprocess.Popen([sys.executable, "-c", code], cwd=ROOT)
    workers: set[int] = set()
    try:
        for _ in range(600):  # until both workers exist (bounded: 60 s)
            workers = _children(parent.pid)
            if len(workers) >= 2:
                break
            time.sleep(0.1)
        assert len(workers) >= 2
        time.sleep(1.0)  # let them start their runs
        os.kill(parent.pid, signal.SIGKILL)
        parent.wait(timeout=30)
        for _ in range(300):  # bounded: 30 s
            if not any(_alive(w) for w in workers):
                break
            time.sleep(0.1)
        assert not any(_alive(w) for w in workers)
    finally:
        if parent.poll() is None:
            parent.kill()
        for worker in workers:  # never leave orphans behind, even when the test fails
            if _alive(worker):
                os.kill(worker, signal.SIGKILL)
    finished = set((tmp_path / "sweep" / "runs").glob("*.h5"))
    time.sleep(2.0)
    assert set((tmp_path / "sweep" / "runs").glob("*.h5")) == finished and len(finished) < 6  # nobody went on


def test_resumed_rows_report_their_own_seconds(tmp_path):
    from fsmrac_cli.sweep.run import run_sweep
    from fsmrac_cli.sweep.spec import load_sweep

    def sweep():
        return run_sweep(load_sweep(CONFIGS / "challenge.yaml", ["actuator.omega=40,50"], None,
                                    ["duration=0.5", "output.decimate=100"], tmp_path), workers=1, plots=False)

    first, again = sweep(), sweep()
    assert (first.ran, again.skipped) == (2, 2)
    assert [r["seconds"] for r in again.rows] == [r["seconds"] for r in first.rows]
    assert all(r["seconds"] > 0 for r in first.rows)


# -- the kernel directory stays bounded ------------------------------------------------
def _fake_module(directory: Path, stem: str, used: float) -> list[Path]:
    """A generated module with Python's and numba's cached files, last used ``used`` s ago."""
    module = directory / f"{stem}.py"
    module.write_text("x = 1\n")
    cached = [directory / "__pycache__" / f"{stem}.kernel_1-20.py311.nbi",
              directory / "__pycache__" / f"{stem}.kernel_1-20.py311.1.nbc",
              directory / "__pycache__" / f"{stem}.cpython-311.pyc"]
    for path in cached:
        path.write_bytes(b"0")
    when = time.time() - used
    os.utime(module, (when, when))
    return [module, *cached]


def test_past_the_kept_count_the_least_recently_used_modules_go_with_their_cached_files(tmp_path):
    from fsmrac_cli.caches import prune_kernels

    (tmp_path / "__pycache__").mkdir()
    ages = {"fsmrac_kernel_a": 9000.0, "fsmrac_kernel_b": 8000.0, "fsmrac_helper_c": 7000.0,
            "fsmrac_kernel_d": 60.0, "fsmrac_kernel_e": 10.0}
    files = {stem: _fake_module(tmp_path, stem, age) for stem, age in ages.items()}
    other = tmp_path / "__pycache__" / "fsmrac_kernel_abc.kernel_1-20.py311.nbi"  # another stem's prefix
    other.write_bytes(b"0")
    assert prune_kernels(tmp_path, keep=3, recent=3600.0) == 2   # a and b, the two least recently used
    assert not any(p.exists() for stem in ("fsmrac_kernel_a", "fsmrac_kernel_b") for p in files[stem])
    assert all(p.exists() for stem in ("fsmrac_helper_c", "fsmrac_kernel_d", "fsmrac_kernel_e") for p in files[stem])
    assert other.exists()
    # over the count, but used within the last hour: kept (another process may be loading it)
    assert prune_kernels(tmp_path, keep=1, recent=3600.0) == 1 and not files["fsmrac_helper_c"][0].exists()
    assert files["fsmrac_kernel_d"][0].exists() and files["fsmrac_kernel_e"][0].exists()


def test_loading_a_kernel_marks_it_used_and_keeps_the_time_numba_checks(tmp_path, monkeypatch):
    from fsmrac_cli.simulation import engine

    monkeypatch.setenv("FSMRAC_KERNEL_CACHE", str(tmp_path))
    _, path = engine.load_generated("x = 1\n", "0" * 64, prefix="fsmrac_probe")
    long_ago = time.time() - 86400.0
    os.utime(path, (long_ago, long_ago))
    monkeypatch.delitem(sys.modules, path.stem)
    before = os.stat(path)
    engine.load_generated("x = 1\n", "0" * 64, prefix="fsmrac_probe")
    after = os.stat(path)
    assert after.st_mtime_ns == before.st_mtime_ns              # numba's stamp of the source unchanged
    assert after.st_atime > time.time() - 60 > before.st_atime  # the use recorded


# -- the compile lock never stops a run ----------------------------------------------------
def test_the_compile_lock_gives_up_on_a_stuck_holder_and_on_a_file_system_without_locks(tmp_path, monkeypatch):
    import errno
    import fcntl

    from fsmrac_cli.simulation import engine

    module = tmp_path / "fsmrac_kernel_x.py"
    module.write_text("x = 1\n")
    holder = open(module, "rb")
    fcntl.flock(holder, fcntl.LOCK_EX)  # another open file holds it (a stopped process, say)
    monkeypatch.setattr(engine, "LOCK_WAIT_SECONDS", 0.2)
    start = time.monotonic()
    with engine._exclusive(module) as held:
        waited = time.monotonic() - start
    assert 0.2 <= waited < 5.0 and held.closed
    holder.close()

    def no_locks(*args):
        raise OSError(errno.ENOLCK, "No locks available")

    monkeypatch.setattr(fcntl, "flock", no_locks)
    start = time.monotonic()
    with engine._exclusive(module):
        pass
    assert time.monotonic() - start < 0.1
    with engine._exclusive(tmp_path / "gone.py") as held:  # the module removed meanwhile: no lock
        assert held is None


def test_a_module_pruned_between_the_check_and_the_import_is_written_again(tmp_path, monkeypatch):
    from fsmrac_cli.simulation import engine

    monkeypatch.setenv("FSMRAC_KERNEL_CACHE", str(tmp_path))
    _, path = engine.load_generated("x = 41\n", "1" * 64, prefix="fsmrac_probe")
    monkeypatch.delitem(sys.modules, path.stem)
    real = engine.importlib.util.spec_from_file_location

    def pruned_meanwhile(name, location):  # another process removes the file after the existence check
        Path(location).unlink(missing_ok=True)
        monkeypatch.setattr(engine.importlib.util, "spec_from_file_location", real)
        return real(name, location)

    monkeypatch.setattr(engine.importlib.util, "spec_from_file_location", pruned_meanwhile)
    module, again = engine.load_generated("x = 41\n", "1" * 64, prefix="fsmrac_probe")
    assert again == path and path.read_text() == "x = 41\n" and module.x == 41
