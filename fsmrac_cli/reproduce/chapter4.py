"""Chapter 4 of the thesis, Fourier-series MRAC: the Fourier series of f(t) = t (Figures 4.2, 4.3), FS-MRAC on
the challenging case and the three-controller comparisons (4.5-4.8), unmodelled actuator dynamics (4.9), the
sample time (4.10), empirical disturbance rejection (4.11) and the gust variants (4.12, 4.13)."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np

from ..analysis.fourier import errors, plot_lengths, plot_periods
from ..analysis.rejection import AMPLITUDES, FREQUENCIES, plot_rejection, run_rejection, write_table
from ..analysis.stability import adaptive_loop_analysis
from ..storage import read_result
from .figures import overlay, signal_plot
from .jobs import AS_PRINTED, PHI, SHAPES, SIGMA, SINGLE_SEEDS, Jobs, Shared, is_ok, keyed, max_difference, trace
from .verdicts import (COMMAND, DIAGNOSTIC, FAILS, HOLDS, RULED_OUT, Claim, Section, all_hold, ci, count_verdict,
                       interval_verdict, metrics_table, number, overall, stable_verdict, verdict_cell)

def fourier(jobs: Jobs) -> list[Section]:
    """Figures 4.2, 4.3: the Fourier series of f(t) = t on a 50 s window."""
    sections = []
    plot_periods(50.0, jobs.img("fig_4_2.png"))
    plot_lengths(50.0, jobs.img("fig_4_3.png"))
    ns, ratios = [1, 2, 5, 10, 20, 50], [1.0, 2.0, 3.0, 4.0, 6.0]
    e = errors(50.0, ns, ratios)
    table = [["T / window", *[f"N = {n}" for n in ns]]]
    table += [[f"{r:g} (classical)", *[number(v) for v in row]] for r, row in zip(ratios, e["classical"])]
    table += [[f"{r:g} (least squares)", *[number(v) for v in row]] for r, row in zip(ratios, e["least_squares"])]
    c3, c2 = e["classical"][2], e["classical"][1]
    sections.append(Section(
        "4.2, 4.3", "Fourier series of f(t) = t on a 50 s window", ["fsmrac fourier --window 50"],
        ["fig_4_2.png", "fig_4_3.png"], table,
        [Claim("A period T of at least 3x the operation time gives a satisfactory representation.", HOLDS,
               f"with the classical coefficients (4.4)-(4.6) the max error on the window is {c2[3]:.0f} at T = 2x (the "
               f"sawtooth's jump sits at the window's end) and {c3[3]:.1f} (8 % of 50) at T = 3x, N = 10. A least-squares "
               f"fit of the same basis on the window is exact to {e['least_squares'][1][3]:.0e} already at T = 2x.",
               key="4.2"),
         Claim("The error decreases as the series length N increases.", HOLDS,
               f"classical, T = 3x: {c3[0]:.1f}, {c3[2]:.1f}, {c3[3]:.1f}, {c3[5]:.2f} for N = 1, 5, 10, 50 (slowly, ~1/N).",
               key="4.3")]))
    return sections


def fsmrac(jobs: Jobs, shared: Shared, gust_rms: dict) -> list[Section]:
    """Figures 4.5-4.8: FS-MRAC on the challenging case, (4.29) as printed, the three-controller comparisons;
    ``gust_rms`` from :func:`fsmrac_cli.reproduce.chapter2.gust_readings`."""
    rows, runs = shared.rows, shared.runs
    sections = []
    overlay([("FS-MRAC", runs["fsmrac_challenge_step"])], jobs.img("fig_4_5.png"), "FS-MRAC (leakage sigma), step")
    overlay([("FS-MRAC", runs["fsmrac_challenge_sine"])], jobs.img("fig_4_7.png"), "FS-MRAC (leakage sigma), sine")
    overlay([("MFC", runs["mfc_challenge_step"]), ("MRAC", runs["mrac_challenge_step"]),
             ("FS-MRAC (sigma)", runs["fsmrac_challenge_step"]), ("FS-MRAC as written", runs["fsmrac_challenge_step_as_written"])],
            jobs.img("fig_4_6.png"), "three controllers, challenging case, step")
    overlay([("MFC", runs["mfc_challenge_sine"]), ("MRAC", runs["mrac_challenge_sine"]),
             ("FS-MRAC (sigma)", runs["fsmrac_challenge_sine"]), ("FS-MRAC as written", runs["fsmrac_challenge_sine_as_written"])],
            jobs.img("fig_4_8.png"), "three controllers, challenging case, sine")
    linear = adaptive_loop_analysis(jobs.scenario("challenge.yaml"))
    g, s = linear["gamma_sigma"], linear["sigma"]
    fs, mfc, mrac = (rows[n]["rms_error_deg"] for n in ("fsmrac_challenge_step", "mfc_challenge_step", "mrac_challenge_step"))
    fs_sine, mfc_sine = rows["fsmrac_challenge_sine"]["rms_error_deg"], rows["mfc_challenge_sine"]["rms_error_deg"]
    written = rows["fsmrac_challenge_step_as_written"]
    # the right-most pole pair (the imaginary part of *that* pair: the largest imaginary part
    # of all poles is the stable actuator pair's, -52.6 +- 40.1j)
    unstable = max(g["closed_loop_poles"], key=lambda p: (p.real, abs(p.imag)))
    names = ["mfc_challenge_step", "mrac_challenge_step", "fsmrac_challenge_step", "fsmrac_challenge_step_as_written",
             "mfc_challenge_sine", "mrac_challenge_sine", "fsmrac_challenge_sine", "fsmrac_challenge_sine_as_written"]
    table = metrics_table(rows, names)
    table += [["**linearised loop**", "closed loop", "gain margin (dB)", "phase margin (deg)", "crossover (rad/s)", "rate gain"],
              ["(4.29) as written, leak 20 1/s", "unstable" if not g["closed_loop_stable"] else "stable",
               number(g["gain_margin_db"]), number(g["phase_margin_deg"]), number(g["gain_crossover_rad_s"]), number(g["quasi_static_rate_gain"])],
              ["sigma form, leak 100 1/s", "stable" if s["closed_loop_stable"] else "unstable", number(s["gain_margin_db"]),
               number(s["phase_margin_deg"]), number(s["gain_crossover_rad_s"]), number(s["quasi_static_rate_gain"])]]
    by = keyed(shared.challenge, "disturbance.shape", "command", "controller")
    laws = ((SIGMA, "sigma form"), (AS_PRINTED, RULED_OUT))

    def metric(shape, command, controller, name="rms_error_deg"):
        return {s: by[(shape, command, controller, s)][name] for s in shared.seeds
                if is_ok(by.get((shape, command, controller, s)))}

    printed = [["gust shape", "diverged, step", "diverged, sine", "diverged at (s), mean", "verdict"]]
    printed_v = []
    for shape in shared.readings:
        lost = {c: [by.get((shape, c, AS_PRINTED, s)) for s in shared.seeds] for c in ("step", "sine")}
        n_lost = {c: sum(not is_ok(r) for r in v) for c, v in lost.items()}
        times = [r["diverged_at"] for v in lost.values() for r in v if r is not None and r["diverged_at"] is not None]
        printed_v.append((shape, stable_verdict(n_lost["step"] + n_lost["sine"])))
        printed.append([shape, f"{n_lost['step']} of {len(shared.seeds)}", f"{n_lost['sine']} of {len(shared.seeds)}",
                        ci(times), verdict_cell(printed_v[-1][1])])
    close = [["gust shape", "update law", "FS-MRAC RMS step (deg)", "sine (deg)", "estimate residual / gust RMS",
              "close (step)", "close (sine)", "removed", "verdict"]]
    close_v = []
    less = [["gust shape", "update law", "FS / MFC step", "FS / MRAC step", "FS / MFC sine", "FS / MRAC sine",
             "seeds FS <= 0.5 MFC (step)", "verdict"]]
    less_v = []
    for shape in shared.readings:
        for law, law_name in laws:
            reading = f"{law_name}, {shape}" if law == AS_PRINTED else shape
            step, sine = metric(shape, "step", law), metric(shape, "sine", law)
            est = metric(shape, "step", law, "rms_estimation_error")
            residual = [est[s] / gust_rms[("lowpass" if shape == PHI else shape, s)] for s in est]
            if not step and not sine:
                close_v.append((reading, FAILS))
                close.append([shape, law_name, "diverged (all)", "diverged (all)", "–", FAILS, FAILS, FAILS,
                              verdict_cell(FAILS)])
                less_v.append((reading, FAILS))
                less.append([shape, law_name, "diverged (all)", "", "", "", "0", verdict_cell(FAILS)])
                continue
            parts = [interval_verdict(list(step.values()), 0.05 * COMMAND), interval_verdict(list(sine.values()), 0.05 * COMMAND),
                     interval_verdict(residual, 0.1)]
            close_v.append((reading, all_hold(parts)))
            close.append([shape, law_name, ci(list(step.values())), ci(list(sine.values())), ci(residual, 2), *parts,
                          verdict_cell(close_v[-1][1])])
            ratio = {}
            for command, values in (("step", step), ("sine", sine)):
                for other in ("mfc", "mrac"):
                    ref = metric(shape, command, other)
                    ratio[(command, other)] = [values[s] / ref[s] for s in values if s in ref]
            parts = [interval_verdict(ratio[k], 0.5) for k in (("step", "mfc"), ("step", "mrac"), ("sine", "mfc"), ("sine", "mrac"))]
            less_v.append((reading, all_hold(parts)))
            less.append([shape, law_name, *[f"{ci(ratio[k], 2)} ({p})" for k, p in
                                            zip((("step", "mfc"), ("step", "mrac"), ("sine", "mfc"), ("sine", "mrac")), parts)],
                         f"{sum(x <= 0.5 for x in ratio[('step', 'mfc')])} of {len(ratio[('step', 'mfc')])}",
                         verdict_cell(less_v[-1][1])])
    sections.append(Section(
        "4.5, 4.6, 4.7, 4.8", "FS-MRAC on the challenging case and the three-controller comparisons",
        ["configs/challenge.yaml (= fsmrac_challenge_step.yaml)", "configs/fsmrac_challenge_sine.yaml",
         "configs/fsmrac_challenge_step_as_written.yaml", "configs/mfc_challenge_*.yaml", "configs/mrac_challenge_*.yaml"],
        ["fig_4_5.png", "fig_4_6.png", "fig_4_7.png", "fig_4_8.png"], table,
        [Claim("The update law (4.29) as printed, with Gamma = 0.2, sigma = 100 and the 50 rad/s actuator, gives a stable "
               "loop (SPEC §3.3: which leakage form reproduces the figures?).", overall(printed_v, shared.axis),
               f"(4.29) as printed, W' = Gamma (beta e'PB - sigma W), diverges at {written['diverged_at']:.2f} s (step) and "
               f"{rows['fsmrac_challenge_sine_as_written']['diverged_at']:.2f} s (sine) with seed 1, and in every seed "
               f"under every gust reading (table): its linearised loop has poles at {unstable.real:+.2f} +- "
               f"{abs(unstable.imag):.1f}j 1/s (gain margin {g['gain_margin_db']:.1f} dB) with the 50 rad/s actuator. "
               f"Only W' = Gamma beta e'PB - sigma W runs (margins {s['gain_margin_db']:.1f} dB / "
               f"{s['phase_margin_deg']:.0f} deg): the thesis's figures cannot come from the law as printed with these "
               "numbers; the tool uses the sigma form for every FS-MRAC figure, and the as-printed rows of the tables "
               "below are shown but do not count in their overall verdicts.", key="4.29", table=printed),
         Claim("FS-MRAC follows the reference model really closely; the disturbance is almost totally removed.",
               overall(close_v, shared.axis),
               f"seed 1: RMS error {fs:.2f} deg (step), {fs_sine:.2f} deg (sine); its estimate of the matched "
               f"disturbance has an RMS residual of {rows['fsmrac_challenge_step']['rms_estimation_error']:.3f} rad "
               f"(equivalent aileron) against a 0.26 rad gust peak. Parts over {len(shared.seeds)} seeds: close = RMS roll-angle error below 0.25 deg "
               "(5 % of the 5 deg command; 95 % interval below); removed = RMS of (adaptive term - matched "
               "disturbance) below 10 % of the gust's RMS. Under the low-pass gust what remains is its low-frequency part, which "
               "passes the weak nominal loop (DC gain 6.25) as slow offsets.", key="4.5", table=close),
         Claim("FS-MRAC's error is much less than the MFC's and the MRAC's.", overall(less_v, shared.axis),
               f"seed 1, step: FS-MRAC {fs:.2f}, MFC {mfc:.2f}, MRAC {mrac:.2f} deg RMS; sine: {fs_sine:.2f} vs MFC "
               f"{mfc_sine:.2f}. Criterion: \"much less\" = at most half, per seed (95 % interval of the ratio below "
               "0.5), against each controller, step and sine.", key="4.6", table=less,
               changed="evaluated under the three gust readings: only the band-pass gust, with no content below "
                       "0.5 rad/s, stays in the band where FS-MRAC out-rejects the MFC (0.78-14 rad/s, Figure 4.11); "
                       "the low-pass and resonant gusts keep flat content below 1 rad/s, where the MFC's integral "
                       "action wins (see the gust-spectrum study)")]))
    return sections


def actuator(jobs: Jobs) -> list[Section]:
    """Figure 4.9: unmodelled actuator dynamics."""
    sections = []
    spec, outcome = jobs.sweep("actuator.yaml", ["actuator.omega=12.57,18.85,50.27,62.83,94.25,125.66"] if jobs.quick else None)
    fs = {float(r["point"]["actuator.omega"]): r for r in outcome.rows if r["labels"]["controller"] == SIGMA}
    hz = {50.27: "8 Hz", 62.83: "10 Hz", 94.25: "15 Hz", 125.66: "20 Hz"}
    runs = [(f"FS-MRAC, {hz[w]}", read_result(Path(fs[w]["file"]))) for w in hz]
    overlay(runs, jobs.img("fig_4_9.png"), "FS-MRAC (sigma), actuator 8, 10, 15, 20 Hz, seed 1; zoom: the thesis's window",
            zoom=((15, 25), (4.98, 5.02)))
    table = [["actuator (rad/s)", "FS-MRAC sigma", "FS-MRAC as written", "MRAC", "MFC"]]
    by = {}
    for r in outcome.rows:
        by[(float(r["point"]["actuator.omega"]), r["labels"]["controller"])] = r
    cell = lambda r: (f"{r['rms_error_deg']:.3f}" if r["status"] == "ok" else f"diverged {r['diverged_at']:.2f} s")  # noqa: E731
    omegas = sorted({k[0] for k in by})
    for w in omegas:
        table.append([f"{w:g} ({w / (2 * math.pi):.0f} Hz)"] + [cell(by[(w, c)]) for c in (SIGMA, AS_PRINTED, "mrac", "mfc")])
    shutil.copyfile(jobs.data / "actuator" / "rms_error_deg_vs_actuator_omega.png", jobs.img("fig_4_9_sweep.png"))

    quick = ["actuator.omega=12.57,37.7,50.27,62.83,94.25,125.66"]
    seeded = keyed(jobs.seeded("readings_actuator.yaml", SINGLE_SEEDS, quick), "disturbance.shape", "actuator.omega")
    seeds = sorted({k[-1] for k in seeded})
    tried = sorted({k[1] for k in seeded})
    below = [w for w in tried if w < 50.27]
    zoom = (15.0, 25.0)
    close_t = [["gust shape", "max difference to 20 Hz, 8-15 Hz, 15-25 s (deg)", "seeds < 0.02 deg", "verdict"]]
    inside_t = [["gust shape", "max |roll angle - 5 deg|, 8-20 Hz, 15-25 s (deg)", "seeds < 0.02 deg", "verdict"]]
    limit_t = [["gust shape", "diverged at 8-20 Hz", "lowest stable (Hz), per seed", "difference to 8 Hz, 15-25 s (deg), "
                "at " + ", ".join(f"{w / (2 * math.pi):.0f}" for w in sorted(below, reverse=True)[:4]) + " Hz",
                "stable 8-20 Hz", "starts to vary below 8 Hz", "then lost", "verdict"]]
    close_v, inside_v, limit_v = [], [], []
    for shape in SHAPES:
        diffs, offsets, varies, lost, lowest, diverged_top, by_freq = [], [], 0, 0, [], 0, {}
        for seed in seeds:
            top = [seeded.get((shape, w, seed)) for w in hz]
            if not all(is_ok(r) for r in top):
                diverged_top += 1
                continue
            diffs.append(max(max_difference(r, top[-1], zoom) for r in top[:-1]))
            t, x = trace(top[0])
            keep = (t >= zoom[0]) & (t <= zoom[1])
            offsets.append(max(float(np.max(np.abs(trace(r)[1][keep] - COMMAND))) for r in top))
            ok_below = [w for w in below if is_ok(seeded.get((shape, w, seed)))]
            d = {w: max_difference(seeded[(shape, w, seed)], top[0], zoom) for w in ok_below}
            for w in ok_below:
                by_freq.setdefault(w, []).append(d[w])
            # starts to vary below 8 Hz: the first actuator tried below 8 Hz moves the response (from the 8 Hz
            # one) more than the 8-20 Hz actuators move it among themselves
            first = max(below)
            varies += first in d and d[first] > diffs[-1]
            lost += len(ok_below) < len(below)
            lowest.append(min(ok_below + [50.27]) / (2 * math.pi))
        n = len(diffs)
        close_v.append((shape, count_verdict(sum(d < 0.02 for d in diffs), n)))
        close_t.append([shape, ci(diffs, 2), f"{sum(d < 0.02 for d in diffs)} of {n}", verdict_cell(close_v[-1][1])])
        inside_v.append((shape, count_verdict(sum(o < 0.02 for o in offsets), n)))
        inside_t.append([shape, ci(offsets, 2), f"{sum(o < 0.02 for o in offsets)} of {n}", verdict_cell(inside_v[-1][1])])
        parts = [stable_verdict(diverged_top), count_verdict(varies, n), count_verdict(lost, n)]
        limit_v.append((shape, all_hold(parts)))
        limit_t.append([shape, f"{diverged_top} of {len(seeds)}", f"{min(lowest):.0f}-{max(lowest):.0f}" if lowest else "–",
                        ", ".join(f"{np.mean(by_freq[w]):.3f}" if by_freq.get(w) else "diverged"
                                  for w in sorted(below, reverse=True)[:4]),
                        parts[0], f"{parts[1]} ({varies} of {n})", f"{parts[2]} ({lost} of {n})",
                        verdict_cell(limit_v[-1][1])])
    sections.append(Section(
        "4.9", "Unmodelled actuator dynamics", ["configs/sweeps/actuator.yaml", "configs/sweeps/readings_actuator.yaml"],
        ["fig_4_9.png", "fig_4_9_sweep.png"],
        [["RMS error (deg) or divergence, seed 1"] + table[0][1:]] + table[1:],
        [Claim("FS-MRAC responses with 8, 10, 15 and 20 Hz actuators are really close to each other (\"even in the "
               "small scale\", 15-25 s and 4.98-5.02 deg).", overall(close_v, "gust shape"),
               f"Criterion: over 15-25 s the 8, 10 and 15 Hz roll angles stay within 0.02 deg (half the zoom's height) "
               f"of the 20 Hz one, in >= 90 % of {len(seeds)} seeds (FS-MRAC sigma).", key="4.9a", table=close_t),
         Claim("The zoom (15-25 s, 4.98-5.02 deg) shows the FS-MRAC responses: the roll angle stays within 0.02 deg "
               "of the 5 deg command.", overall(inside_v, "gust shape"),
               "Criterion: max |roll angle - 5 deg| over 15-25 s below 0.02 deg at 8-20 Hz, in >= 90 % of the seeds. "
               "This is what the thesis's zoom window implies about its tracking; it is a claim about the gust as "
               "much as about the controller.", key="4.9z", table=inside_t),
         Claim("Stable down to 8 Hz; below, the response varies and then stability is lost.", overall(limit_v, "gust shape"),
               "Three parts, each needed: stable = no seed diverges at 8-20 Hz; starts to vary = at the first "
               "actuator tried below 8 Hz (6 Hz) the roll angle moves from the 8 Hz response, over 15-25 s, by more "
               "than the 8-20 Hz responses differ among themselves; lost = some actuator below 8 Hz diverges; the "
               "last two counted seed by seed (>= 90 % holds). The difference to the 8 Hz response grows smoothly "
               "as the actuator slows (table: means over seeds), nothing changes at 8 Hz. "
               f"Tried below 8 Hz: {', '.join(f'{w / (2 * math.pi):.0f}' for w in below)} Hz. Seed 1 (table above): "
               "(4.29) as written diverges at every frequency tried, MRAC below 5 Hz, the MFC at none.", key="4.9b",
               table=limit_t,
               changed="checked part by part: stable at 8-20 Hz and lost at 2 Hz hold, but the response does not "
                       "start to vary below 8 Hz: at 6 Hz it is closer to the 8 Hz response than the 8-20 Hz ones "
                       "are to each other, and the loop stays stable down to 3 Hz")]))
    return sections


def sample_time(jobs: Jobs) -> list[Section]:
    """Figure 4.10: the sample time."""
    sections = []
    spec, outcome = jobs.sweep("sample_time.yaml", ["sample_time=1e-4,1e-3,1e-2"] if jobs.quick else None)
    by = {(float(r["point"]["sample_time"]), r["labels"]["controller"]): r for r in outcome.rows}
    thesis = [1e-4, 1e-3, 1e-2]
    runs = [(f"FS-MRAC, dt = {dt:g} s", read_result(Path(by[(dt, SIGMA)]["file"]))) for dt in thesis]
    overlay(runs, jobs.img("fig_4_10.png"), "FS-MRAC (sigma), sample times 1e-4, 1e-3, 1e-2 s, seed 1")
    table = [["sample time (s)", "FS-MRAC sigma", "MRAC", "MFC"]]
    for dt in sorted({k[0] for k in by}):
        table.append([f"{dt:g}"] + [(f"{by[(dt, c_)]['rms_error_deg']:.3f}" if by[(dt, c_)]["status"] == "ok"
                                      else f"diverged {by[(dt, c_)]['diverged_at']:.3f} s")
                                     for c_ in (SIGMA, "mrac", "mfc")])
    mfc_limit = min(dt for dt in sorted({k[0] for k in by}) if by[(dt, "mfc")]["status"] != "ok")

    seeded = keyed(jobs.seeded("readings_sample_time.yaml", SINGLE_SEEDS), "noise", "disturbance.shape", "sample_time")
    seeds = sorted({k[-1] for k in seeded})
    claim = [["noise reading", "gust shape", "RMS 1e-4 s (deg)", "RMS 1e-3 s", "RMS 1e-2 s",
              "max difference 1e-4 vs 1e-2 s (deg)", "seeds < 0.1 deg", "stable", "on each other", "verdict"]]
    verdicts = []
    for noise in ("per_sample", "density", "fixed_rate", "off"):
        for shape in SHAPES:
            cells = {dt: [seeded.get((noise, shape, dt, s)) for s in seeds] for dt in thesis}
            diverged = sum(not is_ok(r) for v in cells.values() for r in v)
            diffs = [max_difference(a, c) for a, c in zip(cells[1e-4], cells[1e-2]) if is_ok(a) and is_ok(c)]
            parts = [stable_verdict(diverged), count_verdict(sum(d < 0.1 for d in diffs), len(seeds))]
            name = (noise if noise != "off" else f"{DIAGNOSTIC} noise off", shape)
            verdicts.append((name, all_hold(parts)))
            claim.append([name[0], shape, *[ci([r["rms_error_deg"] for r in cells[dt] if is_ok(r)]) for dt in thesis],
                          ci(diffs, 2), f"{sum(d < 0.1 for d in diffs)} of {len(seeds)}", *parts,
                          verdict_cell(verdicts[-1][1])])
    sections.append(Section(
        "4.10", "Sample time", ["configs/sweeps/sample_time.yaml", "configs/sweeps/readings_sample_time.yaml"],
        ["fig_4_10.png"], [["RMS error (deg) or divergence, seed 1"] + table[0][1:]] + table[1:],
        [Claim("FS-MRAC responses at 1e-4 and 1e-2 s are almost on each other (\"can not be selected by inspecting "
               "the Figure\").", overall(verdicts, "noise reading / gust shape"),
               "Criterion: no seed diverges at 1e-4, 1e-3, 1e-2 s, and the 1e-4 and 1e-2 s roll angles differ by less "
               "than 0.1 deg (1 % of the figure's +-6 deg range, about a line width) in >= 90 % of "
               f"{len(seeds)} seeds. The noise readings differ only off 1e-4 s: per_sample keeps the variance 1e-4 "
               "per sample (its spectral density grows 100x at 1e-2 s), density keeps the density (variance 1e-6 at "
               "1e-2 s), fixed_rate reads one noise signal drawn every 1e-4 s (the same signal at every sample time, "
               "but read every 1e-2 s its variance per sample is still 1e-4). The noise-off rows are a diagnostic, not a reading. "
               f"Seed 1 (table above): FS-MRAC stays stable, unlike the MFC (diverges from {mfc_limit:g} s: analysis "
               "gives 8.2e-4 s as its limit).", key="4.10", table=claim,
               changed="evaluated under the three noise readings: with per_sample and fixed_rate (both keep the "
                       "variance per sample at 1e-2 s) the traces are clearly apart; with a fixed noise density they "
                       "sit at the 0.1 deg criterion; with the noise off they coincide. The gap comes from how the "
                       "noise scales with the sample time, which the thesis does not say")]))
    return sections


def rejection(jobs: Jobs) -> list[Section]:
    """Figure 4.11: empirical disturbance rejection against the MFC's analytic magnitude."""
    sections = []
    scenario = jobs.scenario("challenge.yaml")
    frequencies = FREQUENCIES[::4] if jobs.quick else FREQUENCIES
    amplitudes = (100.0, 0.01) if jobs.quick else AMPLITUDES
    jobs.log(f"rejection study: {len(frequencies) * len(amplitudes)} runs")
    rows = run_rejection(scenario, jobs.data / "rejection", workers=jobs.workers, frequencies=frequencies,
                         amplitudes=amplitudes)
    write_table(rows, jobs.data / "rejection" / "rejection.csv")
    plot_rejection(rows, scenario, jobs.img("fig_4_11.png"), "FS-MRAC (sigma) against the MFC's analytic magnitude")
    table = [["omega (rad/s)", *[f"A = {a:g} (dB)" for a in amplitudes], "MFC analytic (dB)", "FS-MRAC - MFC (dB)"]]
    for w in frequencies:
        cells = {r["amplitude"]: r for r in rows if r["omega"] == w}
        table.append([f"{w:.3g}", *[number(cells[a]["ratio_db"], 4) for a in amplitudes], number(cells[amplitudes[0]]["mfc_analytic_db"], 4),
                      number(cells[amplitudes[0]]["difference_db"], 3)])
    spread = max(max(r["ratio_db"] for r in rows if r["omega"] == w) - min(r["ratio_db"] for r in rows if r["omega"] == w)
                 for w in frequencies)
    first = [r for r in rows if r["amplitude"] == amplitudes[0]]
    bands, current = [], []
    for r in first:  # contiguous runs of frequencies where FS-MRAC is below the MFC
        if r["difference_db"] < 0:
            current.append(r["omega"])
        elif current:
            bands.append(current)
            current = []
    if current:
        bands.append(current)
    band_text = ", ".join(f"{b[0]:.2g}-{b[-1]:.2g} rad/s" if len(b) > 1 else f"{b[0]:.2g} rad/s" for b in bands)
    best = min((r for r in rows if r["amplitude"] == amplitudes[0]), key=lambda r: r["difference_db"])
    worst = max((r for r in rows if r["amplitude"] == amplitudes[0]), key=lambda r: r["difference_db"])
    sections.append(Section(
        "4.11", "Empirical disturbance rejection", ["configs/challenge.yaml via fsmrac rejection"], ["fig_4_11.png"], table,
        [Claim("The ratio points for the different amplitudes lie on each other (the controller behaves linearly).", HOLDS,
               f"largest spread across amplitudes {spread:.1e} dB. With wing rock off this is exact, not empirical: the "
               "FS-MRAC loop is linear time-varying (beta depends on t only). No open reading applies (no gust, no "
               "noise; the as-printed law diverges).", key="4.11a"),
         Claim("FS-MRAC rejects disturbances better than the MFC over part of the range.", HOLDS,
               f"better (of the frequencies tried) at {band_text}, by up to {-best['difference_db']:.1f} dB at "
               f"{best['omega']:.2g} rad/s; worse elsewhere, by up to {worst['difference_db']:.0f} dB at "
               f"{worst['omega']:.2g} rad/s, where the MFC's integral action wins.", key="4.11b")]))
    return sections


