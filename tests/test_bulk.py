"""Issue 18, outside the kernel: noise drawn in place per batch (the same values as drawn
per chunk, bit for bit), the gust filter designed once, and one batch record per task for
sweep runs without traces (resumable, exact: a rerun after losing batches gives the
uninterrupted sweep's summary); sweeps that keep traces still write one file per run."""

from __future__ import annotations

import csv
import errno
import io
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from fsmrac_cli import storage
from fsmrac_cli.config import load_scenario
from fsmrac_cli.running import runner
from fsmrac_cli.signals import disturbances
from fsmrac_cli.signals.noise import NoiseModel, Stream
from fsmrac_cli.storage import RECORD_FORMAT, clean_stale_in, read_record, read_summary
from fsmrac_cli.sweep.execute import execute, read_records, read_row
from fsmrac_cli.sweep.run import run_sweep
from fsmrac_cli.sweep.spec import load_sweep

from conftest import CONFIGS, ROOT, make

#: noise models of every mode, with the controller sample times that take each branch of the held stream
NOISES = [
    (NoiseModel(0.01, 7, True), 1e-4),
    (NoiseModel(0.01, 7, True, "density", 1e-4), 3e-4),
    (NoiseModel(0.01, 7, True, "fixed_rate", 1e-4), 1e-4),   # ratio 1: a plain Gaussian stream
    (NoiseModel(0.01, 7, True, "fixed_rate", 1e-4), 3e-4),   # a draw every 3rd step read
    (NoiseModel(0.01, 7, True, "fixed_rate", 4e-4), 1e-4),   # each draw held over 4 samples
    (NoiseModel(0.01, 7, True, "fixed_rate", 1e-4), 2.5e-4),  # no integer ratio
    (NoiseModel(0.0, 0, True), 1e-4),
]
#: cuts of 1000 samples into calls, at odd places
CUTS = [[1000], [1, 999], [7, 64, 1, 500, 428], [333, 333, 334], [999, 1]]


def _per_chunk(model, sample_time, cut):
    draw = model.stream(sample_time)
    return np.concatenate([draw(n) for n in cut])


def _in_place(model, sample_time, cut):
    stream = model.stream(sample_time)
    out = np.full(sum(cut), np.nan)
    start = 0
    for n in cut:
        stream.fill(out[start:start + n])
        start += n
    return out


@pytest.mark.parametrize("model, sample_time", NOISES, ids=lambda v: getattr(v, "mode", None) or f"{v:g}")
def test_in_place_draws_equal_the_per_chunk_draws_bit_for_bit(model, sample_time):
    reference = _per_chunk(model, sample_time, [1000])
    if model.std:
        assert np.std(reference) == pytest.approx(model.sample_std(sample_time), rel=0.15)
    for cut in CUTS:
        assert _per_chunk(model, sample_time, cut).tobytes() == reference.tobytes(), cut
        assert _in_place(model, sample_time, cut).tobytes() == reference.tobytes(), cut


def test_the_gaussian_stream_is_the_scaled_generator_output():
    from fsmrac_cli.seeding import generator

    expected = 0.01 * generator(7, "noise").standard_normal(70_000)  # the draw as it was before the Stream
    assert isinstance(NoiseModel(0.01, 7, True).stream(1e-4), Stream)
    assert _in_place(NoiseModel(0.01, 7, True), 1e-4, [65_536, 4_464]).tobytes() == expected.tobytes()


def test_a_batch_fills_every_running_stream_in_place_and_skips_stopped_runs():
    models = [NoiseModel(0.01, seed, True) for seed in (3, 4, 5)]
    draws = [[m.stream(1e-4)] for m in models]
    plain = [[lambda n, s=m.stream(1e-4): s(n)] for m in models]  # a block's plain callable: draw(n)
    stream, other = np.zeros((1, 3, 100)), np.zeros((1, 3, 100))
    stop = np.array([-1, 5, -1])
    runner.fill_streams(draws, stop, stream, 37)
    runner.fill_streams(plain, stop, other, 37)
    assert stream.tobytes() == other.tobytes()
    assert stream[0, 1].tolist() == [0.0] * 100 and stream[0, 0, 37:].tolist() == [0.0] * 63
    assert stream[0, 2, :37].tobytes() == models[2].stream(1e-4)(37).tobytes()


