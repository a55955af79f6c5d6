"""Sweeps (grids x seeds), their execution on a process pool or a Dask cluster,
the summary table and the sweep plots; CI batches reuse the same execution."""

from .spec import Axis, RunSpec, SweepSpec, load_sweep, parse_axis, parse_seeds

__all__ = ["Axis", "RunSpec", "SweepSpec", "load_sweep", "parse_axis", "parse_seeds"]