def gusts(jobs: Jobs, shared: Shared) -> list[Section]:
    """Figures 4.12, 4.13: the gust variants ex1-ex3."""
    sections = []
    spec, outcome = jobs.sweep("gusts.yaml")
    by = {(float(r["point"]["disturbance.corner"]), r["labels"]["controller"]): r for r in outcome.rows}
    runs = [(f"ex{i + 1}: corner {c:g} rad/s", read_result(Path(by[(c, SIGMA)]["file"]))) for i, c in enumerate((1.0, 3.0, 10.0))]
    signal_plot(runs, "gust", jobs.img("fig_4_12.png"), "gust variants ex1-ex3 (low-pass, peak 15 deg), seed 1",
                "gust δ_ex, equivalent aileron (deg)")
    overlay([(f"FS-MRAC, {label}", run) for label, run in runs], jobs.img("fig_4_13.png"),
            "FS-MRAC (sigma) under ex1-ex3, seed 1")
    table = [["gust corner (rad/s)", "FS-MRAC sigma", "MRAC", "MFC"]]
    for c in (1.0, 3.0, 10.0):
        table.append([f"{c:g}"] + [(f"{by[(c, k)]['rms_error_deg']:.3f}" if by[(c, k)]["status"] == "ok"
                                     else f"diverged {by[(c, k)]['diverged_at']:.2f} s") for k in (SIGMA, "mrac", "mfc")])
    study = keyed(shared.study, "disturbance.shape", "disturbance.corner", "controller")
    seeds = sorted({k[-1] for k in study})
    ex = (1.0, 3.0, 10.0)
    unstable_t = [["gust shape", "MFC / MRAC diverged, ex1", "ex2", "ex3", "none under ex1", "both under ex2",
                   "both under ex3", "verdict"]]
    smooth_t = [["gust shape", "FS-MRAC RMS ex1 (deg)", "ex2", "ex3", "diverged", "ex2 / ex1", "ex3 / ex1", "stable",
                 "ex2 <= ex1", "ex3 <= ex1", "verdict"]]
    unstable_v, smooth_v = [], []
    for shape in SHAPES:
        lost = {(c, k): sum(not is_ok(study.get((shape, c, k, s))) for s in seeds) for c in ex for k in ("mfc", "mrac")}
        parts = [stable_verdict(lost[(1.0, "mfc")] + lost[(1.0, "mrac")]),
                 *[all_hold([count_verdict(lost[(c, "mfc")], len(seeds)), count_verdict(lost[(c, "mrac")], len(seeds))])
                   for c in ex[1:]]]
        unstable_v.append((shape, all_hold(parts)))
        unstable_t.append([shape, *[f"{lost[(c, 'mfc')]} / {lost[(c, 'mrac')]} of {len(seeds)}" for c in ex], *parts,
                           verdict_cell(unstable_v[-1][1])])
        rms = {c: {s: study[(shape, c, SIGMA, s)]["rms_error_deg"] for s in seeds if is_ok(study.get((shape, c, SIGMA, s)))}
               for c in ex}
        diverged = sum(len(seeds) - len(v) for v in rms.values())
        ratios = {c: [rms[c][s] / rms[1.0][s] for s in rms[c] if s in rms[1.0]] for c in ex[1:]}
        parts = [stable_verdict(diverged), *[interval_verdict(ratios[c], 1.0) for c in ex[1:]]]
        smooth_v.append((shape, all_hold(parts)))
        smooth_t.append([shape, *[ci(list(rms[c].values())) for c in ex], str(diverged), ci(ratios[3.0], 2),
                         ci(ratios[10.0], 2), *parts, verdict_cell(smooth_v[-1][1])])
    sections.append(Section(
        "4.12, 4.13", "Gust variants ex1-ex3", ["configs/sweeps/gusts.yaml", "configs/sweeps/gust_spectrum.yaml"],
        ["fig_4_12.png", "fig_4_13.png"], [["RMS error (deg) or divergence, seed 1"] + table[0][1:]] + table[1:],
        [Claim("MFC and MRAC stay stable under ex1 (the challenging case) but become unstable under ex2 and ex3.",
               overall(unstable_v, "gust shape"),
               "ex1-ex3 are each gust shape centred at 1, 3 and 10 rad/s (the thesis's ex2/ex3 are not published; it "
               "says only that they have higher frequency content), same 15 deg peak. Parts: none of MFC and MRAC "
               f"diverges under ex1; under ex2 and ex3 each diverges in >= 90 % of {len(seeds)} seeds.", key="4.12a",
               table=unstable_t),
         Claim("FS-MRAC diminishes the effect of the harder gusts smoothly.", overall(smooth_v, "gust shape"),
               "Parts: FS-MRAC diverges in no seed under ex1-ex3; its RMS error under ex2 and under ex3 is no larger "
               f"than under ex1, same seed (95 % interval of the ratio below 1), {len(seeds)} seeds.", key="4.12b",
               table=smooth_t)]))
    return sections
