"""Beyond the thesis: the gust-spectrum study (where FS-MRAC beats the MFC, against the gust's centre
frequency) and the Monte Carlo check that the single seed-1 comparison is representative."""

from __future__ import annotations

import math

import numpy as np

from ..plotting import controller_color
from ..sweep.plots import interval
from .figures import controller_label
from .figures import gust_spectrum as gust_spectrum_figure
from .figures import monte_carlo as monte_carlo_figure
from .jobs import PHI, SHAPES, SIGMA, Jobs, Shared, is_ok, keyed
from .verdicts import FAILS, HOLDS, Claim, Section, all_hold, overall, verdict_cell


def gust_spectrum(jobs: Jobs, shared: Shared) -> list[Section]:
    """RMS error of each controller against the gust's centre frequency, every shape."""
    sections = []
    study = keyed(shared.study, "disturbance.shape", "disturbance.corner", "controller")
    seeds = sorted({k[-1] for k in study})
    centres = sorted({k[1] for k in study})
    controllers = tuple((key, name, controller_color(controller_label(key, name))) for key, name in ((SIGMA, "FS-MRAC"), ("mrac", "MRAC"), ("mfc", "MFC")))
    table = [["gust shape", "centre (rad/s)", *[f"{name} RMS (deg)" for _, name, _ in controllers], "FS-MRAC - MFC (deg)"]]
    crossings, curves = {}, {}
    for shape in SHAPES:
        means = {}
        for key, name, colour in controllers:
            m, h, lost = [], [], []
            for c in centres:
                v = [study[(shape, c, key, s)]["rms_error_deg"] for s in seeds if is_ok(study.get((shape, c, key, s)))]
                mean, half = interval(v) if v else (math.nan, math.nan)
                m.append(mean)
                h.append(half)
                lost.append(len(seeds) - len(v))
            means[key] = (np.array(m), np.array(h), lost)
            curves.setdefault(shape, []).append((name, colour, m, h, lost))
        d = means[SIGMA][0] - means["mfc"][0]
        found = []
        for i in range(len(centres) - 1):
            if np.isfinite(d[i]) and np.isfinite(d[i + 1]) and np.sign(d[i]) != np.sign(d[i + 1]):
                a, b = math.log(centres[i]), math.log(centres[i + 1])
                found.append((math.exp(a + (b - a) * d[i] / (d[i] - d[i + 1])), "below" if d[i + 1] < 0 else "above"))
        crossings[shape] = (found, d)
        for i, c in enumerate(centres):
            table.append([shape, f"{c:g}", *[f"{means[k][0][i]:.3g} ± {means[k][1][i]:.2g}" +
                                             (f" ({means[k][2][i]} diverged)" if means[k][2][i] else "")
                                             for k, _, _ in controllers], f"{d[i]:+.3g}"])
    gust_spectrum_figure(curves, centres, crossings, len(seeds), jobs.img("gust_spectrum.png"))
    lines = []
    for shape in SHAPES:
        found, d = crossings[shape]
        better = [f"{c:g}" for c, x in zip(centres, d) if x < 0]
        text = "; ".join(f"{c:.2g} rad/s (FS-MRAC {'better' if kind == 'below' else 'worse'} above)" for c, kind in found)
        lines.append(f"- **{shape}**: FS-MRAC beats the MFC (mean) at centres {', '.join(better) or 'none'} rad/s; "
                     f"crossover{'s' if len(found) != 1 else ''}: {text or 'none in 0.1-10 rad/s'}.")
    sections.append(Section(
        "study", "Gust-spectrum study: where FS-MRAC beats the MFC (not in the thesis)",
        ["configs/sweeps/gust_spectrum.yaml"], ["gust_spectrum.png"], table, [],
        notes=(f"RMS roll-angle error against the gust's centre frequency (low-pass corner, resonant peak, band-pass "
               f"centre), 50 s runs, {len(seeds)} seeds per point (fewer than the 32 of the controller comparisons, "
               "for cost), challenging case otherwise. Crossovers are interpolated (log frequency, linear in the "
               "difference of the means) between the centres tried:\n\n" + "\n".join(lines))))
    return sections


