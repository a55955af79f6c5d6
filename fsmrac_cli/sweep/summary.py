"""The sweep summary, written atomically: one row per run as CSV and as an HDF5
table, and the data cube ``summary.nc`` (netCDF-4) for xarray."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np

from ..storage import atomic_path
from .execute import METRICS

BASE_COLUMNS = ("key", "seed", "status", "diverged_at", *METRICS, "seconds", "message", "file")


def columns(axis_keys: list[str]) -> list[str]:
    return ["key", *axis_keys, *BASE_COLUMNS[1:]]


def write_csv(rows: list[dict], axis_keys: list[str], path: Path) -> Path:
    names = columns(axis_keys)
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=names)
            writer.writeheader()
            for row in rows:
                writer.writerow({k: _cell(row.get(k)) for k in names})
    return path


def _cell(value):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    return f"{value:.10g}" if isinstance(value, float) else value


def write_hdf5(rows: list[dict], axis_keys: list[str], path: Path, attrs: dict) -> Path:
    """Group ``/summary`` with one 1-D dataset per column (numbers float64, NaN when
    missing; text as UTF-8 strings); the axis values' labels are in ``<axis>`` and,
    where numeric, in ``<axis>_value``."""
    import h5py

    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            for key, value in attrs.items():
                f.attrs[key] = value
            group = f.create_group("summary")
            for name in columns(axis_keys):
                values = [row.get(name) for row in rows]
                if name in ("seed", "diverged_at", *METRICS, "seconds"):
                    group.create_dataset(name, data=np.array([math.nan if v is None else float(v) for v in values]))
                else:
                    group.create_dataset(name, data=[str(v) for v in values], dtype=h5py.string_dtype())
            for name in axis_keys:
                numeric = [row.get(f"{name}__value") for row in rows]
                if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in numeric):
                    group.create_dataset(f"{name}_value", data=np.array(numeric, dtype=float))
    return path


def dimension_name(key: str) -> str:
    """``"actuator.omega"`` -> ``"actuator_omega"`` (a netCDF / xarray name)."""
    import re

    return re.sub(r"[^A-Za-z0-9_]", "_", key)


def write_netcdf(rows: list[dict], axes: list, seeds: tuple, path: Path, attrs: dict, scenario=None) -> Path:
    """The sweep as a data cube in netCDF-4 (HDF5 with dimension scales), written
    with h5py alone, so the CLI needs neither xarray nor h5netcdf; both read it::

        xr.open_dataset("summary.nc").rms_error_deg.mean("seed").sel(actuator_omega=50.27)

    Dimensions: one per sweep axis (numbers as float64 coordinates with units and
    long_name; other values, e.g. controller sections, by their short text, with
    their words in ``<axis>_label``) and ``seed`` (-1 when the sweep replicates no
    seeds: the base scenario's own). Variables, each over every dimension: one per
    metric (units from ``simulation.recorded.METRICS``; NaN unless the run is ok, so
    ``mean("seed")`` averages the runs that stayed bounded), ``status`` ("" for a cell
    that was not run, e.g. a seed that does not apply repeats another cell),
    ``diverged_at`` (s, NaN when none), ``seconds``, ``file``. ``rows`` carry
    ``point``, ``labels``, ``seed`` and, optionally, ``words``."""
    import h5py

    from ..quantities import key_quantity, metric_quantity

    seed_values = list(seeds) if seeds else [-1]
    labelled = " ".join(f"{dimension_name(a.key)}_label" for a in axes
                        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in a.values))
    coords = []  # (name, values, index of a row's value, attrs, words)
    for axis in axes:
        numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in axis.values)
        if numeric:
            values = np.array([float(v) for v in axis.values])
            index = {float(v): i for i, v in enumerate(axis.values)}
            q = key_quantity(axis.key, scenario)
            meta = {"units": q.units or "1", "long_name": q.name, "key": axis.key}
        else:
            values = [axis.label(v) for v in axis.values]
            index = {label: i for i, label in enumerate(values)}
            meta = {"long_name": axis.key, "key": axis.key}
        coords.append((dimension_name(axis.key), values, index, meta, numeric))
    shape = tuple(len(c[1]) for c in coords) + (len(seed_values),)
    seed_index = {s: i for i, s in enumerate(seed_values)}

    def cell(row):
        where = []
        for (name, _, index, _, numeric), axis in zip(coords, axes):
            where.append(index[float(row["point"][axis.key])] if numeric else index[row["labels"][axis.key]])
        return (*where, seed_index[-1 if row.get("seed") is None else row["seed"]])

    cells = [cell(row) for row in rows]
    numbers = {name: np.full(shape, np.nan) for name in ("diverged_at", *METRICS, "seconds")}
    texts = {name: np.full(shape, "", dtype=object) for name in ("status", "file", "message")}
    words = {c[0]: [""] * len(c[1]) for c in coords if not c[4]}
    for row, where in zip(rows, cells):
        for name in numbers:
            value = row.get(name)
            if name in METRICS and row.get("status") != "ok":
                value = None  # a diverged or failed run has no metrics to average
            numbers[name][where] = math.nan if value is None else float(value)
        for name in texts:
            texts[name][where] = str(row.get(name) or "")
        for (dim, _, index, _, numeric), axis in zip(coords, axes):
            if not numeric:
                words[dim][index[row["labels"][axis.key]]] = (row.get("words") or {}).get(axis.key, "")

    string = h5py.string_dtype()
    with atomic_path(path) as tmp:
        with h5py.File(tmp, "w") as f:
            for key, value in {**attrs, "Conventions": "CF-1.8"}.items():
                f.attrs[key] = value
            scales = []
            for dim, values, _, meta, numeric in coords:
                ds = f.create_dataset(dim, data=values, dtype=None if numeric else string)
                for key, value in meta.items():
                    ds.attrs[key] = value
                ds.make_scale(dim)
                scales.append(ds)
            ds = f.create_dataset("seed", data=np.array(seed_values, dtype=np.int64))
            ds.attrs["long_name"] = "gust and noise seed (-1: the base scenario's own)"
            ds.make_scale("seed")
            scales.append(ds)
            for dim, labels in words.items():
                ds = f.create_dataset(f"{dim}_label", data=labels, dtype=string)
                ds.attrs["long_name"] = f"{dim} in words"
                ds.dims[0].attach_scale(next(s for s in scales if s.name == f"/{dim}"))

            def variable(name, data, dtype=None, **meta):
                ds = f.create_dataset(name, data=data, dtype=dtype)
                for key, value in meta.items():
                    ds.attrs[key] = value
                for i, scale in enumerate(scales):
                    ds.dims[i].attach_scale(scale)
                if labelled:
                    ds.attrs["coordinates"] = labelled  # CF: the words are coordinates, not data
                return ds

            for name in METRICS:
                q = metric_quantity(name)
                variable(name, numbers[name], units=q.units or "1", long_name=q.name,
                         comment="NaN where status is not ok: diverged and failed runs are not averaged in")
            variable("diverged_at", numbers["diverged_at"], units="s", long_name="time divergence was detected (NaN: none)")
            variable("seconds", numbers["seconds"], units="s", long_name="wall time of the run (0: resumed)")
            variable("status", texts["status"].astype(str).tolist(), dtype=string,
                     long_name="ok, diverged, failed, or empty: not run")
            variable("file", texts["file"].astype(str).tolist(), dtype=string, long_name="run file")
            variable("message", texts["message"].astype(str).tolist(), dtype=string, long_name="error of a failed run")
    return path
