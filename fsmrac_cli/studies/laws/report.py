"""``LAWS.md``: the tuning table, the scenario matrix of rankings, the trade-offs, the L1 details.

Every number comes from the study's runs (:mod:`.runs`) through :mod:`.statistics`; the tables
are written by :mod:`fsmrac_cli.markdown`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Optional

from ...markdown import table
from ...storage import atomic_path
from ...sweep.spec import value_label
from . import linearisation
from .protocol import Protocol
from .statistics import flips, kendall_tau

SYMBOL = {"better": "▲ better", "worse": "▼ worse", "tie": "= tie", "n/a": "n/a (too few seeds)", "ref": "reference"}


def _f(value, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, float) and math.isinf(value):
        return "diverged" if value > 0 else "−diverged"
    return f"{value:.{digits}g}"


def _seeds(seeds) -> str:
    seeds = list(seeds)
    if seeds == list(range(seeds[0], seeds[-1] + 1)):
        return f"{seeds[0]}..{seeds[-1]} ({len(seeds)})"
    return ", ".join(map(str, seeds))


def _shown(path: Path) -> str:
    from .protocol import ROOT

    try:
        return str(path.resolve().relative_to(ROOT))
    except ValueError:
        return str(path)


def protocol_section(protocol: Protocol, runner_counts: dict) -> list[str]:
    c = protocol.constraints
    return [
        "## Protocol", "",
        f"Every law of `configs/laws/` is tuned by one rule with one budget (`{_shown(protocol.source)}`; "
        "`fsmrac_cli/studies/laws/protocol.py`):", "",
        f"- **Tuning case**: the thesis challenge (wing rock, low-pass gust, roll-rate noise, 5° step) on the gust "
        f"and noise seeds {_seeds(protocol.tuning_seeds)}; **evaluation** on the seeds "
        f"{_seeds(protocol.evaluation_seeds)}: disjoint, no evaluation run informs a gain.",
        f"- **Budget**: at most {protocol.budget} grid points per law, extensions included, each run on every "
        f"tuning seed plus the delay check on the first {len(protocol.delay_seeds)}; the same for every law.",
        "- **Constraints**, identical for all laws; a grid point must meet all three:",
        f"  1. no divergence on any tuning seed;",
        f"  2. measurement-path time-delay margin ≥ {c.delay_margin_s * 1e3:g} ms: with `delay.measurement: "
        f"{c.delay_margin_s:g}` each delay-seed run must be acceptable by the rule of `fsmrac margins`' bisection "
        f"(not diverged, RMS error ≤ {c.rms_factor:g} × the same seed's undelayed run). Why 10 ms: a flight-control "
        "computer, sensor filtering and a bus add a few milliseconds each; a law that cannot absorb one frame of "
        "a 100 Hz loop is not flyable, and the thesis's MRAC sits at 15 ms (MARGINS.md);",
        f"  3. command activity: mean RMS(uc − u) over the tuning seeds ≤ {c.max_command_gap_deg:g}°. uc − u is "
        "the command the 50 rad/s actuator does not deliver; a law that tracks by chattering shows it here. "
        f"{c.max_command_gap_deg:g}° is a fifth of the 25° travel of the flight-realistic case; the thesis's "
        "FS-MRAC needs about 1°, its MRAC and MFC about 13° (thesis gains).",
        "- **Rule**: among the feasible points, the lowest mean RMS roll error over the tuning seeds.",
        "- **Interior**: a choice on the edge of an axis extends that axis by one geometric step (for every value of "
        "the other axis) while the budget lasts; the table says which grids were extended and whether the choice "
        "ended inside its grid. With no feasible point the grid is extended towards the point closest to feasible.",
        "- The thesis's laws (MFC, MRAC, FS-MRAC, MRAC + hedging) appear twice: at the thesis gains and tuned.",
        "",
        f"Runs: {runner_counts['ran']} simulated in this generation, {runner_counts['done']} read back from "
        "earlier runs of the same code and scenario.", ""]


def tuning_section(protocol: Protocol, tuning: dict) -> list[str]:
    rows = []
    for law in protocol.laws:
        s = tuning.get(law.name)
        if s is None:
            rows.append([law.label, "not tuned (no grid)", "–", "–", "–", "–", "–"])
            continue
        grid = "; ".join(f"{a.label} ∈ {{{', '.join(value_label(v) for v in a.values)}}}" for a in s["axes"])
        first = "; ".join(f"{a.label} ∈ {{{', '.join(value_label(v) for v in a.values)}}}" for a in s["initial"])
        feasible = sum(not sc.failures(protocol.constraints) for sc in s["scores"].values())
        where = ("inside its grid" if s["interior"] else "**on the edge** (budget spent)" if s["chosen"] is not None
                 else "none feasible")
        extended = f"yes, from {first}" if s["extended"] else "no"
        score = s["scores"].get(s["chosen"]) if s["chosen"] is not None else None
        rows.append([law.label, grid, f"{len(s['scores'])} points, {s['runs']} runs, {feasible} feasible",
                     s["chosen_text"], where, extended,
                     _f(score.rms_error_deg) if score else "–"])
    lines = ["## How the gains were chosen", "",
             table(["law", "grid (final)", "budget used", "chosen", "where", "extended", "mean RMS error, tuning (deg)"],
                   rows, align="lllllll"), ""]
    why = [f"- {law.label}: {law.why}." for law in protocol.laws if law.why]
    if why:
        lines += ["Grid notes:", "", *why, ""]
    held = [law.label for law in protocol.laws if law.name in tuning and tuning[law.name]["chosen"] is not None
            and not tuning[law.name]["config_holds"] and not law.thesis]
    if held:
        lines += [f"The shipped configs of {', '.join(held)} do not hold the chosen values: the evaluation runs the "
                  "chosen ones (the config values are the previous protocol's).", ""]
    # why the points failed: per law the count of each failed constraint
    fails = []
    for law in protocol.laws:
        s = tuning.get(law.name)
        if not s:
            continue
        counts: dict[str, int] = {}
        for sc in s["scores"].values():
            for text in sc.failures(protocol.constraints):
                kind = "diverged" if "diverged" in text else "delay" if "delay" in text else "activity"
                counts[kind] = counts.get(kind, 0) + 1
        fails.append([law.label, counts.get("diverged", 0), counts.get("delay", 0), counts.get("activity", 0)])
    lines += ["Grid points that break each constraint (a point may break several):", "",
              table(["law", "diverged on a tuning seed", "delay margin < bound", "RMS(uc − u) > bound"], fails,
                    align="lrrr"), ""]
    return lines


def matrix_section(protocol: Protocol, rankings: dict, labels: dict, reference: str) -> tuple[list[str], dict]:
    """Per scenario a ranking table; then the matrix of verdicts, the agreement between scenarios."""
    lines = ["## Scenario matrix: rankings", "",
             f"Per scenario every entry over the evaluation seeds, ordered by the median RMS roll error with a "
             f"diverged run counted worst (then the 90th percentile). Paired column: median of the per-seed "
             f"difference to **{labels[reference]}** with its distribution-free 95 % interval (sign test on the "
             "shared seeds); an interval that contains 0 is a **tie** with the reference, and the order among tied "
             "entries is not established. The mean over stable runs is beside, labelled so: it leaves the diverged "
             "runs out and ranks nothing.", ""]
    verdicts: dict[str, dict[str, str]] = {}
    orders = {}
    for scenario, ranks in rankings.items():
        text = protocol.scenarios[scenario][0]
        rows = []
        for i, r in enumerate(ranks, 1):
            s, p = r["summary"], r["paired"]
            if p is None:
                diff = "reference"
            elif p.n == 1:
                diff = f"{_f(p.median)} (one run: {p.verdict})"
            else:
                diff = f"{_f(p.median)} [{_f(p.low)}, {_f(p.high)}] {p.verdict}"
            rows.append([i, labels[r["entry"]], f"{s.ok}/{s.n} [{_f(s.success[0], 2)}, {_f(s.success[1], 2)}]",
                         _f(s.median), _f(s.p90), diff, _f(s.stable_mean), _f(s.gap_median), _f(s.rate_median),
                         _f(s.saturated_median, 2)])
            verdicts.setdefault(r["entry"], {})[scenario] = p.verdict if p is not None else "ref"
        orders[scenario] = [r["entry"] for r in ranks]
        lines += [f"### {text}", "",
                  table(["#", "entry", "success [95 % Wilson]", "median RMS error (deg)", "90th pct (deg)",
                         "paired diff. to ref. (deg) [95 %]", "mean over stable runs only (deg)",
                         "median RMS(uc − u) (deg)", "median RMS uc rate (deg/s)", "median saturated fraction"],
                        rows, align="rlllllllll"), ""]
    scenarios = list(rankings)
    rows = [[labels[e]] + [SYMBOL.get(verdicts[e].get(s, "n/a"), "–") for s in scenarios] for e in labels]
    lines += ["### The matrix: each entry against the reference, every scenario", "",
              table(["entry", *[protocol.scenarios[s][0].split(" (")[0].split(":")[0] for s in scenarios]], rows,
                    align="l" * (1 + len(scenarios))), ""]
    base = scenarios[0]
    taus = [[protocol.scenarios[s][0], _f(kendall_tau(orders[base], orders[s]), 2)] for s in scenarios[1:]]
    lines += [f"Agreement of each scenario's order with the {protocol.scenarios[base][0]}'s (Kendall's τ over the "
              "entries; 1 = the same order, 0 = unrelated, −1 = reversed):", "",
              table(["scenario", "Kendall τ"], taus, align="lr"), ""]
    flipped = flips(verdicts)
    return lines, {"verdicts": verdicts, "orders": orders, "flips": flipped}


def summary_section(protocol: Protocol, rankings: dict, labels: dict, reference: str, agreement: dict) -> list[str]:
    """The plain-words summary, generated from the verdicts."""
    verdicts, flipped = agreement["verdicts"], agreement["flips"]
    scenarios = list(rankings)
    always_better = [e for e, v in verdicts.items() if v and all(x == "better" for x in v.values())]
    never_worse = [e for e, v in verdicts.items() if v and "worse" not in v.values() and e not in always_better
                   and e != reference]
    always_worse = [e for e, v in verdicts.items() if v and all(x == "worse" for x in v.values())]
    top = {s: labels[rankings[s][0]["entry"]] for s in scenarios}
    diverging = sorted({labels[r["entry"]] for s in scenarios for r in rankings[s] if r["summary"].ok < r["summary"].n})
    lines = ["## What holds across the scenarios", ""]

    def names(items):
        return ", ".join(labels[e] for e in items) if items else "none"

    lines.append(f"- Better than {labels[reference]} on every scenario (paired 95 % interval below 0): "
                 f"{names(always_better)}.")
    lines.append(f"- Never worse, but tied somewhere: {names(never_worse)}.")
    lines.append(f"- Worse on every scenario: {names(always_worse)}.")
    lines.append(f"- Verdicts that flip (better on one scenario, worse on another): "
                 + ("; ".join(f"{labels[e]} (better on "
                              f"{', '.join(s for s, v in verdicts[e].items() if v == 'better')}; worse on "
                              f"{', '.join(s for s, v in verdicts[e].items() if v == 'worse')})" for e in flipped)
                    if flipped else "none") + ".")
    lines.append("- Lowest median error per scenario: " + "; ".join(f"{s}: {t}" for s, t in top.items()) + ".")
    lines.append(f"- Entries with at least one diverged evaluation run somewhere: "
                 f"{', '.join(diverging) if diverging else 'none'}.")
    for scenario, (text, changes) in protocol.scenarios.items():
        if not any(k.startswith("actuator.") and "limit" in k for k in changes):
            continue
        hedged = [r for r in rankings[scenario] if "hedging" in r["entry"]]
        if not hedged:
            lines.append(f"- {text}: no hedging entry in this study; every entry's saturated fraction is in its table.")
            continue
        lines.append(f"- {text}: the limits are active on a median "
                     + ", ".join(f"{_f(100 * r['summary'].saturated_median, 2)} % of the plant steps under "
                                 f"{labels[r['entry']]}" for r in hedged)
                     + ": hedging engages, it hedges a saturation there, not only the actuator's lag.")
    lines.append("")
    return lines


def tradeoff_section(curves: dict, labels: dict) -> list[str]:
    rows = []
    for law, points in curves.items():
        chosen = next((p for p in points if p["chosen"]), None)
        if chosen is None:
            continue
        margin = chosen["margin_s"]
        rows.append([labels[law], len(points), _f(margin * 1e3 if margin is not None else None) +
                     (" (open: no loss up to the search limit)" if chosen["open"] else ""),
                     _f(chosen["rms_error_deg"]), _f(chosen["command_gap_deg"]), _f(chosen["command_rate_deg_s"])])
    return ["## Trade-offs", "",
            "Each law's first tuning axis swept at the chosen values of the others (tuning seeds; delay margin by "
            "bisection on the first tuning seed, `fsmrac margins`' rule, plant-step resolution): the cost of a "
            "higher gain in delay margin and in command activity. Star: the tuned point; hollow: a point that "
            "breaks a constraint.", "",
            "![laws_tradeoff_delay](laws_tradeoff_delay.png)", "", "![laws_tradeoff_activity](laws_tradeoff_activity.png)",
            "", table(["law (tuned point)", "gains swept", "delay margin (ms)", "mean RMS error (deg)",
                       "RMS(uc − u) (deg)", "RMS uc rate (deg/s)"], rows, align="lrllll"), ""]


def l1_section(details: list[dict], protocol: Protocol) -> list[str]:
    if not details:
        return []
    rows = [[d["label"], f"{d['sample_time']:g}", _f(d["bandwidth"]), d["status"], _f(d["sigma_hat_rms"]),
             _f(d["truth_rms"]), _f(d["uad_error_rms"]), _f(d["rms_error_deg"]), _f(d["rms_command_gap_deg"]),
             _f(d["rms_command_rate_deg_s"])] for d in details]
    return ["## L1 at the thesis's sample time", "",
            "The piecewise-constant law sets σ̂_k = −Φ(Ts)⁻¹ e^(Am Ts) x̃_k with Φ(Ts) = Am⁻¹(e^(Am Ts) − I) ≈ Ts I: the "
            "prediction error divided by the sample time. At the thesis's Ts = 0.1 ms the roll-rate noise (σ = 0.01 "
            "rad/s per sample) enters x̃ each sample, so σ̂ is in effect a numerical derivative of the noise: its RMS "
            "is orders of magnitude above the Δ + δ_ex it estimates, and only the low-pass C(s) makes the command "
            "usable. At 1 ms the same noise is divided by a ten times longer sample. Both are laws of the study "
            "(`l1.yaml`, `l1_sampled.yaml`), tuned by the same rule; the filter bandwidth is the knob that sets the "
            f"command activity. Challenge case, evaluation seed {protocol.evaluation_seeds[0]}:", "",
            table(["entry", "Ts (s)", "bandwidth (rad/s)", "status", "RMS σ̂ (rad/s²)", "RMS Δ + δ_ex (rad/s²)",
                   "RMS(uad − Δ − δ_ex)", "RMS error (deg)", "RMS(uc − u) (deg)", "RMS uc rate (deg/s)"], rows,
                  align="llllllllll"), ""]


def chowdhary_section(rows: list[dict]) -> list[str]:
    head, body = rows[0], rows[1:]
    return ["## Concurrent learning on Chowdhary's set-up (`configs/laws/chowdhary_cl.yaml`)", "",
            f"W* = the plant's weights, ‖W*‖ = {head['w_star_norm']:.4g}. LITERATURE.md reports ‖W − W*‖ ≈ 0.8 for "
            "plain MRAC in Chowdhary's own code (its reference model starts at the plant state; ours starts at rest, "
            "see the config for every difference).", "",
            table(["law", "status", "RMS error (deg)", "‖W − W*‖ at 40 s", "of ‖W*‖", "stack size"],
                  [[r["label"], r["status"], _f(r["rms_error_deg"]), _f(r["weight_error"]),
                    f"{_f(100 * r['relative'])} %", "–" if r["stack"] is None else r["stack"]] for r in body],
                  align="llllll"), ""]


def write_report(out: Path, protocol: Protocol, parts: dict, quick: bool, seconds: Optional[float]) -> Path:
    from ...analysis.approximation import approximation_markdown, approximation_table

    labels, reference = parts["labels"], parts["reference"]
    matrix, agreement = matrix_section(protocol, parts["rankings"], labels, reference)
    lines = ["# The field's adaptive laws on the thesis's testbed", "",
             "Generated by `fsmrac study laws` (fsmrac_cli/studies/laws/): every number below comes from the runs it "
             "made; rerun it to regenerate this file. One scenario file per law in `configs/laws/` (the thesis's "
             "challenge case, `configs/base.yaml`, with the law's controller); the protocol and the scenario matrix "
             "are `configs/laws/study/protocol.yaml`.", ""]
    if quick:
        lines += ["**Quick run** (`--quick`): short runs, few seeds, thinned grids — a smoke test of the pipeline, "
                  "not results.", ""]
    if seconds is not None:
        p = parts["plan"]
        lines += [f"Cost of this generation: {parts['counts']['ran']} runs simulated through the sweep machinery "
                  f"(tuning and evaluation) and {parts['counts']['done']} reused, plus the trade-off margins' "
                  f"bisection probes; {seconds / 60:.1f} min wall time on {parts['workers']} worker processes"
                  + (f" ({parts['load_note']})" if parts.get("load_note") else "") + ". Planned before any grid "
                  f"extension: {p['total']} runs (tuning {p['tuning']}, trade-off probes about {p['margins']}, "
                  f"evaluation {p['evaluation']}).", ""]
    failed = parts["counts"].get("failed") or {}
    if failed:
        first = next(iter(failed.values()))
        lines += [f"**{len(failed)} runs could not run** (an error, counted as failures of their law below, but a "
                  f"fault of the study to fix): first message: `{first[:300]}`", ""]
    lines += summary_section(protocol, parts["rankings"], labels, reference, agreement)
    lines += ["![laws_scenarios](laws_scenarios.png)", ""]
    lines += protocol_section(protocol, parts["counts"])
    lines += tuning_section(protocol, parts["tuning"])
    lines += tradeoff_section(parts["curves"], {law.name: law.label for law in protocol.laws})
    lines += matrix
    lines += l1_section(parts["l1"], protocol)
    lines += chowdhary_section(parts["chowdhary"])
    lines += linearisation.section(out)
    lines += ["## RBF approximation of the thesis's wing-rock term", "",
              "Least-squares fit of a Gaussian RBF network (bias, n × n centres spanning the box, widths = spacing) to "
              "Δ(φ, p) of (2.4) (fsmrac_cli/analysis/approximation.py); the state basis (3.11) represents it exactly. "
              "Operating box |φ| ≤ 0.2 rad, |p| ≤ 0.1 rad/s; literature box [−2, 2]² (Chowdhary's RBF set-ups).", "",
              approximation_markdown(approximation_table()), "",
              "## Time-delay margins", "",
              "Every law's measurement- and command-path delay margin at its shipped config (bisection brackets on "
              "simulations, `fsmrac margins`) is in [MARGINS.md](MARGINS.md), with the command that regenerates it.",
              ""]
    path = out / "LAWS.md"
    with atomic_path(path) as tmp:
        tmp.write_text("\n".join(lines))
    return path
