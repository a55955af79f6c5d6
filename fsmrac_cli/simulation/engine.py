"""The engine: one generic closed loop, generated from the blocks of a run, compiled once.

Loop (per kernel call, i.e. per chunk, for a batch of runs in lockstep, run index innermost)::

    for n in plant steps of the chunk:
        if a sample is due: r = command; shared_sample           (once per batch)
        for each run still going:
            if a sample is due: sensors, controller ("sample")    (ZOH: uc held until the next sample)
            instant (e.g. Delta at the state), metrics, record every `decimate` steps
            step_pre (stage inputs), RK4 of every continuous state, step_post
            divergence check (every Bound of every block): a run that fails stops alone
        shared_sample_end, shared_step (e.g. the reference model), once per batch

Why code generation
-------------------
numba 0.68 never caches a jitted function passed as an argument or captured by a
factory closure, a jitclass argument never caches, a tuple of first-class
functions costs an indirect call per use, and ``@overload`` on NamedTuple types
caches but goes stale when a component's source changes (only the kernel's code
is hashed). Generating the source instead gives, at once: zero-overhead
composition (each component's equations are pasted inline, in registers), a
kernel that numba caches on disk like any module function, and no staleness by
construction: the generated file is named by a SHA-256 of its own text, of the
source of every module that contributed a block, of this module and of the numba
version, so any edit gives a new file and a fresh compile, while an unchanged
structure loads from numba's cache. The generated files live in
``$FSMRAC_KERNEL_CACHE`` (default ``$XDG_CACHE_HOME/fsmrac/kernels`` or
``~/.cache/fsmrac/kernels``); they are readable, and deleting them is always safe.

The compiled code depends only on the structure of a run (the block types and
what their ``structure()`` returns); every value is data, passed in arrays. A run
alone is a batch of one through the same compiled code, so a run in a batch is
bit-identical to the run alone (tests/test_kernel.py checks it, including a run
that diverges inside a batch).
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import inspect
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from .generator import (ENGINE_SIGNALS, ENGINE_WIRES, FASTMATH, HELPER_PREFIX, INTEGRATORS, Flat,  # noqa: F401
                        Layout, Renderer, TemplateError, bound_texts, flatten, generate, helper_modules,
                        module_name, structure_key)

from .lanes import SIMD_LANES, soa_kernel

#: modules whose source enters every kernel's hash besides the components' own
_ENGINE_MODULES = ("fsmrac_cli.simulation.blocks", "fsmrac_cli.simulation.generator",
                   "fsmrac_cli.simulation.skeleton", "fsmrac_cli.simulation.lanes",
                   "fsmrac_cli.simulation.lane_rewrite", "fsmrac_cli.simulation.lane_branches",
                   "fsmrac_cli.simulation.lane_vectors", "fsmrac_cli.simulation.lane_ast",
                   "fsmrac_cli.simulation.lane_unroll", "fsmrac_cli.simulation.vector_width")


# ---------------------------------------------------------------------------
# hashing, files, compiling
# ---------------------------------------------------------------------------
_SOURCES: dict[str, str] = {}


def _module_source(name: str) -> str:
    if name not in _SOURCES:
        module = sys.modules.get(name)
        try:
            _SOURCES[name] = inspect.getsource(module) if module is not None else name
        except (OSError, TypeError):
            _SOURCES[name] = name
    return _SOURCES[name]


def component_sources_hash(modules) -> str:
    """SHA-256 of the engine, the generator, the contract and the given component modules' sources,
    and numba's version."""
    import numba

    digest = hashlib.sha256(numba.__version__.encode())
    for name in sorted({__name__, *_ENGINE_MODULES, *modules}):
        digest.update(name.encode())
        digest.update(_module_source(name).encode())
    return digest.hexdigest()


#: [the package's digest, (registry changes, the digest with the registered components)]
_CODE_IDENTITY: list = []
#: package folders that compute no run (they plan runs and write reports): left out of the code
#: identity, so a change to a study's report does not throw away its thousands of complete runs
NOT_RUN_CODE = ("studies",)


def code_identity() -> str:
    """SHA-256 of the fsmrac version, numba's version, every source file of the package (but
    :data:`NOT_RUN_CODE`) and the module of every registered component (also those registered
    from outside): part of a sweep run's identity, so a resumed sweep never mixes results of
    old and new code."""
    import numba

    from .. import __version__
    from ..registry import CHANGES, FAMILIES

    if _CODE_IDENTITY[1:] and _CODE_IDENTITY[1][0] == CHANGES[0]:  # no kind (un)registered since
        return _CODE_IDENTITY[1][1]
    if not _CODE_IDENTITY:
        digest = hashlib.sha256(f"{__version__}|{numba.__version__}".encode())
        package = Path(__file__).resolve().parents[1]
        for path in sorted(package.rglob("*.py")):
            if path.relative_to(package).parts[0] in NOT_RUN_CODE:
                continue
            digest.update(str(path.relative_to(package)).encode())
            digest.update(path.read_bytes())
        _CODE_IDENTITY.append(digest.hexdigest())
    digest = hashlib.sha256(_CODE_IDENTITY[0].encode())
    outside = set()
    for registry in FAMILIES.values():
        for spec in registry:
            for obj in (spec.config_model, spec.build):
                name = getattr(obj, "__module__", "") or ""
                if not name.startswith("fsmrac_cli."):
                    outside.add(name)
    for name in sorted(outside):
        digest.update(name.encode())
        digest.update(_module_source(name).encode())
    # kept until a registry changes: a sweep asks once a run (0.2 ms of walking the registries)
    _CODE_IDENTITY[1:] = [(CHANGES[0], digest.hexdigest())]
    return _CODE_IDENTITY[1][1]


