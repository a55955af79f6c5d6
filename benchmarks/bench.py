"""fsmrac benchmark: one process, one run, one table (written to results/benchmarks.md).

Measures the compiled kernel on the challenge scenarios, the two peers of
fsmrac_cli/peers.py (python-control nlsys closed loop, plain NumPy loop) per
simulated plant step, their agreement with the kernel, the JIT compile and
cache-load costs, end-to-end command times (cold and warm numba cache), and
cost/memory against simulated time. Nothing here is asserted: it is measured.

    make bench            # or: .venv/bin/python benchmarks/bench.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

from fsmrac_cli import peers  # noqa: E402
from fsmrac_cli.config import load_scenario  # noqa: E402
from fsmrac_cli.running import prepare, runner, simulate  # noqa: E402

FSMRAC = ROOT / "configs" / "challenge.yaml"
MRAC = ROOT / "configs" / "mrac_challenge_step.yaml"
MFC = ROOT / "configs" / "mfc_challenge_step.yaml"
BIN = Path(sys.executable).parent


def median_time(fn, repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numba

    return (f"{cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"NumPy {np.__version__}, numba {numba.__version__}, {platform.system()} {platform.machine()}")


KERNEL_CODE = """
import statistics, sys, time
from fsmrac_cli.config import load_scenario
from fsmrac_cli.running import prepare, simulate
scenario = load_scenario(sys.argv[1], ["output.plots=false"])
prepared = prepare(scenario)
start = time.perf_counter()
while time.perf_counter() - start < 1.0:  # warm-up
    simulate(scenario, prepared=prepared)
runs = [simulate(scenario, prepared=prepared) for _ in range(int(sys.argv[2]))]
print(scenario.n_steps, statistics.median(r.kernel_seconds for r in runs), min(r.kernel_seconds for r in runs),
      statistics.median(r.loop_seconds for r in runs))
