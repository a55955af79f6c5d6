"""Where compiled code is cached, wherever the package is installed.

Two caches hold compiled code: the directory of generated simulation kernels
(:func:`kernel_dir`, ``~/.cache/fsmrac/kernels``) and numba's cache of the
package's own ``@njit(cache=True)`` functions (next to their source in
``__pycache__``, else numba's per-user cache). On a shared read-only install with
no writable home neither exists, and numba refuses to decorate the function
(``RuntimeError: cannot cache function ...: no locator available``). Here each
falls back to a writable place - the per-user cache, then a private directory
under the temporary directory - with a one-line note on stderr, and numba's
functions run uncached, with a one-line warning, when nothing is writable.

The place chosen is exported to the environment (``FSMRAC_KERNEL_CACHE``,
``NUMBA_CACHE_DIR``), so worker processes use it without a note of their own.
Modules with compiled functions import :data:`njit` from here: importing it
installs the fallback before any of them is decorated.
"""

from __future__ import annotations

import os
import stat
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

from numba import njit  # re-exported: the decorator of every cached function of the package
from numba.core import config as numba_config
from numba.core import dispatcher as numba_dispatcher

from .errors import OutputError

__all__ = ["njit", "kernel_dir", "numba_cache", "writable", "describe"]

#: directory of the package: numba caches its functions in ``__pycache__`` below it
PACKAGE = Path(__file__).resolve().parent

_NOTED: set[str] = set()


def _say(text: str) -> None:
    """One line on stderr, once per process."""
    if text not in _NOTED:
        _NOTED.add(text)
        print(f"fsmrac: {text}", file=sys.stderr)


def writable(directory: Path) -> bool:
    """Whether ``directory`` exists or can be made, and a file can be created in it
    (numba's own test: ``access()`` says yes to root on a read-only file system)."""
    try:
        directory.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=directory).close()
    except (OSError, ValueError):
        return False
    return True


def user_cache() -> Path:
    """The per-user cache directory: ``$XDG_CACHE_HOME`` or ``~/.cache``."""
    base = os.environ.get("XDG_CACHE_HOME")
    if base:
        return Path(base)
    try:
        return Path.home() / ".cache"
    except (RuntimeError, KeyError):  # no home directory at all
        return Path("/nonexistent/.cache")


def _private_temp(name: str) -> Optional[Path]:
    """``<tmp>/fsmrac-<uid>/<name>``, created 0700 and only if owned by this user and not
    writable by others (code is imported from it); else a fresh private directory."""
    try:
        root = Path(tempfile.gettempdir())
    except (OSError, FileNotFoundError):  # no usable temporary directory
        return None
    uid = os.getuid() if hasattr(os, "getuid") else None
    shared = root / f"fsmrac-{uid if uid is not None else 'user'}"
    try:
        shared.mkdir(mode=0o700, exist_ok=True)
        info = os.lstat(shared)
        safe = (stat.S_ISDIR(info.st_mode) and (uid is None or info.st_uid == uid)
                and not info.st_mode & 0o022)
    except OSError:
        safe = False
    if safe and writable(shared / name):
        return shared / name
    try:
        return Path(tempfile.mkdtemp(prefix=f"fsmrac-{name}-", dir=root))
    except OSError:
        return None


_KERNEL_DIRS: dict[tuple, Path] = {}


def kernel_dir() -> Path:
    """The directory of generated kernels: ``$FSMRAC_KERNEL_CACHE``, else the per-user cache
    (``fsmrac/kernels``), else a private temporary directory (with a note). Raises
    :class:`OutputError` only when no directory at all can be written."""
    key = (os.environ.get("FSMRAC_KERNEL_CACHE"), os.environ.get("XDG_CACHE_HOME"), os.environ.get("HOME"))
    hit = _KERNEL_DIRS.get(key)
    if hit is not None:
        return hit
    tried = []
    if key[0]:
        tried.append(Path(key[0]))
    tried.append(user_cache() / "fsmrac" / "kernels")
    chosen = next((d for d in tried if writable(d)), None)
    if chosen is None:
        chosen = _private_temp("kernels")
        if chosen is None:
            raise OutputError(
                f"no writable directory for the compiled simulation kernels (tried {', '.join(map(str, tried))} and "
                "the temporary directory). Fix: set FSMRAC_KERNEL_CACHE to a writable directory.")
        _say(f"note: {' and '.join(map(str, tried))} not writable; compiled kernels are cached in {chosen}")
        os.environ["FSMRAC_KERNEL_CACHE"] = str(chosen)
        key = (str(chosen), *key[1:])
    _KERNEL_DIRS[key] = chosen
    return chosen


# ---------------------------------------------------------------------------
# the kernel directory's size: the least recently used modules go
# ---------------------------------------------------------------------------
#: generated modules the kernel directory keeps (each with numba's cache of it, 0.2-1 MB): past
#: this many, writing a new one removes the least recently used (it would be generated again)
KEEP_MODULES = 400
#: a module used this recently is never removed (another process may be loading it)
KEEP_RECENT_SECONDS = 3600.0


def mark_used(path: Path) -> None:
    """Record a use of a generated module: its access time now, its modification time kept (numba
    checks its cache of the module against the file's modification time and size)."""
    try:
        os.utime(path, ns=(time.time_ns(), os.stat(path).st_mtime_ns))
    except OSError:
        pass