def test_runs_cut_in_odd_chunks_are_bit_identical_to_whole_chunks(monkeypatch):
    scenario = make(duration=0.2, output={"plots": False, "decimate": 1})
    whole = runner.simulate(scenario)
    monkeypatch.setattr(runner, "CHUNK_SAMPLES", 333)  # chunk boundaries at odd places
    cut = runner.simulate(scenario)
    for name, values in whole.signals.items():
        assert cut.signals[name].tobytes() == values.tobytes(), name
    assert cut.metrics == whole.metrics


def test_the_gust_filter_is_designed_once_and_the_table_is_unchanged():
    from fsmrac_cli.signals.filters import butterworth_sos

    config = make().disturbance
    disturbances.gust_filter.cache_clear()
    first = disturbances.gust_table(config, 5.0)
    again = disturbances.gust_table(config.model_copy(update={"seed": 2}), 5.0)
    assert disturbances.gust_filter.cache_info().hits == 1 and disturbances.gust_filter.cache_info().misses == 1
    sos = disturbances.gust_filter(config.shape, config.order, config.corner, config.damping, config.grid)
    assert sos.tobytes() == butterworth_sos(config.order, config.corner / (2 * np.pi), 1 / config.grid).tobytes()
    assert np.max(np.abs(first[:int(round(config.peak_window / config.grid)) + 1])) == pytest.approx(np.deg2rad(15.0))
    assert first.tobytes() != again.tobytes()


# ---------------------------------------------------------------------------
# batch records
# ---------------------------------------------------------------------------
NONE = ["duration=0.5", "output.traces=none"]
SEEDS = "0:12"


def _spec(out: Path, overrides=NONE, seeds=SEEDS):
    return load_sweep(CONFIGS / "challenge.yaml", None, seeds, list(overrides), out)


def _csv_without_seconds(out: Path) -> bytes:
    """summary.csv, byte for byte, but for the wall-time column (a rerun's own)."""
    with open(out / "summary.csv", newline="") as f:
        rows = list(csv.reader(f))
    drop = rows[0].index("seconds")
    buffer = io.StringIO()
    csv.writer(buffer).writerows([r[:drop] + r[drop + 1:] for r in rows])
    return buffer.getvalue().encode()


def _debris(out: Path) -> list[str]:
    return sorted(p.name for p in out.rglob("*") if p.name.startswith(".") or p.suffix == ".tmp")


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    out = tmp_path_factory.mktemp("uninterrupted")
    outcome = run_sweep(_spec(out), workers=2, plots=False)
    return out, outcome


def test_runs_without_traces_write_one_record_per_batch(uninterrupted):
    out, outcome = uninterrupted
    records = sorted((out / "runs").iterdir())
    assert outcome.ran == 12 and outcome.count("ok") == 12
    # 12 runs on 2 workers: tasks of 3 (two tasks per worker at least), one record each, no run file
    assert [p.name.startswith("batch-") for p in records] == [True] * 4
    assert sorted(len(read_record(p)) for p in records) == [3, 3, 3, 3]
    with h5py.File(records[0]) as f:
        assert f.attrs["format"] == RECORD_FORMAT and f.attrs["runs"] == 3
        assert f["metrics/steps"].dtype == np.int64 and f["metrics/steps"][()].tolist() == [5001] * 3  # instants 0 .. 0.5 s
        assert {"key", "status", "config", "design", "code_hash", "seconds", "disturbance_seed"} <= set(f["runs"])
    by_key = {r["key"]: r for r in outcome.rows}
    for path in records:
        for run in read_record(path):
            assert by_key[run["key"]]["file"] == str(path)
            assert run["metrics"]["rms_error_deg"] == by_key[run["key"]]["rms_error_deg"]
            assert run["attrs"]["disturbance_seed"] == by_key[run["key"]]["seed"]