"""


def kernel_rows(repeats: int):
    """Each scenario in its own fresh process, as a `fsmrac run` would be.

    The runner touches the output arrays before calling the kernel: on this VM
    the first write to freshly mapped memory sometimes costs ~2 ms per MiB (host
    page faults), and inside the kernel that made its timing bimodal (21 or
    45 ms for the same FS-MRAC run, whose 13 MiB of output dominate).
    """
    rows = []
    for label, path in (("FS-MRAC (N = 10)", FSMRAC), ("MRAC", MRAC), ("MFC", MFC)):
        out = subprocess.run([sys.executable, "-c", KERNEL_CODE, str(path), str(repeats)], capture_output=True,
                             text=True, cwd=ROOT, check=True).stdout.split()
        steps, kernel, best, loop = int(out[0]), float(out[1]), float(out[2]), float(out[3])
        rows.append((label, steps, kernel, steps / kernel, loop, best))
    return rows


def c_library():
    """benchmarks/c_loop.c built with cc -O3 -march=native and loaded (ctypes), or None without a C
    compiler: ``fsmrac_loop`` (the algorithm) and ``fsmrac_loop_full`` (the kernel's whole work)."""
    import ctypes
    import shutil

    compiler = shutil.which("cc") or shutil.which("gcc")
    if compiler is None:
        return None
    with tempfile.TemporaryDirectory() as build:
        library = Path(build) / "libfsmrac_loop.so"
        subprocess.run([compiler, "-O3", "-march=native", "-shared", "-fPIC", "-o", str(library),
                        str(ROOT / "benchmarks" / "c_loop.c"), "-lm"], check=True)
        lib = ctypes.CDLL(str(library))
    d, n, arr = ctypes.c_double, ctypes.c_long, np.ctypeslib.ndpointer(dtype=np.float64, flags="C")
    lib.fsmrac_loop.restype = d
    lib.fsmrac_loop.argtypes = [n, d, n, arr, arr, arr, d, d, arr, n, d, arr, arr, arr, arr, d, d, d, d, d, d,
                                n, d, arr, arr, arr, arr, arr, arr]
    lib.fsmrac_loop_full.restype = n
    lib.fsmrac_loop_full.argtypes = [n, d, n, n, arr, arr, d, arr, d, d, arr, n, d, arr, arr, arr, arr, d, d, d, d,
                                     d, d, d, n, d, arr, arr, arr, arr, arr, arr, arr, arr, arr, arr]
    return lib


def c_full_loop(lib, overrides=()):
    """The FS-MRAC scenario (``overrides`` applied) as ``fsmrac_loop_full`` runs it, on the kernel's own
    inputs and parameters: (scenario, prepared, once), ``once()`` -> (seconds, stop, metrics, record,
    weights), the record's columns those of the kernel's (time, command, p, phi, ...)."""
    scenario = load_scenario(FSMRAC, ["output.plots=false", *overrides])
    prepared = prepare(scenario)
    law = prepared.law
    nominal, fourier = law.nominal, law.basis_parts[0]
    command, noise = peers._signals(prepared, scenario.n_steps // scenario.steps_per_sample + 1)
    data = runner.run_data(prepared)
    lay = data.compiled.layout
    values = dict(zip([local for local, _, _ in lay.params], data.values("params")))
    values.update(zip([local for local, _, _ in lay.sparams], data.values("sparams")))
    limits = np.array([values[f"lim_max_{name}"] for name in ("phi", "p", "ail", "w2")])
    rows = scenario.n_steps // scenario.output.decimate + 1

    def once():
        metrics, record, weights = np.zeros(10), np.zeros((rows, 13)), np.zeros((rows, law.n_basis))
        work = [np.zeros(law.n_basis), np.zeros(law.n_basis)] + [np.zeros(fourier.N) for _ in range(4)]
        start = time.perf_counter()
        stop = lib.fsmrac_loop_full(
            scenario.n_steps, scenario.plant_step, scenario.steps_per_sample, scenario.output.decimate, command,
            noise, values["plant_L"], prepared.plant.wing_rock, prepared.actuator.omega, prepared.actuator.zeta,
            prepared.disturbance.table, prepared.disturbance.table.size, prepared.disturbance.table_step,
            np.ascontiguousarray(law.reference.A.ravel()), law.reference.B, nominal.k_plant, nominal.k_ref,
            nominal.k_int, nominal.k_cmd, law.leak_a, law.leak_c, law.pb[0], law.pb[1], values["sens_integrate"],
            fourier.N, fourier.omega0, limits, metrics, record, weights, *work)
        return time.perf_counter() - start, stop, metrics, record, weights

    return scenario, prepared, once


def c_peer(repeats: int):
    """The C loops beside the kernel (FS-MRAC), same inputs: times, differences, ratios in turn."""
    lib = c_library()
    if lib is None:
        return None
    scenario = load_scenario(FSMRAC, ["output.plots=false", "output.decimate=1"])
    prepared = prepare(scenario)
    law = prepared.law
    nominal, fourier = law.nominal, law.basis_parts[0]
    ref_a, ref_b, k_ref = law.reference.A, law.reference.B, nominal.k_ref
    samples = scenario.n_steps // scenario.steps_per_sample + 1
    command, noise = peers._signals(prepared, samples)

    def once():
        out = np.zeros(samples)
        work = [np.zeros(law.n_basis)] + [np.zeros(fourier.N) for _ in range(4)]
        start = time.perf_counter()
        lib.fsmrac_loop(scenario.n_steps, scenario.plant_step, scenario.steps_per_sample, command, noise,
                        prepared.plant.wing_rock, prepared.actuator.omega, prepared.actuator.zeta,
                        prepared.disturbance.table, prepared.disturbance.table.size, prepared.disturbance.table_step,
                        np.ascontiguousarray(ref_a.ravel()), ref_b, nominal.k_plant, k_ref, nominal.k_int,
                        nominal.k_cmd, law.leak_a, law.leak_c, law.pb[0], law.pb[1], fourier.N, fourier.omega0, out,
                        *work)
        return time.perf_counter() - start, out

    # the same loop with the kernel's whole work per step (norm, metrics, bounds, record), on the
    # timed scenario itself (its own decimation): a comparison of equal work
    full_scenario, full_prepared, once_full = c_full_loop(lib)

    once()
    seconds = statistics.median(once()[0] for _ in range(repeats))
    _, roll = once()
    delta = float(np.max(np.abs(simulate(scenario, prepared=prepared).signals["roll_angle"] - roll)))
    once_full()
    full_seconds = statistics.median(once_full()[0] for _ in range(repeats))
    _, _, _, record, weights = once_full()
    alone = simulate(full_scenario, prepared=full_prepared)
    full_delta = max(float(np.max(np.abs(alone.signals["roll_angle"] - record[:, 3]))),
                     float(np.max(np.abs(alone.weights - weights))))
    # the target beside its reference: kernel and C loop in turn in this process, ratio pair by pair
    # (pairing keeps the ratio meaningful when the machine's speed drifts)
    # (the default rounding, fused multiply-adds like the C loop's -O3 -march=native, and
    # fused_multiply_add: false, each operation rounded on its own)
    timed = [load_scenario(FSMRAC, ["output.plots=false"] + extra)
             for extra in ([], ["simulation.fused_multiply_add=false"])]
    timed_prepared = [prepare(s) for s in timed]
    for s, p in zip(timed, timed_prepared):
        simulate(s, prepared=p)
    ratios: tuple[list, list, list] = ([], [], [])
    for _ in range(repeats):
        for s, p, out in zip(timed, timed_prepared, ratios):
            kernel = simulate(s, prepared=p).kernel_seconds
            out.append(kernel / once()[0])
        ratios[2].append(simulate(timed[0], prepared=timed_prepared[0]).kernel_seconds / once_full()[0])

    def median_of(calls: int = 5) -> float:
        """The C loop's median time now (for a target whose other side runs elsewhere)."""
        return statistics.median(once()[0] for _ in range(calls))

    return (scenario.n_steps, seconds, delta, statistics.median(ratios[0]), statistics.median(ratios[1]), median_of,
            full_seconds, full_delta, statistics.median(ratios[2]))


SUITE_CODE = """
import os, subprocess, sys, tempfile, time
from pathlib import Path
kernels, numba_cache = tempfile.mkdtemp(), tempfile.mkdtemp()
env = {**os.environ, "FSMRAC_KERNEL_CACHE": kernels, "NUMBA_CACHE_DIR": numba_cache}
start = time.perf_counter()
done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-n", "auto", "--dist", "loadfile",
                       "--no-loadscope-reorder"],
                      env=env, cwd=sys.argv[1],
                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
seconds = time.perf_counter() - start
modules = len(list(Path(kernels).glob("fsmrac_kernel_*.py")))
signatures = len([p for p in Path(numba_cache).rglob("fsmrac_kernel_*.nbc")])
print(seconds, modules, signatures, done.returncode)
"""


def suite_rows():
    """The test suite on empty kernel and numba caches (a fresh machine): wall time, distinct kernel
    modules generated, compiled kernel signatures."""
    out = subprocess.run([sys.executable, "-c", SUITE_CODE, str(ROOT)], capture_output=True, text=True,
                         check=True).stdout.split()
    return float(out[0]), int(out[1]), int(out[2]), int(out[3])


def peer_rows(kernel_steps_per_second: float, quick: bool):
    """Peers on a short window; compare per simulated plant step."""
    out = []
    window = {"numpy": 0.5 if quick else 2.0, "control": 0.2 if quick else 1.0}
    for name, fn, key in (("plain NumPy loop", peers.numpy_loop, "numpy"),
                          ("python-control nlsys + input_output_response", peers.python_control_loop, "control")):
        scenario = load_scenario(FSMRAC, [f"duration={window[key]}", "output.plots=false", "output.decimate=1"])
        prepared = prepare(scenario)
        start = time.perf_counter()
        _, roll = fn(prepared)
        seconds = time.perf_counter() - start
        result = simulate(scenario, prepared=prepared)
        delta = float(np.max(np.abs(result.signals["roll_angle"] - roll)))
        per_second = scenario.n_steps / seconds
        out.append((name, scenario.n_steps, seconds, per_second, kernel_steps_per_second / per_second, delta))
    return out


def run(cmd, env=None) -> float:
    start = time.perf_counter()
    subprocess.run(cmd, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env, cwd=ROOT)
    return time.perf_counter() - start


def jit_rows():
    """Compile (empty cache) and load (warm cache) costs of the kernel, in fresh processes."""
    code = ("import time; t0 = time.perf_counter();"
            "from fsmrac_cli.config import load_scenario; from fsmrac_cli.running import simulate;"
            f"s = load_scenario(r'{FSMRAC}', ['duration=0.01']); t1 = time.perf_counter(); simulate(s);"
            "t2 = time.perf_counter(); simulate(s); t3 = time.perf_counter();"
            "print((t2 - t1) - (t3 - t2))")
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        cold = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=ROOT).stdout)
        warm = float(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, cwd=ROOT).stdout)
    return cold, warm