def monte_carlo(jobs: Jobs, shared: Shared) -> list[Section]:
    """Is the seed-1 comparison of the three controllers representative of the seeds?"""
    sections = []
    by = keyed(shared.challenge, "disturbance.shape", "command", "controller")
    controllers = ((SIGMA, "FS-MRAC"), ("mrac", "MRAC"), ("mfc", "MFC"))
    table = [["gust shape", "controller", "runs", "diverged", "RMS error mean (deg)", "95 % interval", "s.d.", "min", "max"]]
    verdicts = []
    bars = []
    for j, shape in enumerate(shared.readings):
        means = {}
        for i, (key, name) in enumerate(controllers):
            rs = [by.get((shape, "step", key, s)) for s in shared.seeds]
            v = [r["rms_error_deg"] for r in rs if is_ok(r)]
            mean, half = interval(v)
            means[key] = mean
            table.append([shape, name, str(len(rs)), str(len(rs) - len(v)), f"{mean:.3f}", f"± {half:.3f}",
                          f"{np.std(v, ddof=1):.3f}" if len(v) > 1 else "–", f"{min(v):.3f}", f"{max(v):.3f}"])
            bars.append((j * 4 + i, mean, half, controller_color(controller_label(key, name)), name if j == 0 else None))
        if shape == "lowpass":
            one = {SIGMA: shared.rows["fsmrac_challenge_step"], "mrac": shared.rows["mrac_challenge_step"], "mfc": shared.rows["mfc_challenge_step"]}
            source = "shipped seed-1 runs"
        else:
            one = {k: by.get((shape, "step", k, 1)) for k, _ in controllers}
            source = "sweep seed 1"
        ok = all(is_ok(r) for r in one.values())
        rank_mean = sorted(means, key=means.get)
        rank_one = sorted(one, key=lambda k: one[k]["rms_error_deg"]) if ok else []
        ratio = [by[(shape, "step", SIGMA, s)]["rms_error_deg"] / by[(shape, "step", "mfc", s)]["rms_error_deg"]
                 for s in shared.seeds if is_ok(by.get((shape, "step", SIGMA, s))) and is_ok(by.get((shape, "step", "mfc", s)))]
        r1 = one[SIGMA]["rms_error_deg"] / one["mfc"]["rms_error_deg"] if ok else math.nan
        q1, q3 = np.percentile(ratio, [25, 75])
        rank = 100.0 * np.mean(np.asarray(ratio) < r1)
        if shape == "lowpass":
            mc_change = (f"the criterion is now stated (seed 1 ranks the controllers as the means do, and its "
                         f"FS-MRAC / MFC ratio lies between the seeds' quartiles): the low-pass seed 1's ratio "
                         f"{r1:.2f} is at the {rank:.0f}th percentile of the seeds (quartiles {q1:.2f}-{q3:.2f}); the previous report "
                         f"called it favourable because FS-MRAC's error is below its mean, which a right-skewed "
                         f"distribution makes typical")
        parts = [HOLDS if rank_one == rank_mean else FAILS, HOLDS if q1 <= r1 <= q3 else FAILS]
        verdicts.append((shape, all_hold(parts)))
        names = dict(controllers)
        table.append([shape, f"**{source}**", "ranking " + " < ".join(names[k] for k in rank_one),
                      "mean ranking " + " < ".join(names[k] for k in rank_mean),
                      f"FS/MFC {r1:.2f} ({rank:.0f}th percentile)", f"seeds' quartiles {q1:.2f}-{q3:.2f}", *parts, verdict_cell(verdicts[-1][1])])
    ticks = [(1 + 4 * j, r if r != PHI else "lowpass,\ncubic on phi") for j, r in enumerate(shared.readings)]
    monte_carlo_figure(bars, ticks, len(shared.seeds), jobs.img("monte_carlo.png"))
    sections.append(Section(
        "extra", f"Monte Carlo over {len(shared.seeds)} gust and noise seeds (not in the thesis)",
        ["configs/sweeps/readings_challenge.yaml"], ["monte_carlo.png"], table,
        [Claim("The single-run comparison (seed 1) is representative.", overall(verdicts, shared.axis),
               "Parts: seed 1 ranks the three controllers as their means do; seed 1's FS-MRAC / MFC ratio lies between "
               "the seeds' quartiles. Low-pass: the shipped runs (gust seed 1, noise seed 2); other shapes: the sweep's "
               "seed 1 (gust and noise seed 1).", key="mc", table=[], changed=mc_change)]))
    return sections