def test_a_record_holds_what_a_run_file_without_traces_holds(uninterrupted, tmp_path):
    out, outcome = uninterrupted
    spec = _spec(tmp_path)
    jobs = [(r.key, r.scenario.to_dict(), str(tmp_path / "runs" / f"{r.key}.h5")) for r in spec.runs[:3]]
    files = execute(jobs, "test", workers=1)  # no records: a file per run, as before
    recorded = read_records(out / "runs")
    for key, _, path in jobs:
        assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == sorted(f"{k}.h5" for k, _, _ in jobs)
        assert files[key]["status"] == "ok"
        mine, theirs = dict(recorded[key]), read_row(Path(path))
        assert Path(mine.pop("file")).name.startswith("batch-") and theirs.pop("file") == path
        mine.pop("seconds"), theirs.pop("seconds")
        assert mine == theirs
        run = next(r for p in (out / "runs").iterdir() for r in read_record(p) if r["key"] == key)
        single = read_summary(Path(path))
        assert run["metrics"] == single["metrics"]
        for name in ("status", "divergence_reason", "code_hash", "controller", "controller_label", "design",
                     "disturbance_seed", "noise_seed"):
            assert run["attrs"][name] == single["attrs"][name], name
        config = tmp_path / f"{key}.yaml"  # the stored config loads back with fsmrac: the same run
        config.write_text(run["attrs"]["config"])
        again = load_scenario(config)
        assert runner.run_identity(again)[:16] == key and again.output.dir == str(out / "runs")


def test_a_rerun_after_losing_batches_recomputes_them_to_the_same_summary(uninterrupted, tmp_path):
    """A kill after k of n batches leaves k records (each renamed into place whole) and perhaps
    the temporary of a dead writer; the rerun runs exactly the lost batches."""
    out, _ = uninterrupted
    spec = _spec(tmp_path)
    run_sweep(spec, workers=2, plots=False)
    records = sorted((tmp_path / "runs").iterdir())
    assert [p.name for p in records] == sorted(p.name for p in (out / "runs").iterdir())  # the same batches
    reference = _csv_without_seconds(tmp_path)
    lost = records[1:3]
    for path in lost:
        path.unlink()
    dead = tmp_path / "runs" / f".{lost[0].name}.{storage._HOST}-999999999.abcdefgh.tmp"
    dead.write_bytes(b"half a record")
    again = run_sweep(_spec(tmp_path), workers=2, plots=False)
    assert (again.ran, again.skipped) == (6, 6)
    assert sorted((tmp_path / "runs").iterdir()) == records and _debris(tmp_path) == []
    assert _csv_without_seconds(tmp_path) == reference
    resumed = run_sweep(_spec(tmp_path), workers=1, plots=False)  # all complete, whatever the worker count
    assert (resumed.ran, resumed.skipped) == (0, 12) and _csv_without_seconds(tmp_path) == reference


def test_a_damaged_record_is_recomputed_and_a_record_that_cannot_be_written_fails_its_runs(tmp_path, monkeypatch):
    run_sweep(_spec(tmp_path), workers=2, plots=False)
    reference = _csv_without_seconds(tmp_path)
    damaged = sorted((tmp_path / "runs").iterdir())[0]
    damaged.write_bytes(damaged.read_bytes()[:2000])
    assert damaged.name not in {Path(row["file"]).name for row in read_records(tmp_path / "runs").values()}
    original = storage.write_record

    def full(items, path):
        with storage.atomic_path(Path(path)) as tmp:
            tmp.write_bytes(b"partial")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(tmp))

    monkeypatch.setattr(storage, "write_record", full)
    failed = run_sweep(_spec(tmp_path), workers=1, plots=False)
    assert (failed.ran, failed.skipped, failed.count("failed")) == (3, 9, 3)
    assert all(r["message"].startswith("OSError: [Errno 28] No space left on device")
               for r in failed.rows if r["status"] == "failed")
    assert _debris(tmp_path) == []
    monkeypatch.setattr(storage, "write_record", original)
    again = run_sweep(_spec(tmp_path), workers=2, plots=False)
    assert (again.ran, again.skipped, again.count("ok")) == (3, 9, 12)
    assert _csv_without_seconds(tmp_path) == reference


