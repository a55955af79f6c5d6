"""Ablations of a generated kernel: edited copies of its module timed against the original, in turn.

What each part of a kernel costs is measured by removing or changing that part and timing the
edited kernel beside the original (docs/performance.md). This is the tool for it:

1. one run (``--lanes 1``: ``kernel_1``) or one batch of 16 seeds (``--lanes 16``: the SIMD
   batch kernel, with ``simulation.fused_multiply_add: false``) is simulated, and every call
   the runner makes to the kernel is captured with copies of what the kernel changes;
2. each variant (``VARIANTS = {name: function(source) -> source}`` in the files given) edits
   the module's source; the edited module is compiled uncached and replayed on the captured
   calls, and its results are compared with the original's (bit-identical, or how far apart);
3. all variants, ``base`` (the source unchanged) first, are replayed in turn for ``--rounds``
   rounds: the VM's speed swings within seconds, so only ratios taken in turn mean anything.

    .venv/bin/python benchmarks/ablate.py configs/challenge.yaml --lanes 16 my_variants.py

A variant file, e.g. one that removes a line of the SIMD kernel::

    VARIANTS = {"no_norm": lambda s: s.replace("LV[224 + l] += w_new * w_new\\n", "pass\\n")}

Run it on a quiet machine: nothing else of ours running.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import tempfile
import time
import types
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

#: the kernel's arguments it writes, reset before each replay: their positions and names
WRITTEN = (8, 10, 16, 22, 23, 24, 25, 26)
WRITTEN_NAMES = ("X", "VS", "SS", "record", "wrecord", "stop", "reason", "rows")
#: the arguments the runner refills between calls (command, noise streams), kept per call
REFILLED = (20, 21)


def scenarios(config: str, lanes: int, duration: float, overrides: list[str]):
    """The runs to capture: the config alone, or 16 seeds of it (a sweep's expansion, so the seeds
    go where a sweep puts them) without fused multiply-adds, which is what the SIMD kernel needs."""
    from fsmrac_cli.config import load_scenario
    from fsmrac_cli.sweep import load_sweep

    sets = [f"duration={duration}", "output.traces=none", "output.plots=false", *overrides]
    if lanes == 1:
        return [load_scenario(config, sets)]
    with tempfile.TemporaryDirectory() as out:
        spec = load_sweep(Path(config), [], f"0:{lanes}", [*sets, "simulation.fused_multiply_add=false"], Path(out))
    return [run.scenario for run in spec.runs]


def capture(runs: list, lanes: int):
    """``(compiled, calls)``: the structure's compiled module and the kernel calls of one batch of ``runs``,
    each as its argument list with copies of the arguments the runner refills and the kernel writes."""
    from fsmrac_cli.running import runner

    runner.simulate_batch([runner.prepare(s) for s in runs])  # compiled (or loaded) and warm
    compiled = runner.run_data(runner.prepare(runs[0])).compiled
    if lanes not in compiled.kernels:
        sys.exit(f"{runs[0].name}: this structure has no kernel_{lanes} (the SIMD rewrite does not take it)")
    kernel, calls = compiled.kernels[lanes], []

    class Spy:
        overloads = True  # Compiled.ready: nothing left to compile

        def __call__(self, *args):
            calls.append((list(args), {i: args[i].copy() for i in REFILLED}, {i: args[i].copy() for i in WRITTEN}))
            return kernel(*args)

    compiled.kernels[lanes] = Spy()
    try:
        runner.simulate_batch([runner.prepare(s) for s in runs])
    finally:
        compiled.kernels[lanes] = kernel
    return compiled, calls


def replay(kernel, calls) -> float:
    """Seconds ``kernel`` takes over the captured calls, from the first call's state."""
    first = calls[0][0]
    for i in WRITTEN:
        first[i][...] = calls[0][2][i]
    start = time.perf_counter()
    for args, refilled, _ in calls:
        kernel(*[refilled.get(i, a) for i, a in enumerate(args)])
    return time.perf_counter() - start


def load_variants(paths: list[str]) -> dict:
    """``base`` and the VARIANTS of every file, in order."""
    variants = {"base": lambda source: source}
    for path in paths:
        spec = importlib.util.spec_from_file_location(Path(path).stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        variants.update(module.VARIANTS)
    return variants


def compile_variants(source: str, variants: dict, lanes: int, calls, out=print) -> dict:
    """``{name: kernel}`` of every variant that changes the source (``base`` always), each compiled
    uncached on its first replay; says for each its compile time and how its results compare."""
    source = source.replace("cache=True", "cache=False")  # a variant must not meet another's cache entry
    kernels, reference = {}, None
    for name, edit in variants.items():
        edited = edit(source)
        if name != "base" and edited == source:
            out(f"{name}: leaves the source unchanged, skipped")
            continue
        module = types.ModuleType(f"ablate_{name}")
        exec(compile(edited, f"<ablate {name}>", "exec"), module.__dict__)
        kernels[name] = getattr(module, f"kernel_{lanes}")
        start = time.perf_counter()
        replay(kernels[name], calls)
        seconds = time.perf_counter() - start
        results = [calls[0][0][i].copy() for i in WRITTEN]
        reference = reference or results
        apart = [f"{label} by {np.max(np.abs(a - b)):.3g}" if a.dtype.kind == "f" else f"{label} in {np.sum(a != b)} places"
                 for label, a, b in zip(WRITTEN_NAMES, results, reference) if not np.array_equal(a, b)]
        out(f"{name}: compile and first replay {seconds:.1f} s; "
            + (f"differs from base: {', '.join(apart)}" if apart else "bit-identical to base"))
    return kernels


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config", help="scenario file")
    parser.add_argument("variants", nargs="*", help="Python files defining VARIANTS = {name: source -> source}")
    parser.add_argument("--lanes", type=int, choices=(1, 16), default=1, help="kernel_1 (a run) or the SIMD kernel")
    parser.add_argument("--duration", type=float, default=20.0, help="simulated seconds of the captured run(s)")
    parser.add_argument("--rounds", type=int, default=10, help="rounds of all variants in turn")
    parser.add_argument("--set", dest="overrides", action="append", default=[], help="KEY=VALUE, as fsmrac run --set")
    parser.add_argument("--print-source", action="store_true", help="print the module's source and stop")
    args = parser.parse_intermixed_args()
    runs = scenarios(args.config, args.lanes, args.duration, args.overrides)
    compiled, calls = capture(runs, args.lanes)
    if args.print_source:
        print(compiled.source)
        return
    print(f"{args.config}: {len(runs)} run(s) of {args.duration:g} s, {len(calls)} kernel_{args.lanes} calls")
    kernels = compile_variants(compiled.source, load_variants(args.variants), args.lanes, calls)
    times = {name: [] for name in kernels}
    for _ in range(args.rounds):
        for name, kernel in kernels.items():
            times[name].append(replay(kernel, calls))
    per_run = 1e3 / len(runs)
    for name, seconds in times.items():
        ratios = [a / b for a, b in zip(seconds, times["base"])]
        print(f"{name:24s} median {statistics.median(seconds) * per_run:8.2f} ms a {args.duration:g} s run  "
              f"/ base {statistics.median(ratios):.3f} (pairs {min(ratios):.3f}-{max(ratios):.3f})")


if __name__ == "__main__":
    main()
