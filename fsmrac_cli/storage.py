"""HDF5 output, one file per run, written atomically (temporary file + rename).

Layout::

    /                 attrs: fsmrac_version, status, diverged_at (s, NaN if none), divergence_reason,
                             code_hash (compiled code + component sources), name, controller (kind), controller_label (words),
                             output_dir (absolute), seeds, python/numpy/numba/h5py versions,
                             seconds (a sweep run's wall time, reported again on resume)
    /config           scalar string: the resolved scenario as YAML, output.dir = the
                      directory the file was actually written to
    /signals/time     dimension scale (s); no /signals at all with output.traces: none
    /signals/<name>   1-D float64, attrs units, long_name, dimension 'time': every signal the
                      run's blocks declare (fsmrac_cli.simulation.blocks.Signal)
    /signals/weights  (time, basis) where the controller records a weight vector
    /signals/basis    the basis functions' labels (strings): the coordinate of 'basis'
    /metrics/<name>   scalar dataset per metric (simulation.recorded.METRICS), attrs units,
                      long_name; ``steps`` is an integer. The same values are attributes
                      of /metrics (the 0.1 layout) for readers of that.
"""

from __future__ import annotations

import contextlib
import json
import os
import platform
import re
import socket
import tempfile
from pathlib import Path
from typing import Optional

import numpy as np

from . import __version__
from .errors import OutputError
from .quantities import component_words
from .simulation.recorded import METRICS


_HOST = re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname())[:40] or "host"


def _tmp_prefix(path: Path) -> str:
    """``.NAME.HOST-PID.``: who owns a temporary file, so a later writer can tell a dead one's."""
    return f".{path.name}.{_HOST}-{os.getpid()}."


def clean_stale(path: Path) -> list[Path]:
    """Remove temporary siblings of ``path`` left by a writer that was killed.

    A temporary file is ``.NAME.HOST-PID.XXXXXXXX.tmp``; it is stale when that
    process no longer exists on this host, or when it has no owner in its name
    (written before owners were recorded). Files of live writers, and of other
    hosts, are left alone.
    """
    removed = []
    try:
        entries = os.listdir(path.parent)
    except OSError:
        return removed
    head = f".{path.name}."
    for entry in entries:
        if not (entry.startswith(head) and entry.endswith(".tmp")):
            continue
        owner = re.fullmatch(r"(.+)-(\d+)\.[^.]+\.tmp", entry[len(head):])
        if owner and (owner.group(1) != _HOST or _alive(int(owner.group(2)))):
            continue
        with contextlib.suppress(OSError):
            os.unlink(path.parent / entry)
            removed.append(path.parent / entry)
    return removed


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def atomic_path(path: Path):
    """Context manager yielding a temporary sibling of ``path``; renamed onto it on success.
    Temporary files of earlier writers of ``path`` that were killed are removed first."""

    @contextlib.contextmanager
    def manager():
        path.parent.mkdir(parents=True, exist_ok=True)
        clean_stale(path)
        fd, tmp = tempfile.mkstemp(prefix=_tmp_prefix(path), suffix=".tmp", dir=path.parent)
        os.close(fd)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; a result file is as readable as any other
        try:
            yield Path(tmp)
            os.replace(tmp, path)
        except BaseException:
            with contextlib.suppress(FileNotFoundError):
                os.unlink(tmp)
            raise

    return manager()


def check_writable(directory: Path) -> None:
    """Raise :class:`OutputError` unless files can be created in ``directory``."""
    try:
        directory.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".fsmrac-probe-", dir=directory)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise OutputError(
            f"{directory}: output directory is not writable ({exc.strerror or exc}). "
            "Fix: choose another directory with --out DIR or output.dir, or fix its permissions."
        ) from None


def versions() -> dict[str, str]:
    import h5py
    import numba

    return {
        "python_version": platform.python_version(),
        "numpy_version": np.__version__,
        "numba_version": numba.__version__,
        "h5py_version": h5py.__version__,
    }


