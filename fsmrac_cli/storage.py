"""HDF5 output, written atomically (temporary file + rename): one file per run, and
for sweep runs without traces (``output.traces: none``) one record per batch of runs.

Layout of a run file::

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

Layout of a batch record (:func:`write_record`), one row per run of a batch, what a run
file without traces holds, as columns::

    /                 attrs: format ("fsmrac batch record 1"), fsmrac_version, output_dir, runs (count),
                             python/numpy/numba/h5py versions
    /runs/<column>    1-D, one entry per run: key (the run's identity), name, status, diverged_at
                      (s, NaN if none), divergence_reason, code_hash, controller, controller_label,
                      design (JSON), config (the resolved scenario as JSON, which is YAML too;
                      output.dir = the record's directory), seconds, and <section>_seed (int64,
                      -1 where a run has none)
    /metrics/<name>   1-D per metric, attrs units, long_name (int64 where every run's value is an
                      integer, else float64 with NaN where a run has no such metric)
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
    process no longer exists on this host (or is a zombie, or is another process
    that got the pid after the file was written: :func:`_alive`), or when it has no
    owner in its name (written before owners were recorded). Files of live writers,
    and of other hosts, are left alone.
    """
    return _clean(path.parent, f".{path.name}.")


def clean_stale_in(directory: Path) -> list[Path]:
    """:func:`clean_stale` for every file of ``directory`` (e.g. a sweep's ``runs/``, where a
    rerun may not write the file a killed writer was writing)."""
    return _clean(Path(directory), None)


def _clean(directory: Path, head: Optional[str]) -> list[Path]:
    removed = []
    try:
        entries = os.listdir(directory)
    except OSError:
        return removed
    for entry in entries:
        if not (entry.startswith(head or ".") and entry.endswith(".tmp")):
            continue
        if head is not None:
            owner = re.fullmatch(r"(.+)-(\d+)\.[^.]+\.tmp", entry[len(head):])
        else:  # the name may hold dots, the host part cannot
            owner = re.fullmatch(r"\..+\.([A-Za-z0-9-]+)-(\d+)\.[^.]+\.tmp", entry)
            if owner is None:
                continue  # not a temporary of atomic_path
        if owner and (owner.group(1) != _HOST or _alive(int(owner.group(2)), directory / entry)):
            continue
        with contextlib.suppress(OSError):
            os.unlink(directory / entry)
            removed.append(directory / entry)
    return removed


def _alive(pid: int, written: Path) -> bool:
    """Whether process ``pid`` of this host may still be writing ``written``. Not when it is gone,
    a zombie (killed, not yet reaped: a sweep's workers killed with their parent are reparented
    and reaped later), or, where ``/proc`` says so, a process that started after the file was
    last written (the pid reused by another process: pids wrap at 32768 by default)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    started = _linux_start(pid)
    if started is None:
        return True  # no /proc to ask: assume the owner lives
    if started == "zombie":
        return False
    try:
        return started <= written.stat().st_mtime
    except OSError:
        return True


def _linux_start(pid: int):
    """``"zombie"``, the start time of process ``pid`` (seconds since the epoch, to the clock tick
    and rounded down), or None where /proc cannot tell (not Linux, or the process just went)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
        boot = next(float(line.split()[1]) for line in Path("/proc/stat").read_text().splitlines()
                    if line.startswith("btime "))
    except (OSError, StopIteration, ValueError, IndexError):
        return None
    fields = stat[stat.rindex(")") + 2:].split()  # the command name may hold spaces and parentheses
    if fields[0] in ("Z", "X"):
        return "zombie"
    return boot + int(fields[19]) / os.sysconf("SC_CLK_TCK")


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


RECORD_FORMAT = "fsmrac batch record 1"


def write_record(items: list, path: Path) -> Path:
    """Write one batch record atomically: ``items`` are ``(key, result, seconds)`` of runs
    without traces (layout in the module docstring)."""
    import h5py

    path = Path(path)
    string = h5py.string_dtype()
    where = str(path.parent)
    texts: dict[str, list] = {name: [] for name in ("key", "name", "status", "divergence_reason", "code_hash",
                                                    "controller", "controller_label", "design", "config")}
    numbers: dict[str, list] = {"diverged_at": [], "seconds": []}
    seed_names = sorted({name for _, result, _ in items for name in result.scenario.seeds()})
    seeds: dict[str, list] = {name: [] for name in seed_names}
    metric_names = list(dict.fromkeys(name for _, result, _ in items for name in result.metrics))
    metrics: dict[str, list] = {name: [] for name in metric_names}
    for key, result, seconds in items:
        scenario = result.scenario
        config = scenario.to_dict()
        config["output"] = {**config["output"], "dir": where}
        for name, value in (("key", key), ("name", scenario.name), ("status", result.status),
                            ("divergence_reason", result.divergence_reason), ("code_hash", result.code_hash),
                            ("controller", scenario.controller.kind),
                            ("controller_label", component_words(scenario.controller)),
                            ("design", json.dumps(result.design)), ("config", json.dumps(config))):
            texts[name].append(value)
        numbers["diverged_at"].append(float("nan") if result.diverged_at is None else float(result.diverged_at))
        numbers["seconds"].append(float(seconds))
        own = scenario.seeds()
        for name in seed_names:
            seeds[name].append(own.get(name, -1))
        for name in metric_names:
            metrics[name].append(result.metrics.get(name))
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            f.attrs["format"] = RECORD_FORMAT
            f.attrs["fsmrac_version"] = __version__
            f.attrs["output_dir"] = str(path.parent.resolve())
            f.attrs["runs"] = len(items)
            for key, value in versions().items():
                f.attrs[key] = value
            runs = f.create_group("runs")
            for name, values in texts.items():
                runs.create_dataset(name, data=values, dtype=string)
            for name, values in numbers.items():
                runs.create_dataset(name, data=np.array(values, dtype=float))
            for name, values in seeds.items():
                runs.create_dataset(name, data=np.array(values, dtype=np.int64))
            group = f.create_group("metrics")
            for name, values in metrics.items():
                whole = all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in values)
                data = (np.array(values, dtype=np.int64) if whole
                        else np.array([np.nan if v is None else float(v) for v in values]))
                ds = group.create_dataset(name, data=data)
                ds.attrs["units"], ds.attrs["long_name"] = METRICS.get(name, ("", name))
    return path


def read_record(path: Path) -> list[dict]:
    """A batch record's runs: ``[{"key", "attrs", "metrics"}]``, ``attrs`` as a run file's root
    attributes (status, diverged_at, seconds, ...) and its config, ``metrics`` as its /metrics.
    Raises OSError, KeyError or ValueError if the file is not a whole record."""
    import h5py

    with h5py.File(path, "r") as f:
        if _text(f.attrs.get("format", "")) != RECORD_FORMAT:
            raise ValueError(f"{path}: not a batch record")
        runs, group = f["runs"], f["metrics"]
        columns = {name: runs[name][()] for name in runs}
        values = {name: group[name][()] for name in group}
        count = int(f.attrs["runs"])
    if any(len(column) != count for column in (*columns.values(), *values.values())):
        raise ValueError(f"{path}: columns of unequal length")
    out = []
    for i in range(count):
        attrs = {name: (_text(column[i]) if column.dtype.kind in "OSU" else column[i].item())
                 for name, column in columns.items() if name != "key"}
        metrics = {name: column[i].item() for name, column in values.items()}
        out.append({"key": _text(columns["key"][i]), "attrs": attrs, "metrics": metrics})
    return out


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

