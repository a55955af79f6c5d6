"""How a claim of the thesis gets its verdict, and the cells the report shows numbers in.

A claim has parts; a part is judged over seeds (:func:`count_verdict`: seed by seed, >= 90 % holds), on a
mean (:func:`interval_verdict`: the whole 95 % t-interval on the claimed side) or on stability
(:func:`stable_verdict`). A reading's verdict is :func:`all_hold` of its parts, the claim's :func:`overall`
over the readings.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..sweep.plots import interval

HOLDS, FAILS, UNSURE = "holds", "does not hold", "cannot tell"
#: Criteria (stated in the report): a fraction of seeds >= HOLD_FRACTION makes a
#: count-based part hold, <= 1 - HOLD_FRACTION makes it fail, anything between cannot tell.
HOLD_FRACTION = 0.9
#: The as-printed update law diverges within a second under every other reading, so no FS-MRAC
#: figure of the thesis can come from it: its rows are shown and excluded from the overall verdict.
RULED_OUT = "(4.29) as printed"
DIAGNOSTIC = "diagnostic:"
COMMAND = 5.0  # deg, the thesis's command amplitude (criteria are stated as fractions of it)

#: Verdicts of the previous committed report, to list what changed (closing note).
PREVIOUS = {
    "2.2": HOLDS, "2.5a": HOLDS, "2.5b": FAILS, "2.7": HOLDS, "2.11": HOLDS, "2.19": HOLDS, "3.2": HOLDS, "3.3": FAILS,
    "4.2": HOLDS, "4.3": HOLDS, "4.29": FAILS, "4.5": FAILS, "4.6": FAILS, "4.9a": HOLDS, "4.9b": HOLDS, "4.10": FAILS,
    "4.11a": HOLDS, "4.11b": HOLDS, "4.12a": FAILS, "4.12b": HOLDS, "mc": FAILS,
}


@dataclass
class Claim:
    text: str
    verdict: str
    reason: str
    key: str = ""                                          # id in PREVIOUS
    table: list[list[str]] = field(default_factory=list)   # reading x result (first row = header)
    changed: str = ""                                      # why the verdict differs from PREVIOUS


@dataclass
class Section:
    figure: str
    title: str
    scenarios: list[str]
    images: list[str]
    table: list[list[str]] = field(default_factory=list)  # first row = header
    claims: list[Claim] = field(default_factory=list)
    notes: str = ""


def count_verdict(k: int, n: int) -> str:
    """A part that must hold seed by seed: holds in >= 90 % of the seeds, fails in <= 10 %."""
    if n == 0:
        return UNSURE
    return HOLDS if k >= HOLD_FRACTION * n else FAILS if k <= (1 - HOLD_FRACTION) * n else UNSURE


def stable_verdict(diverged: int) -> str:
    return HOLDS if diverged == 0 else FAILS


def interval_verdict(values, threshold: float, below: bool = True) -> str:
    """Mean of ``values`` against ``threshold`` with its 95 % interval: holds if the
    whole interval is on the claimed side, fails if it is wholly on the other."""
    if len(values) == 0:
        return FAILS
    mean, half = interval(list(values))
    low, high = mean - half, mean + half
    if not below:
        low, high, threshold = -high, -low, -threshold
    return HOLDS if high < threshold else FAILS if low > threshold else UNSURE


def all_hold(verdicts) -> str:
    """A reading's verdict from its parts: all hold -> holds, one fails -> fails."""
    verdicts = list(verdicts)
    return HOLDS if all(v == HOLDS for v in verdicts) else FAILS if FAILS in verdicts else UNSURE


def overall(rows: list[tuple], axis: str) -> str:
    """Overall verdict over the readings: "holds", "does not hold", "cannot tell", or
    "depends on <axis>: holds under <readings>".

    ``rows`` are ``(name, verdict)``, or ``((name_1, name_2), verdict)`` for two
    reading axes named ``"axis_1 / axis_2"`` (then the verdict says which axis it
    depends on, if only one). Names starting with :data:`RULED_OUT` or
    :data:`DIAGNOSTIC` are shown in the tables but do not count.
    """
    def counted(name):
        text = " ".join(name) if isinstance(name, tuple) else name
        return not (text.startswith(RULED_OUT) or text.startswith(DIAGNOSTIC))

    rows = [(n, v) for n, v in rows if counted(n)]
    verdicts = {v for _, v in rows}
    if verdicts == {HOLDS}:
        return HOLDS
    if verdicts == {FAILS}:
        return FAILS
    holding = [n for n, v in rows if v == HOLDS]
    if not holding:
        return UNSURE
    if rows and isinstance(rows[0][0], tuple):
        names = axis.split(" / ")
        for i, name in enumerate(names):  # does the verdict follow one axis alone?
            by_value: dict = {}
            for n, v in rows:
                by_value.setdefault(n[i], set()).add(v)
            if all(len(v) == 1 for v in by_value.values()):
                return f"depends on {name}: holds under {', '.join(k for k, v in by_value.items() if v == {HOLDS})}"
        return f"depends on {axis}: holds under {', '.join(' + '.join(n) for n in holding)}"
    return f"depends on {axis}: holds under {', '.join(holding)}"


# -- cells ------------------------------------------------------------------
def ci(values, digits=3) -> str:
    """``mean ± half-width of the 95 % interval``."""
    if len(values) == 0:
        return "–"
    mean, half = interval(list(values))
    return f"{mean:.{digits}g} ± {half:.2g}"


def verdict_cell(verdict: str) -> str:
    return f"**{verdict}**"


def number(value, digits=3) -> str:
    """``digits`` significant digits (``1.234e+04`` from 1e4 on); "–" for none or not finite."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}g}" if abs(value) < 1e4 else f"{value:.3e}"


def metrics_table(rows: dict[str, dict], names) -> list[list[str]]:
    """The single runs ``names``: status and metrics, header row first."""
    table = [["scenario", "status", "RMS error (deg)", "max error (deg)", "RMS aileron (deg)", "RMS estimation error (rad)"]]
    for name in names:
        r = rows[name]
        status = r["status"] + (f" at {r['diverged_at']:.3f} s" if r["diverged_at"] is not None else "")
        ok = r["status"] == "ok"
        table.append([f"`{name}`", status, number(r["rms_error_deg"], 4) if ok else "–",
                      number(r["max_error_deg"], 4) if ok else "–",
                      number(r["rms_aileron_deg"], 4) if ok else "–", number(r["rms_estimation_error"], 3) if ok else "–"])
    return table
