"""What a bug report needs (``fsmrac info``): versions, where the package and the
interpreter are, the compiled-code caches and whether they can be written, the
cores a sweep would use, the optional extras present and the plug-ins."""

from __future__ import annotations

import os
import platform
import re
import sys
from importlib import metadata
from pathlib import Path

from . import __version__

#: the distribution of this package
DISTRIBUTION = "fsmrac"


def _version(name: str):
    try:
        return metadata.version(name)
    except metadata.PackageNotFoundError:
        return None


def _requirements() -> tuple[list[str], dict[str, list[str]], bool]:
    """``(base requirements, extra -> requirements, installed as a distribution)`` from the metadata."""
    try:
        lines = metadata.requires(DISTRIBUTION) or []
    except metadata.PackageNotFoundError:  # run from a source tree on PYTHONPATH
        return [], {}, False
    base, extras = [], {}
    for line in lines:
        name = re.match(r"[A-Za-z0-9_.\-]+", line).group(0)
        extra = re.search(r"""extra\s*==\s*["']([^"']+)["']""", line)
        if extra:
            extras.setdefault(extra.group(1), []).append(name)
        else:
            base.append(name)
    return base, extras, True


def cores() -> dict:
    """Cores of the machine, those this process may run on, and a sweep's default worker count."""
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {"machine": os.cpu_count(), "usable": usable, "sweep_workers_default": max(1, os.cpu_count() or 1)}


def report() -> dict:
    """Everything ``fsmrac info`` prints, as data."""
    from . import caches
    from .plugins import load

    base, extras, installed = _requirements()
    if not base:  # not installed: the base set of the project rules
        base = ["numpy", "scipy", "control", "pyyaml", "typer", "rich", "h5py", "matplotlib", "numba", "pydantic"]
    dependencies = {name: _version(name) for name in [*base, "llvmlite"]}
    optional = {extra: {name: _version(name) for name in names} for extra, names in extras.items()}
    return {
        "fsmrac": {"version": __version__, "package": str(Path(__file__).resolve().parent),
                   "distribution": _version(DISTRIBUTION) if installed else None},
        "python": {"version": platform.python_version(), "executable": sys.executable,
                   "implementation": platform.python_implementation()},
        "platform": platform.platform(),
        "dependencies": dependencies,
        "extras": {extra: {"present": all(v is not None for v in names.values()), "packages": names}
                   for extra, names in optional.items()},
        "caches": caches.describe(),
        "cores": cores(),
        "plugins": [{"name": p.name, "value": p.value, "distribution": p.distribution, "version": p.version,
                     "components": [f"{family.replace(' ', '_')} {kind}" for family, kind in p.components],
                     "error": p.error} for p in load(report=False)],
        "environment": {name: os.environ.get(name) for name in
                        ("FSMRAC_KERNEL_CACHE", "NUMBA_CACHE_DIR", "XDG_CACHE_HOME", "HOME", "TMPDIR",
                         "FSMRAC_NO_PLUGINS") if os.environ.get(name)},
    }