def end_to_end_rows(out_dir: Path):
    fsmrac = str(BIN / "fsmrac")
    commands = [
        ("fsmrac --help", [fsmrac, "--help"]),
        ("fsmrac run configs/challenge.yaml --no-plots", [fsmrac, "run", str(FSMRAC), "--no-plots", "--out", str(out_dir)]),
        ("fsmrac run configs/challenge.yaml", [fsmrac, "run", str(FSMRAC), "--out", str(out_dir)]),
    ]
    rows = []
    for label, cmd in commands:
        with tempfile.TemporaryDirectory() as cache:
            env = {**os.environ, "NUMBA_CACHE_DIR": cache}
            cold = run(cmd, env)
            warm = statistics.median(run(cmd, env) for _ in range(3))
        rows.append((label, cold, warm))
    return rows


def scaling_rows(durations):
    """Wall time and peak memory of one run per duration, each in a fresh process."""
    # peak resident memory from VmHWM (ru_maxrss would include the forking parent's)
    code = ("import sys, time; from fsmrac_cli.config import load_scenario;"
            "from fsmrac_cli.running import simulate;"
            f"s = load_scenario(r'{FSMRAC}', ['duration=' + sys.argv[1], 'output.decimate=1000']);"
            "simulate(load_scenario(r'%s', ['duration=0.01']));"
            "t = time.perf_counter(); r = simulate(s); t = time.perf_counter() - t;"
            "hwm = [l for l in open('/proc/self/status') if l.startswith('VmHWM')][0].split()[1];"
            "print(t, r.kernel_seconds, int(hwm) / 1024, r.status)" % FSMRAC)
    rows = []
    for duration in durations:
        out = subprocess.run([sys.executable, "-c", code, str(duration)], capture_output=True, text=True, cwd=ROOT).stdout.split()
        rows.append((duration, float(out[0]), float(out[1]), float(out[2]), out[3]))
    return rows