def test_sweeps_that_keep_traces_still_write_one_file_per_run(tmp_path):
    outcome = run_sweep(_spec(tmp_path, ["duration=0.5", "output.decimate=100"], "0:3"), workers=1, plots=False)
    names = sorted(p.name for p in (tmp_path / "runs").iterdir())
    assert names == sorted(f"{r['key']}.h5" for r in outcome.rows)
    assert all(read_row(tmp_path / "runs" / name) is not None for name in names)
    with h5py.File(tmp_path / "runs" / names[0]) as f:
        assert f["signals/roll_angle"].shape == (51,)


@pytest.mark.parametrize("n, cap, workers, sizes", [
    (9, 32, 1, [4, 4, 1]),                     # fewer than a round: two tasks per worker at least
    (12, 32, 2, [3, 3, 3, 3]),
    (100, 28, 2, [28, 28, 22, 22]),            # a round of full tasks, the rest evenly
    (1000, 28, 2, [28] * 34 + [24, 24]),
    (1000, 32, 2, [32] * 30 + [20, 20]),
    (128, 32, 2, [32] * 4),
])
def test_task_sizes_keep_workers_even_and_the_largest_task_whatever_the_run_count(n, cap, workers, sizes):
    from fsmrac_cli.sweep.execute import task_sizes

    assert task_sizes(n, cap, workers) == sizes


def test_only_temporaries_of_dead_writers_are_cleaned(tmp_path):
    host = storage._HOST
    dead = tmp_path / f".batch-0123.h5.{host}-999999999.abcdefgh.tmp"
    live = tmp_path / f".batch-0123.h5.{host}-{os.getpid()}.abcdefgh.tmp"
    elsewhere = tmp_path / ".a.h5.otherhost-1.abcdefgh.tmp"
    kept = tmp_path / ".hidden"
    for path in (dead, live, elsewhere, kept):
        path.write_bytes(b"x")
    assert clean_stale_in(tmp_path) == [dead]
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(p.name for p in (live, elsewhere, kept))


FSMRAC = Path(sys.executable).parent / "fsmrac"


def test_a_sweep_killed_after_k_of_n_batches_resumes_to_the_uninterrupted_summary(tmp_path):
    longer = ["duration=100", "output.traces=none"]
    reference = tmp_path / "reference"
    run_sweep(_spec(reference, longer), workers=1, plots=False)  # 3 batches of 4 on one worker
    out = tmp_path / "killed"
    cmd = [str(FSMRAC), "sweep", str(CONFIGS / "challenge.yaml"), "--seeds", SEEDS, "--set", longer[0], "--set",
           longer[1], "--workers", "1", "--out", str(out), "--no-plots", "--no-progress"]
    process = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    runs = out / "runs"
    for _ in range(6000):  # until the first of the 3 batches is recorded (bounded: 600 s)
        if process.poll() is not None or (runs.exists() and list(runs.glob("batch-*.h5"))):
            break
        time.sleep(0.1)
    process.send_signal(signal.SIGKILL)
    process.communicate(timeout=600)
    kept = sorted(runs.glob("batch-*.h5"))
    assert 1 <= len(kept) < 3 and all(len(read_record(p)) == 4 for p in kept)
    finished = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert finished.returncode == 0, finished.stderr[-2000:]
    assert f"{12 - 4 * len(kept)} run now, {4 * len(kept)} already complete" in finished.stdout
    assert _debris(out) == []
    assert sorted(p.name for p in runs.iterdir()) == sorted(p.name for p in (reference / "runs").iterdir())
    assert (_csv_without_seconds(out).replace(str(out).encode(), b"") ==
            _csv_without_seconds(reference).replace(str(reference).encode(), b""))


def test_a_dask_cluster_writes_the_local_pool_s_records(uninterrupted, tmp_path):
    distributed = pytest.importorskip("distributed")
    out, local = uninterrupted
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1", processes=True,
                                  dashboard_address=None) as cluster:
        remote = run_sweep(_spec(tmp_path), scheduler=cluster.scheduler_address, plots=False)
    assert remote.ran == 12
    assert sorted(p.name for p in (tmp_path / "runs").iterdir()) == sorted(p.name for p in (out / "runs").iterdir())
    assert (_csv_without_seconds(tmp_path).replace(str(tmp_path).encode(), b"") ==
            _csv_without_seconds(out).replace(str(out).encode(), b""))
