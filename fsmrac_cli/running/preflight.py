"""The checks before a run, beyond each field's own range: the controller design succeeds
and is finite, each component's checks against the whole scenario, and the memory the run
will need (:func:`footprint`)."""

from __future__ import annotations

import math
from pathlib import Path

from ..components import COMPONENTS
from ..errors import MAX_SHOWN
from ..simulation.delay import delay_line_samples
from ..simulation.recorded import SIGNALS
from .design import design_law


def _finite(value) -> bool:
    import numpy as np

    if value is None:  # an absent part (e.g. a law without a nominal part)
        return True
    if isinstance(value, float):  # most of a design's values: no array needed
        return math.isfinite(value)
    if isinstance(value, int):  # sizes, counts
        return True
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return True  # not numeric (labels, kinds)
    return bool(np.all(np.isfinite(array)))


def footprint(scenario, law=None) -> dict:
    """What a run will hold and store, estimated before it starts.

    ``rows x columns`` float64 traces (kept in memory, then written), plus every
    table a component draws before the run (three copies: draw, filter, scale),
    plus the ring buffers of the delay lines.
    """
    law = law if law is not None else design_law(scenario)
    steps = scenario.duration / scenario.plant_step
    traces = getattr(scenario.output, "traces", "all") != "none"  # none: metrics and status only
    rows = math.floor(steps / scenario.output.decimate) + 1 if traces else 1
    columns = len(SIGNALS) + max(law.n_basis, 1)
    tables = {field: getattr(scenario, field).table_samples(scenario.duration) for field in COMPONENTS}
    table_bytes = 3 * 8 * sum(tables.values())
    trace_bytes = 8 * rows * columns
    delays = delay_line_samples(scenario.delay, scenario.plant_step)
    delay_bytes = 8 * sum(delays.values())
    return {"steps": steps, "rows": rows, "columns": columns, "trace_bytes": trace_bytes,
            "table_bytes": table_bytes, "tables": tables, "delay_bytes": delay_bytes, "delays": delays,
            "memory_bytes": trace_bytes + table_bytes + delay_bytes,
            "file_bytes": 8 * rows * (len(SIGNALS) + law.n_basis) if traces else 0}


def size_text(n_bytes: float) -> str:
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{n_bytes:.0f} B"


def preflight(scenario, source: Path) -> list[str]:
    """Every check that can be made before simulating, beyond each field's own range:
    the controller design succeeds and is finite, each component's checks against
    the whole scenario, and the memory the run will need."""
    problems = []
    for field in COMPONENTS:
        for text in getattr(scenario, field).preflight(scenario):
            what, _, fix = text.partition("; fix:")
            problems.append(f"{source}: {field}.{what.strip()}. Fix: {fix.strip() or 'see docs/scenarios.md'}.")
    if problems:
        return problems
    import warnings

    import numpy as np

    try:
        with warnings.catch_warnings(), np.errstate(all="ignore"):
            warnings.simplefilter("ignore")
            law = design_law(scenario)
    except (ValueError, ArithmeticError, ImportError) as exc:  # LinAlgError is a ValueError
        message = str(exc) if len(str(exc)) <= 2 * MAX_SHOWN else str(exc)[: 2 * MAX_SHOWN] + "..."
        return [f"{source}: controller, reference, actuator: the controller design fails for these values "
                f"({type(exc).__name__}: {message}). Fix: check those sections (see docs/scenarios.md)."]
    bad = sorted(name for name, value in vars(law).items() if name != "report" and not _finite(value))
    if bad:
        return [f"{source}: controller, reference, actuator: the controller design gives non-finite "
                f"{', '.join(bad)} for these values. Fix: check those sections (extreme values overflow)."]
    estimate = footprint(scenario, law)
    limit = scenario.limits.memory_mb * 2**20
    if estimate["memory_bytes"] > limit:
        table_field = max(estimate["tables"], key=estimate["tables"].get)
        if estimate["delay_bytes"] > max(estimate["table_bytes"], estimate["trace_bytes"]):
            line = max(estimate["delays"], key=estimate["delays"].get)
            fields = f"delay.{line}"
            what = f"its {line} delay line of {estimate['delays'][line]:.3g} values"
            fix = "shorten the delay, or raise plant_step"
        elif estimate["table_bytes"] > estimate["trace_bytes"]:
            fields = ", ".join(f"{table_field}.{f}" for f in getattr(scenario, table_field).table_fields) or table_field
            what = f"its {table_field} table of {estimate['tables'][table_field]:.3g} samples"
            fix = f"coarsen or shorten it ({fields})"
        else:
            fields = "duration, plant_step, output.decimate"
            what = f"{estimate['rows']:.3g} rows x {estimate['columns']} columns of traces"
            need = math.ceil(scenario.output.decimate * estimate["trace_bytes"] / (0.5 * limit))
            fix = f"keep fewer rows (output.decimate: {need} or more), or shorten duration"
        problems.append(
            f"{source}: {fields}: the run would hold about {size_text(estimate['memory_bytes'])} ({what}), more "
            f"than limits.memory_mb ({scenario.limits.memory_mb:g} MiB). Fix: {fix}, or raise the limit with "
            f"--set limits.memory_mb=N.")
    return problems