def sweep_scale_rows(kernel_seconds: float):
    """A 100-run grid of the 50 s challenge (100 gust/noise seeds) on all cores, end to end."""
    cores = os.cpu_count() or 1
    with tempfile.TemporaryDirectory() as out:
        cmd = [str(BIN / "fsmrac"), "sweep", str(FSMRAC), "--seeds", "0:100", "--set", "output.decimate=100",
               "--out", out, "--no-plots", "--no-progress"]
        seconds = run(cmd)
        runs = len(list(Path(out, "runs").glob("*.h5")))
        resumed = run(cmd)
    ideal = 100 * kernel_seconds / cores
    return seconds, runs, resumed, ideal, cores


BATCH_CODE = """
import statistics, sys, time
from fsmrac_cli.config import load_scenario
from fsmrac_cli.running import runner
base = load_scenario(sys.argv[1], ["output.plots=false", "output.traces=none"] + sys.argv[2:])
def prepared(i):
    s = base.model_copy(update={"noise": base.noise.model_copy(update={"seed": 100 + i}),
                                "disturbance": base.disturbance.model_copy(update={"seed": 200 + i})})
    return runner.prepare(s)
runs = [prepared(i) for i in range(64)]
runner.simulate_batch(runs[:1]); runner.simulate_batch(runs[:17])  # compiles kernel_1 and the SIMD kernel
out = []
for size in (1, 16, 32, 64):
    best = min(runner.simulate_batch(runs[:size])[0].kernel_seconds * size for _ in range(3 if size > 1 else 7))
    out.append((size, base.n_steps * size / best))
print(" ".join(f"{n}:{rate}" for n, rate in out))
"""


def batch_rows(sets=()):
    """Monte Carlo throughput (run-steps per second) of one batch call against the run alone, one process
    (``sets``: scenario overrides, e.g. the rounding that gives the SIMD batch kernel)."""
    out = subprocess.run([sys.executable, "-c", BATCH_CODE, str(FSMRAC), *sets], capture_output=True, text=True,
                         cwd=ROOT, check=True).stdout.split()
    return [(int(a), float(b)) for a, b in (item.split(":") for item in out)]