def cache_dir() -> Path:
    """The writable directory of generated kernels (fallbacks: :func:`fsmrac_cli.caches.kernel_dir`)."""
    from ..caches import kernel_dir

    return kernel_dir()


@dataclass
class Compiled:
    layout: Layout
    source: str
    digest: str
    kernels: dict
    path: Path
    bound_texts: list[str]
    #: vector states the SIMD kernel keeps once a group (simulation/lane_vectors.py), by index
    batch_wide: tuple = ()

    def ready(self, lanes: int, args: tuple) -> None:
        """Compile ``kernel_<lanes>`` for ``args``' types now, unless this process has it: under an
        exclusive lock on the module's file, so that processes that meet a new structure at once
        (the workers of a sweep) compile it once, the others then loading it from numba's cache."""
        kernel = self.kernels[lanes]
        if kernel.overloads:
            return
        signature = tuple(kernel.typeof_pyval(a) for a in args)  # what a first call would compile
        with _exclusive(self.path):
            kernel.compile(signature)  # numba's disk cache first: a kernel another process compiled loads


_COMPILED: dict[tuple, Compiled] = {}


def simd_source(lay: Layout, integrator: str = "rk4") -> str:
    """The SIMD batch kernel's source for this layout (simulation/lanes.py), or "" where a block's
    template is one the lane rewrite cannot put in lane loops: then batches run through kernel_1."""
    try:
        return soa_kernel(lay, integrator)
    except TemplateError:
        return ""


def compiled_for(flat: list[Flat], integrator: str = "rk4", fused: bool = True) -> Compiled:
    """The compiled kernel for this structure, integrator and rounding (generated, written and
    imported once per process). Without fused multiply-adds the module also holds the SIMD batch
    kernel (simulation/lanes.py), bit-identical per run to ``kernel_1``; with them a batch runs
    through ``kernel_1`` (the compiler fuses by context, so the two shapes could round apart)."""
    key = structure_key(flat, integrator, fused)
    hit = _COMPILED.get(key)
    if hit is not None:
        return hit
    lay = Layout.of(flat)
    simd = "" if fused else simd_source(lay, integrator)
    lanes = (1, SIMD_LANES) if simd else (1,)
    source = generate(lay, integrator, fused, simd)
    for helper_digest, helper_source in helper_modules(lay, fused):  # imported by the kernel module: loaded first
        load_generated(helper_source, helper_digest, HELPER_PREFIX)
    modules = {type(f.block).__module__ for f in flat}
    digest = hashlib.sha256((component_sources_hash(modules) + source).encode()).hexdigest()
    module, path = load_generated(source, digest)
    result = Compiled(lay, source, digest, {n: getattr(module, f"kernel_{n}") for n in lanes}, path,
                      bound_texts(lay), getattr(module, f"BATCH_WIDE_{SIMD_LANES}", ()))
    _COMPILED[key] = result
    return result


#: longest wait for another process's compile of the same kernel (s); then compile beside it
LOCK_WAIT_SECONDS = 300.0


@contextlib.contextmanager
def _exclusive(path: Path):
    """An exclusive advisory lock (``flock``) on ``path`` held inside the block; yields the open
    file, or None where no lock is taken. It is released on exit or when the process ends (a kill
    too); waiting gives up after LOCK_WAIT_SECONDS (a stopped holder); there is none without
    ``fcntl``, without the file (a cache cleaned meanwhile) or where the file system refuses locks
    (ENOLCK on some network mounts): concurrent compiles are then only work done twice."""
    try:
        import fcntl

        held = open(path, "rb")
    except (ImportError, OSError):
        yield None
        return
    with held:
        deadline = time.monotonic() + LOCK_WAIT_SECONDS
        while True:
            try:
                fcntl.flock(held, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except BlockingIOError:  # held by another process
                if time.monotonic() > deadline:
                    break
                time.sleep(0.05)
            except OSError:  # no locks on this file system
                break
        yield held  # closing the file releases the lock


def load_generated(source: str, digest: str, prefix: str = "fsmrac_kernel"):
    """``(module, path)``: ``source`` written once as ``<prefix>_<digest[:24]>.py`` in :func:`cache_dir`
    (atomically) and imported once per process. A module-level ``@njit(cache=True)`` function of it
    is cached by numba on disk like any other; ``digest`` must cover everything its code depends on."""
    from ..caches import mark_used, prune_kernels

    directory = cache_dir()
    directory.mkdir(parents=True, exist_ok=True)
    name = module_name(prefix, digest)
    path = directory / f"{name}.py"

    def write() -> None:
        prune_kernels(directory)  # a new structure: the least recently used ones go past a count
        tmp = directory / f".{path.name}.{os.getpid()}.tmp"
        tmp.write_text(source)
        os.replace(tmp, path)

    def import_it():
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        try:
            spec.loader.exec_module(module)
        except BaseException:
            del sys.modules[name]
            raise
        return module

    if not path.exists():
        write()
    module = sys.modules.get(name)
    if module is None:
        mark_used(path)
        try:
            module = import_it()
        except FileNotFoundError:  # another process's prune removed it since the check above
            write()
            module = import_it()
    return module, path