def _numba_files(module: Path) -> list[Path]:
    """numba's (and Python's) cached files of ``module``: ``__pycache__`` beside it, or numba's
    ``NUMBA_CACHE_DIR`` place for it."""
    from numba.core.caching import _CacheLocator

    places = [module.parent / "__pycache__"]
    if numba_config.CACHE_DIR:
        places.append(Path(numba_config.CACHE_DIR) / _CacheLocator.get_suitable_cache_subpath(str(module)))
    return [f for place in places for f in place.glob(f"{module.stem}.*")]


def prune_kernels(directory: Path, keep: int = KEEP_MODULES, recent: float = KEEP_RECENT_SECONDS) -> int:
    """Remove the least recently used generated modules of ``directory`` (by access time, see
    :func:`mark_used`) and their cached files until ``keep`` are left, sparing any used within
    ``recent`` seconds; returns how many went."""
    modules = []
    for path in directory.glob("fsmrac_*.py"):
        try:
            modules.append((path.stat().st_atime, path))
        except OSError:  # removed meanwhile
            continue
    cutoff = time.time() - recent
    removed = 0
    for used, path in sorted(modules)[:max(0, len(modules) - keep)]:
        if used > cutoff:
            break
        for cached in _numba_files(path):
            cached.unlink(missing_ok=True)
        path.unlink(missing_ok=True)
        removed += 1
    return removed


# ---------------------------------------------------------------------------
# numba's cache of the package's own functions
# ---------------------------------------------------------------------------
_STATE: dict = {"fallback_tried": False, "fallback": None, "uncached": False}


def _fallback_numba_dir() -> Optional[Path]:
    candidate = user_cache() / "fsmrac" / "numba"
    return candidate if writable(candidate) else _private_temp("numba")


def _enable_caching(self) -> None:
    """numba's ``Dispatcher.enable_caching``, which raises when no cache directory is
    writable, with a fallback: a writable directory (``NUMBA_CACHE_DIR``), else no cache
    (numba's ``NullCache`` stays: the function is compiled in every process).

    numba raises the same error for a function without a source file (code run by ``exec``,
    an interactive session): no directory can cache it, so it runs uncached and the process's
    cache directory is left alone (switching it made every later compile of the process, and
    of the workers it starts, miss the cache its other processes share)."""
    try:
        _ORIGINAL(self)
        return
    except RuntimeError as exc:
        if "cannot cache function" not in str(exc):
            raise
    code = getattr(self.py_func, "__code__", None)
    if code is None or not Path(code.co_filename).is_file():
        return
    where = Path(code.co_filename).parent
    if not _STATE["fallback_tried"]:
        _STATE["fallback_tried"] = True
        directory = _fallback_numba_dir()
        if directory is not None:
            os.environ["NUMBA_CACHE_DIR"] = str(directory)  # numba rereads its config from the environment
            numba_config.CACHE_DIR = str(directory)
            try:
                _ORIGINAL(self)
            except RuntimeError:
                pass
            else:
                _STATE["fallback"] = directory
                _say(f"note: {where} and numba's user cache are not writable; numba caches compiled code in "
                     f"{directory}")
                return
    _STATE["uncached"] = True
    _say(f"warning: no writable directory for numba's cache ({where}, the user cache, the temporary directory); "
         "compiled functions are not cached: every process compiles them again")


_ORIGINAL = getattr(numba_dispatcher.Dispatcher.enable_caching, "__wrapped_original__",
                    numba_dispatcher.Dispatcher.enable_caching)
_enable_caching.__wrapped_original__ = _ORIGINAL
numba_dispatcher.Dispatcher.enable_caching = _enable_caching


def numba_cache() -> tuple[str, bool]:
    """Where numba caches the package's functions (the fallback if one was taken), and
    whether it can write there."""
    if numba_config.CACHE_DIR:
        return numba_config.CACHE_DIR, writable(Path(numba_config.CACHE_DIR))
    if writable(PACKAGE / "__pycache__"):
        return f"{PACKAGE}/**/__pycache__ (next to the sources)", True
    from numba.misc.appdirs import AppDirs

    user = Path(AppDirs(appname="numba", appauthor=False).user_cache_dir)
    return str(user), writable(user)


def _kernel_usage(directory: Path) -> dict:
    """How many generated modules the kernel directory holds, its size with numba's cache of them
    when that is beside them (MB), and how many it keeps (:data:`KEEP_MODULES`)."""
    size = 0
    for path in directory.rglob("*"):
        try:
            size += path.stat().st_size if path.is_file() else 0
        except OSError:
            continue
    return {"modules": len(list(directory.glob("fsmrac_*.py"))), "megabytes": round(size / 1e6, 1),
            "kept": KEEP_MODULES}


def describe() -> list[dict]:
    """Each compiled-code cache: what it holds, where, and whether it can be written."""
    out = []
    try:
        kernels: Optional[Path] = kernel_dir()
    except OutputError:
        kernels = None
    out.append({"cache": "kernels", "path": str(kernels) if kernels else None, "writable": kernels is not None,
                **(_kernel_usage(kernels) if kernels else {})})
    path, can_write = numba_cache()
    out.append({"cache": "numba", "path": path, "writable": can_write and not _STATE["uncached"]})
    return out
