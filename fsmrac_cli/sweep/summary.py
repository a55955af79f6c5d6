"""The sweep summary: one row per run, as CSV and as an HDF5 table, written atomically."""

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
