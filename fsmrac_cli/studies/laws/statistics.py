"""Statistics of the laws study: failures count.

- Success rate ``k / n`` with the Wilson score interval (Wilson 1927; Agresti & Coull 1998):
  ``(p + z²/2n ± z sqrt(p(1-p)/n + z²/4n²)) / (1 + z²/n)``, z = 1.96.
- The RMS roll error with a diverged run counted as worst (``+inf``): median and 90th
  percentile are order statistics (the ``inverted_cdf`` quantile: a value of the sample,
  never interpolated), so a law that diverges on more than 10 % of the seeds has an
  infinite 90th percentile and one that diverges on half of them an infinite median.
  The mean over the stable runs only is given beside them, labelled so.
- Paired comparison with the reference law on the shared seeds: ``d_i = e_law,i − e_ref,i``
  (both diverged: 0; one diverged: ±inf), the median of ``d`` and its distribution-free
  95 % interval ``[d_(k), d_(n+1-k)]`` from the sign test (the binomial(n, 1/2) order
  statistics; e.g. Conover, *Practical Nonparametric Statistics*, 3rd ed., §3.2), which
  holds with infinite entries. An interval below 0: better than the reference; above:
  worse; containing 0: a tie.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional

import numpy as np

Z95 = 1.959963984540054


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (module text); (nan, nan) for n = 0."""
    if n <= 0:
        return math.nan, math.nan
    p = successes / n
    denominator = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denominator
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denominator
    return max(0.0, centre - half), min(1.0, centre + half)


def worst_counted(rows: list[dict], metric: str = "rms_error_deg") -> np.ndarray:
    """The metric of every run, +inf where the run is not ok (diverged or failed)."""
    return np.array([r[metric] if r["status"] == "ok" and math.isfinite(r.get(metric, math.nan)) else math.inf
                     for r in rows], dtype=float)


def quantile(values: np.ndarray, q: float) -> float:
    """An order statistic (no interpolation: inf stays inf)."""
    if values.size == 0:
        return math.nan
    return float(np.quantile(values, q, method="inverted_cdf"))


def sign_test_ranks(n: int, confidence: float = 0.95) -> Optional[int]:
    """The largest k with P(B <= k - 1) <= (1 - confidence) / 2, B ~ binomial(n, 1/2): the
    interval [d_(k), d_(n+1-k)] covers the median with at least ``confidence``; None if n is too small."""
    from scipy.stats import binom

    alpha = (1.0 - confidence) / 2.0
    k = 0
    while k + 1 <= n and binom.cdf(k, n, 0.5) <= alpha:
        k += 1
    return k if k >= 1 else None


def paired_differences(law: list[dict], reference: list[dict], metric: str = "rms_error_deg") -> np.ndarray:
    """``d_i`` on the seeds both have (module text)."""
    ref = {r["seed"]: r for r in reference}
    out = []
    for row in law:
        other = ref.get(row["seed"])
        if other is None:
            continue
        a, b = worst_counted([row], metric)[0], worst_counted([other], metric)[0]
        out.append(0.0 if math.isinf(a) and math.isinf(b) else a - b)
    return np.array(out, dtype=float)


@dataclass(frozen=True)
class Paired:
    n: int
    median: float
    low: float
    high: float

    @property
    def verdict(self) -> str:
        if self.n == 0 or math.isnan(self.low):
            return "n/a"
        if self.n == 1 and self.low == 0.0:
            return "tie"
        if self.high < 0:
            return "better"
        if self.low > 0:
            return "worse"
        return "tie"


def paired(law: list[dict], reference: list[dict], metric: str = "rms_error_deg") -> Paired:
    d = np.sort(paired_differences(law, reference, metric))
    n = d.size
    if n == 0:
        return Paired(0, math.nan, math.nan, math.nan)
    k = sign_test_ranks(n)
    if k is None:  # one run (a scenario without random inputs): its difference; else too few seeds
        return Paired(n, float(d[0]), float(d[0]), float(d[0])) if n == 1 else Paired(n, quantile(d, 0.5), math.nan,
                                                                                        math.nan)
    return Paired(n, quantile(d, 0.5), float(d[k - 1]), float(d[n - k]))


@dataclass(frozen=True)
class Summary:
    """One law on one scenario."""

    n: int
    ok: int
    success: tuple[float, float]
    median: float
    p90: float
    stable_mean: float
    gap_median: float
    rate_median: float
    saturated_median: float


def summarise(rows: list[dict]) -> Summary:
    e = worst_counted(rows)
    ok = [r for r in rows if r["status"] == "ok"]

    def median_of(metric: str) -> float:
        values = [r.get(metric, math.nan) for r in ok]
        values = [v for v in values if math.isfinite(v)]
        return float(np.median(values)) if values else math.nan

    stable = [r["rms_error_deg"] for r in ok if math.isfinite(r["rms_error_deg"])]
    return Summary(len(rows), len(ok), wilson(len(ok), len(rows)), quantile(e, 0.5), quantile(e, 0.9),
                   float(np.mean(stable)) if stable else math.nan, median_of("rms_command_gap_deg"),
                   median_of("rms_command_rate_deg_s"), median_of("saturated_fraction"))


def ranking(by_entry: dict[str, list[dict]], reference: str) -> list[dict]:
    """Entries ordered by the median RMS error (diverged = worst), then the 90th percentile; each
    with its summary and its paired comparison with ``reference``."""
    out = []
    for name, rows in by_entry.items():
        s = summarise(rows)
        p = paired(rows, by_entry[reference]) if name != reference and reference in by_entry else None
        out.append({"entry": name, "summary": s, "paired": p})
    out.sort(key=lambda r: (r["summary"].median, r["summary"].p90, r["entry"]))
    return out


def kendall_tau(first: list[str], second: list[str]) -> float:
    """Kendall's tau between two orderings of the same names (the common names only)."""
    common = [n for n in first if n in second]
    position = {n: i for i, n in enumerate(second)}
    concordant = discordant = 0
    for i in range(len(common)):
        for j in range(i + 1, len(common)):
            if position[common[i]] < position[common[j]]:
                concordant += 1
            else:
                discordant += 1
    pairs = concordant + discordant
    return (concordant - discordant) / pairs if pairs else math.nan


def flips(verdicts: dict[str, dict[str, str]]) -> dict[str, list[str]]:
    """Entry -> its distinct verdicts across scenarios when both 'better' and 'worse' occur."""
    out = {}
    for entry, by_scenario in verdicts.items():
        kinds = set(by_scenario.values())
        if {"better", "worse"} <= kinds:
            out[entry] = sorted(kinds)
    return out