PHASES_CODE = """
import statistics, sys, tempfile, time
from pathlib import Path
import numpy as np
from fsmrac_cli.sweep.spec import load_sweep
from fsmrac_cli.running import runner
from fsmrac_cli.storage import write_record, write_result
from fsmrac_cli.signals.noise import GaussianStream
t = time.perf_counter()
spec = load_sweep(sys.argv[1], None, "0:65", ["output.traces=" + sys.argv[2], "output.decimate=" + sys.argv[3]] + sys.argv[4:], Path(tempfile.mkdtemp()))
validation = (time.perf_counter() - t) * 64 / 65
t = time.perf_counter(); first = runner.run_data(runner.prepare(spec.runs[64].scenario)); once = time.perf_counter() - t
t = time.perf_counter(); data = [runner.run_data(runner.prepare(r.scenario)) for r in spec.runs[:64]]; prepare = time.perf_counter() - t
runner.simulate_batch([d.prepared for d in data[:17]], data=data[:17])  # compiles kernel_1 and the SIMD kernel
t = time.perf_counter(); results = runner.simulate_batch([d.prepared for d in data], data=data); loop = time.perf_counter() - t
kernel = sum(r.kernel_seconds for r in results)
directory = Path(tempfile.mkdtemp())
t = time.perf_counter()
for i, r in enumerate(results):
    write_result(r, directory / f"{i}.h5")
hdf5 = time.perf_counter() - t
t = time.perf_counter()
for i in range(0, 64, 32):
    write_record([(str(j), results[j], 0.0) for j in range(i, i + 32)], directory / f"batch-{i}.h5")
record = time.perf_counter() - t
# the noise of the 64 runs drawn into the batch's buffer by NumPy's standard_normal (as before the
# compiled draws) against runner.fill_streams (signals/normal_draws.py), in turn; the same values
samples = spec.runs[0].scenario.n_steps // spec.runs[0].scenario.steps_per_sample + 1
def noise(compiled):
    draws = [r.values("streams") for r in (runner.run_data(d.prepared) for d in data)]
    buffer, stop = np.zeros((len(draws[0]), 64, runner.CHUNK_SAMPLES)), np.full(64, -1)
    t = time.perf_counter()
    for start in range(0, samples, runner.CHUNK_SAMPLES):
        count = min(runner.CHUNK_SAMPLES, samples - start)
        if compiled:
            runner.fill_streams(draws, stop, buffer, count)
        else:
            for b, run in enumerate(draws):
                for i, draw in enumerate(run):
                    out = buffer[i, b, :count]
                    if isinstance(draw, GaussianStream):
                        draw.rng.standard_normal(out=out)
                        np.multiply(out, draw.std, out=out)
                    else:
                        draw.fill(out)
    return time.perf_counter() - t, buffer
pairs = [(noise(False), noise(True)) for _ in range(3)]
assert all(np.array_equal(a[1], b[1]) for a, b in pairs)
before, after = statistics.median(p[0][0] for p in pairs), statistics.median(p[1][0] for p in pairs)
print(validation, once, prepare, kernel, loop - kernel, hdf5, record, before, after)
"""


def phase_rows(traces: str, decimate: int, sets=()):
    """Where the time of 64 challenge runs goes, in one process: sweep expansion and validation,
    the first run's components (one-off imports and compiled-function loads), component building
    (gust tables), kernel, signal drawing (command, noise), HDF5 files one per run against one batch
    record per 32 runs, and the noise drawn by NumPy against the compiled draws."""
    out = subprocess.run([sys.executable, "-c", PHASES_CODE, str(FSMRAC), traces, str(decimate), *sets],
                         capture_output=True, text=True, cwd=ROOT, check=True).stdout.split()
    return [float(x) for x in out]


def sweep_1000_rows(extra: list[str], c_timer=None):
    """`fsmrac sweep configs/challenge.yaml --seeds 0:N --no-plots` end to end, with the parent's and the
    largest worker's peak RSS (ru_maxrss of the process and its children), and the C loop's median
    time (``c_timer``) just before and just after the 1000-run sweep: this VM's speed swings within
    minutes, so its reference is timed around it, not at the start of the bench."""
    code = ("import resource, subprocess, sys, time; t = time.perf_counter();"
            "subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL);"
            "print(time.perf_counter() - t, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)")
    rows = []
    for n in (100, 1000):
        with tempfile.TemporaryDirectory() as out:
            cmd = [str(BIN / "fsmrac"), "sweep", str(FSMRAC), "--seeds", f"0:{n}", "--no-plots", "--no-progress",
                   "--out", out, *extra]
            parent = ("import resource, sys; from fsmrac_cli.cli import app; sys.argv = ['fsmrac'] + sys.argv[1:];"
                      "\ntry:\n    app()\nexcept SystemExit:\n    pass\n"
                      "print('RSS', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,"
                      " resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024)")
            c_before = c_timer() if c_timer is not None and n == 1000 else float("nan")
            start = time.perf_counter()
            done = subprocess.run([sys.executable, "-c", parent, *cmd[1:]], capture_output=True, text=True, cwd=ROOT)
            seconds = time.perf_counter() - start
            c_after = c_timer() if c_timer is not None and n == 1000 else float("nan")
            rss = [line for line in done.stdout.splitlines() if line.startswith("RSS")]
            parent_mib, worker_mib = (float(x) for x in rss[-1].split()[1:]) if rss else (float("nan"),) * 2
            files = len(list(Path(out, "runs").glob("*.h5")))
        rows.append((n, seconds, files, parent_mib, worker_mib, c_before, c_after))
    return rows