def write_result(result, path: Path, attrs: Optional[dict] = None) -> Path:
    """Write one run to ``path`` atomically; ``attrs`` are added to the root attributes
    (a sweep stores each run's ``seconds`` there)."""
    import h5py

    path = Path(path)
    scenario = result.scenario
    # the stored config says where the run actually went (--out, a sweep's runs/ ...)
    used = scenario.model_copy(update={"output": scenario.output.model_copy(update={"dir": str(path.parent)})})
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["fsmrac_version"] = __version__
            f.attrs["status"] = result.status
            f.attrs["diverged_at"] = float("nan") if result.diverged_at is None else float(result.diverged_at)
            f.attrs["name"] = scenario.name
            f.attrs["controller"] = scenario.controller.kind
            f.attrs["controller_label"] = component_words(scenario.controller)
            f.attrs["output_dir"] = str(path.parent.resolve())
            for key, value in scenario.seeds().items():
                f.attrs[key] = value
            for key, value in versions().items():
                f.attrs[key] = value
            for key, value in (attrs or {}).items():
                f.attrs[key] = value
            f.attrs["design"] = json.dumps(result.design)
            f.create_dataset("config", data=used.to_yaml(), dtype=h5py.string_dtype())

            f.attrs["code_hash"] = result.code_hash
            f.attrs["divergence_reason"] = result.divergence_reason
            if result.signals:  # output.traces: none stores metrics and status only
                group = f.create_group("signals")
                info = result.signal_info  # declared by the blocks of the run
                time = group.create_dataset("time", data=result.signals["time"])
                time.attrs["units"], time.attrs["long_name"] = info["time"]
                time.make_scale("time")
                for name, (units, long_name) in info.items():
                    if name == "time":
                        continue
                    ds = group.create_dataset(name, data=result.signals[name])
                    ds.attrs["units"], ds.attrs["long_name"] = units, long_name
                    ds.dims[0].attach_scale(time)
                if result.weights is not None:
                    basis = group.create_dataset("basis", data=list(result.basis_labels), dtype=h5py.string_dtype())
                    basis.attrs["long_name"] = "basis function"
                    basis.make_scale("basis")
                    ds = group.create_dataset("weights", data=result.weights)
                    units, long_name = result.weights_info or ("rad", "adaptive weights W")
                    ds.attrs["units"], ds.attrs["long_name"] = units, long_name
                    ds.dims[0].attach_scale(time)
                    ds.dims[1].attach_scale(basis)

            metrics = f.create_group("metrics")
            for key, value in result.metrics.items():
                value = np.int64(value) if isinstance(value, (int, np.integer)) else float(value)
                metrics.attrs[key] = value
                ds = metrics.create_dataset(key, data=value)
                ds.attrs["units"], ds.attrs["long_name"] = METRICS.get(key, ("", key))
    return path


def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def _attrs(f) -> dict:
    return {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}


def _metrics(f) -> dict:
    return {k: (int(v) if isinstance(v, np.integer) else float(v)) for k, v in f["metrics"].attrs.items()}


def read_summary(path: Path) -> dict:
    """A run file's ``{"attrs", "metrics"}`` alone (no trace read): what a sweep row needs."""
    import h5py

    with h5py.File(path, "r") as f:
        return {"attrs": _attrs(f), "metrics": _metrics(f)}


def read_signals(path: Path, names) -> dict:
    """The recorded signals ``names`` of a run file (SI units), and nothing else."""
    import h5py

    with h5py.File(path, "r") as f:
        return {name: f["signals"][name][()] for name in names}


def read_result(path: Path) -> dict:
    """Read a run file back: ``{"attrs", "config", "signals", "signal_info", "weights",
    "weights_info", "basis", "metrics"}`` (``signal_info``: name -> (units, long_name))."""
    import h5py

    with h5py.File(path, "r") as f:
        group = f["signals"] if "signals" in f else {}
        signals = {name: group[name][()] for name in group if name not in ("weights", "basis")}
        info = {name: (_text(group[name].attrs.get("units", "")), _text(group[name].attrs.get("long_name", name)))
                for name in signals}
        return {
            "attrs": _attrs(f),
            "config": f["config"][()].decode() if isinstance(f["config"][()], bytes) else f["config"][()],
            "signals": signals,
            "weights": group["weights"][()] if "weights" in group else None,
            "signal_info": info,
            "weights_info": ((_text(group["weights"].attrs.get("units", "")),
                              _text(group["weights"].attrs.get("long_name", "weights"))) if "weights" in group else None),
            "basis": [b.decode() if isinstance(b, bytes) else str(b) for b in group["basis"][()]] if "basis" in group else [],
            "metrics": _metrics(f),
        }