def sweep_memory_rows(sizes):
    """Peak memory of the sweep's parent process as the grid grows (runs of 1 s)."""
    code = ("import sys, tempfile; from fsmrac_cli.sweep import load_sweep; from fsmrac_cli.sweep.run import run_sweep;"
            "out = tempfile.mkdtemp();"
            f"spec = load_sweep(r'{FSMRAC}', [], '0:' + sys.argv[1], ['duration=1.0', 'output.decimate=100'], out);"
            "run_sweep(spec, plots=False);"
            "print([l for l in open('/proc/self/status') if l.startswith('VmHWM')][0].split()[1])")
    rows = []
    for size in sizes:
        kib = subprocess.run([sys.executable, "-c", code, str(size)], capture_output=True, text=True, cwd=ROOT).stdout
        rows.append((size, int(kib) / 1024))
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats and shorter peer windows")
    parser.add_argument("--suite", action="store_true",
                        help="also run the test suite on empty caches: cold time and compile count (minutes)")
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "benchmarks.md")
    args = parser.parse_args()
    repeats = 5 if args.quick else 15

    lines = ["# fsmrac benchmarks", "", f"Machine: {machine()}.", "",
             f"Generated by `make bench` (`benchmarks/bench.py`) on {time.strftime('%Y-%m-%d')}.", ""]

    # Populate the numba cache first, so that no measurement includes compilation.
    subprocess.run([sys.executable, "-c", "from fsmrac_cli.config import load_scenario;"
                    "from fsmrac_cli.running import simulate;"
                    f"[simulate(load_scenario(p, ['duration=0.01'])) for p in (r'{FSMRAC}', r'{MRAC}', r'{MFC}')]"],
                   check=True, cwd=ROOT)
    kernel = kernel_rows(repeats)
    lines += [f"## Kernel (50 s, plant step = sample time = 1e-4 s: 500,000 steps; {repeats} runs after 1 s of warm-up, "
              "each scenario in a fresh process, one core)", "",
              "| scenario | plant steps | kernel, median (ms) | plant steps / s | kernel, best (ms) | with signal drawing in Python (ms) |",
              "|---|---|---|---|---|---|"]
    lines += [f"| {label} | {steps:,} | {seconds * 1e3:.1f} | {rate / 1e6:.2f} M | {best * 1e3:.1f} | {loop * 1e3:.1f} |"
              for label, steps, seconds, rate, loop, best in kernel]
    c_loop = c_peer(repeats)
    if c_loop is not None:
        steps, seconds, delta, ratio, ratio_separate, c_timer, full_seconds, full_delta, ratio_full = c_loop
        lines += [f"| same FS-MRAC loop in C (`benchmarks/c_loop.c`, cc -O3 -march=native) | {steps:,} | "
                  f"{seconds * 1e3:.1f} | {steps / seconds / 1e6:.2f} M | | max abs(delta roll angle) {delta:.1e} rad |",
                  f"| the same in C with the kernel's whole work (`fsmrac_loop_full`: weight norm, every metric and "
                  f"bound, the record) | {steps:,} | {full_seconds * 1e3:.1f} | {steps / full_seconds / 1e6:.2f} M | | "
                  f"max abs(delta roll angle, weights) {full_delta:.1e} |",
                  "", f"FS-MRAC kernel time / C loop time, in turn in one process ({repeats} pairs, median of the "
                  f"pair ratios; target < 1.0): **{ratio:.2f}** with the default rounding (fused multiply-adds, "
                  f"as the C loop compiles), **{ratio_separate:.2f}** with `simulation.fused_multiply_add: false`; "
                  f"against the C loop doing the kernel's whole work: **{ratio_full:.2f}** (default rounding)."]
    lines += ["", "Kernel columns: time inside the compiled calls; the last column adds drawing the "
              "command and noise per chunk (the noise alone is 500,000 Gaussian draws, compiled: signals/normal_draws.py). "
              "The kernel time excludes the first touch of the output arrays (done just before the call; on "
              "this VM it sometimes costs ~2 ms per MiB), which the last column includes."]
    print("\n".join(lines[-8:]), flush=True)

    fs_rate = kernel[0][3]
    peer = peer_rows(fs_rate, args.quick)
    lines += ["", "## Peers (FS-MRAC challenge, same algorithm, per simulated plant step)", "",
              "| implementation | plant steps run | wall time (s) | plant steps / s | kernel is faster by | max abs(delta roll angle) vs kernel (rad) |",
              "|---|---|---|---|---|---|"]
    lines += [f"| {name} | {steps:,} | {seconds:.2f} | {rate:,.0f} | {ratio:,.0f}x | {delta:.1e} |"
              for name, steps, seconds, rate, ratio, delta in peer]
    print("\n".join(lines[-4:]), flush=True)

    cold, warm = jit_rows()
    lines += ["", "## JIT", "",
              f"- compile on an empty numba cache: {cold:.2f} s (first call minus second call, fresh process)",
              f"- load from the on-disk cache: {warm:.3f} s"]
    print("\n".join(lines[-2:]), flush=True)

    with tempfile.TemporaryDirectory() as out_dir:
        e2e = end_to_end_rows(Path(out_dir))
    lines += ["", "## End to end (fresh process each; cold = empty numba cache, warm = median of 3)", "",
              "| command | cold (s) | warm (s) |", "|---|---|---|"]
    lines += [f"| `{label}` | {c:.2f} | {w:.2f} |" for label, c, w in e2e]
    print("\n".join(lines[-4:]), flush=True)

    durations = [50, 500] if args.quick else [50, 500, 3000]
    scaling = scaling_rows(durations)
    lines += ["", "## Cost and memory against simulated time (FS-MRAC, 1e-4 s, output.decimate = 1000)", "",
              "| simulated time (s) | plant steps | simulate() (s) | kernel (s) | s per million steps | peak RSS (MiB) | status |",
              "|---|---|---|---|---|---|---|"]
    lines += [f"| {d:g} | {int(round(d / 1e-4)):,} | {t:.2f} | {k:.2f} | {t / (d / 1e-4) * 1e6:.3f} | {rss:.0f} | {status} |"
              for d, t, k, rss, status in scaling]
    print("\n".join(lines[-len(scaling):]), flush=True)

    seconds, runs, resumed, ideal, cores = sweep_scale_rows(kernel[0][2])
    ideal_best = 100 * kernel[0][5] / cores
    lines += ["", f"## Sweep scale (100 runs of the 50 s challenge, 100 seeds, {cores} worker processes, output.decimate = 100)", "",
              "| what | value |", "|---|---|",
              f"| wall time, end to end (start-up, 100 HDF5 files, summary) | {seconds:.2f} s |",
              f"| runs per second | {runs / seconds:.1f} |",
              f"| ideal: 100 x single-run kernel time (median) / {cores} cores | {ideal:.2f} s |",
              f"| ratio to that ideal | {seconds / ideal:.1f}x |",
              f"| ideal with the best kernel time ({kernel[0][5] * 1e3:.1f} ms) | {ideal_best:.2f} s |",
              f"| ratio to that ideal | {seconds / ideal_best:.1f}x |",
              f"| the same sweep again (all 100 runs complete: resumed, nothing redone) | {resumed:.2f} s |"]
    memory = sweep_memory_rows([50, 400])
    lines += [f"| peak memory of the sweep's parent process, {n} runs | {mib:.0f} MiB |" for n, mib in memory]
    print("\n".join(lines[-11:]), flush=True)

    fused = batch_rows()
    separate = batch_rows(["simulation.fused_multiply_add=false"])
    lines += ["", "## Batches (FS-MRAC challenge, Monte Carlo over gust and noise seeds, one process, one core, "
              "output.traces = none)", "",
              "| runs per call | fused multiply-add (default): run-steps / s | per run alone | "
              "`fused_multiply_add: false` (SIMD lanes): run-steps / s | per run alone | "
              "per fused run alone |", "|---|---|---|---|---|---|"]
    lines += [f"| {n} | {a / 1e6:.1f} M | {a / fused[0][1]:.2f}x | {b / 1e6:.1f} M | {b / separate[0][1]:.2f}x | "
              f"{b / fused[0][1]:.2f}x |" for (n, a), (_, b) in zip(fused, separate)]
    lines += ["", "Target: >= 2.5x the throughput of a run alone per core at 16 runs per call and more. With "
              "fused multiply-adds (the default, the shipped traces) a batch runs its runs one after another "
              "through the scalar kernel; without them, in groups of 16 on SIMD lanes, each run bit-identical "
              "to it alone (docs/performance.md)."]
    print("\n".join(lines[-len(fused) - 2:]), flush=True)

    cores = os.cpu_count() or 1
    for traces, decimate, extra in (("none", 10, ["--set", "output.traces=none"]),
                                    ("none", 10, ["--set", "output.traces=none",
                                                  "--set", "simulation.fused_multiply_add=false"]),
                                    ("all", 100, ["--set", "output.decimate=100"])):
        validation, once, build, kern, draw, hdf5, record, noise_before, noise_after = phase_rows(traces, decimate, extra[3::2])
        big = sweep_1000_rows(extra, c_loop[5] if c_loop is not None else None)
        c_around = (big[-1][5] + big[-1][6]) / 2
        ideal = 1000 * (kern + draw) / 64 / cores
        label = "output.traces = none" if traces == "none" else "output.decimate = 100"
        if "simulation.fused_multiply_add=false" in extra:
            label += ", fused_multiply_add: false (SIMD batches)"
        lines += ["", f"## Sweep of 1000 challenge runs (50 s at 1e-4 s, gust and noise on), {label}, "
                  f"{cores} workers", "",
                  "| what | value |", "|---|---|"]
        for n, seconds, files, parent_mib, worker_mib, _, _ in big:
            written = f"{files} batch records" if traces == "none" else f"{files} files"
            lines.append(f"| `fsmrac sweep configs/challenge.yaml --seeds 0:{n} --no-plots {' '.join(extra)}`, "
                         f"end to end | {seconds:.1f} s ({written}, {n / seconds:.0f} runs/s); peak RSS parent "
                         f"{parent_mib:.0f} MiB, largest worker {worker_mib:.0f} MiB |")
        rss_ratio = big[-1][4] / big[0][4] if big[0][4] == big[0][4] and big[0][4] > 0 else float("nan")
        lines += [f"| ideal: 1000 x (batch kernel + signal drawing per run) / {cores} cores | {ideal:.2f} s |",
                  f"| ratio to the ideal (1000 runs) | {big[-1][1] / ideal:.2f}x |",
                  *([f"| the C loop's median, 5 calls just before / just after the 1000-run sweep (at the bench's "
                     f"start: {c_loop[1] * 1e3:.1f} ms) | {big[-1][5] * 1e3:.1f} / {big[-1][6] * 1e3:.1f} ms |",
                     f"| two-core ideal of the scalar C loop: 1000 x {c_around * 1e3:.1f} ms (their mean) / {cores} "
                     f"cores | {1000 * c_around / cores:.2f} s; target <= 0.7x of it ({0.7 * 1000 * c_around / cores:.2f} s)"
                     f" and < 10 s: measured {big[-1][1] / (1000 * c_around / cores):.2f}x |"]
                    if c_loop is not None else []),
                  f"| largest worker's peak RSS, 1000 runs / 100 runs | {rss_ratio:.2f} (target <= 1.10) |",
                  f"| per run, in one process (64 runs): expansion + validation | {validation / 64 * 1e3:.1f} ms |",
                  f"| once per process: the first run's components (imports, compiled filters loaded) | "
                  f"{once * 1e3:.0f} ms |",
                  f"| per run: building components (gust table; the filter designed once) | {build / 64 * 1e3:.2f} ms |",
                  f"| per run: kernel (in a batch of 64) | {kern / 64 * 1e3:.1f} ms |",
                  f"| per run: drawing command and noise, packing | {draw / 64 * 1e3:.1f} ms |",
                  f"| per run: noise alone, compiled draws (reference: NumPy's standard_normal, the same values) | "
                  f"{noise_after / 64 * 1e3:.2f} ms ({noise_before / 64 * 1e3:.2f} ms; "
                  f"{noise_after / noise_before:.2f}x) |",
                  *([f"| per run: one batch record per 32 runs, what a sweep writes (reference: one HDF5 file per "
                     f"run) | {record / 64 * 1e3:.2f} ms ({hdf5 / 64 * 1e3:.1f} ms; {record / hdf5:.2f}x) |"]
                    if traces == "none" else [f"| per run: HDF5 file | {hdf5 / 64 * 1e3:.1f} ms |"])]
        print("\n".join(lines[-15:]), flush=True)

    if args.suite:
        seconds, modules, signatures, code = suite_rows()
        lines += ["", "## Compilation: the test suite on empty kernel and numba caches (a fresh machine), "
                  f"{cores} cores", "", "| what | value |", "|---|---|",
                  f"| `pytest` wall time, end to end | {seconds / 60:.1f} min (target < 4 min; exit {code}) |",
                  f"| distinct kernel modules generated (structures) | {modules} |",
                  f"| kernel signatures compiled | {signatures} |"]
        print("\n".join(lines[-3:]), flush=True)

    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text("\n".join(lines) + "\n")
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
