"""Chapter 2 of the thesis, model-following control (MFC): the reference model (Figure 2.2), the disturbance
and noise transfer functions (2.5, 2.7), the MFC without the gust (2.11-2.17), the gust's readings (2.18) and
the MFC on the challenging case (2.19, 2.20)."""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import welch

from ..analysis.frequency import bode_plot, mfc_frequency_analysis
from ..plotting import DEG
from ..signals.disturbances import FilteredGustConfig, gust_table
from .figures import gust_readings as gust_readings_figure
from .figures import overlay, reference_step
from .jobs import SHAPES, WING_ROCK_MFC, Jobs, Shared, is_ok, keyed, wing_rock
from .verdicts import (COMMAND, FAILS, HOLDS, Claim, Section, all_hold, ci, interval_verdict, metrics_table, number,
                       overall, stable_verdict, verdict_cell)


def reference_and_mfc(jobs: Jobs, shared: Shared) -> list[Section]:
    """Figures 2.2 (reference model), 2.5 and 2.7 (transfer functions), 2.11-2.17 (the MFC without the gust)."""
    rows, runs = shared.rows, shared.runs
    sections = []
    scenario = jobs.scenario("mfc_challenge_step.yaml")
    step = reference_step(jobs.img("fig_2_2.png"), scenario)
    sections.append(Section(
        "2.2", "Reference model step response", ["configs/base.yaml (reference: omega 0.4, zeta 0.707)"], ["fig_2_2.png"],
        [["overshoot", "10-90 % rise time (s)", "2 % settling time (s)", "final value"],
         [f"{100 * step['overshoot']:.2f} %", number(step["rise_time"]), number(step["settling_time_2pc"]), number(step["final"], 6)]],
        [Claim("The reference model (Ackermann, omega_n = 0.4 rad/s, zeta_n = 0.707, actuator poles kept) gives the desired "
               "second-order step response.", HOLDS,
               f"overshoot {100 * step['overshoot']:.2f} % (4.3 % expected for zeta 0.707), final value "
               f"{step['final']:.4f}; the gains Kr = [0.5701, 0.16, 0.0159, 0.0002] match the thesis's [0.57 0.16 0 0].",
               key="2.2")]))

    analysis = mfc_frequency_analysis(scenario)
    d, n = analysis["disturbance_to_roll_angle"], analysis["noise_to_roll_angle"]
    bode_plot(analysis["_tf"]["disturbance"], jobs.img("fig_2_5.png"), "disturbance to roll angle (2.38)",
              (d["peak_frequency_rad_s"], d["peak_magnitude_db"]))
    bode_plot(analysis["_tf"]["noise"], jobs.img("fig_2_7.png"), "roll-rate noise to roll angle (2.46)",
              (n["peak_frequency_rad_s"], n["peak_magnitude_db"]))
    sections.append(Section(
        "2.5, 2.7", "MFC disturbance and noise transfer functions", ["configs/mfc_challenge_step.yaml"],
        ["fig_2_5.png", "fig_2_7.png"],
        [["transfer function", "peak (rad/s)", "peak (dB)", "low frequency (dB)", "slope below peak (dB/dec)", "slope above peak (dB/dec)"],
         ["disturbance (2.39)", number(d["peak_frequency_rad_s"]), number(d["peak_magnitude_db"]), number(d["low_frequency_db"]),
          number(d["slope_below_peak_db_per_decade"]), number(d["slope_above_peak_db_per_decade"])],
         ["noise (2.47)", number(n["peak_frequency_rad_s"]), number(n["peak_magnitude_db"]), number(n["low_frequency_db"]),
          number(n["slope_below_peak_db_per_decade"]), number(n["slope_above_peak_db_per_decade"])]],
        [Claim("Disturbance rejection peaks at 2.1 rad/s with -9.7 dB.", HOLDS,
               f"computed peak {d['peak_magnitude_db']:.2f} dB at {d['peak_frequency_rad_s']:.2f} rad/s; coefficients of "
               "(2.39) agree to the 3 digits printed (1.655e4 printed as 1.66e4).", key="2.5a"),
         Claim("The disturbance magnitude has a slope of -20 dB/decade below the peak and -40 above.", FAILS,
               f"below the peak it rises at {d['slope_below_peak_db_per_decade']:+.1f} dB/decade (numerator ~ s), above it "
               f"falls at {d['slope_above_peak_db_per_decade']:.1f}: the sign of the first slope is wrong in the text.", key="2.5b"),
         Claim("Noise to roll angle peaks at 1.6 rad/s with 2.8 dB, about 1.5 dB at low frequency, -60 dB/decade above.",
               HOLDS, f"{n['peak_magnitude_db']:.2f} dB at {n['peak_frequency_rad_s']:.2f} rad/s, "
                      f"{n['low_frequency_db']:.2f} dB at 1e-3 rad/s, {n['slope_above_peak_db_per_decade']:.1f} dB/decade.",
               key="2.7")]))

    names = ["mfc_clean_step", "mfc_wingrock_step", "mfc_wingrock_noise_step", "mfc_wingrock_noise_sine"]
    for name, fig in zip(names, ["2_11", "2_13", "2_15", "2_17"]):
        overlay([("MFC", runs[name])], jobs.img(f"fig_{fig}.png"), name)
    worst = max(rows[n]["max_error_deg"] for n in names)
    table = [["wing-rock reading", "max error clean (deg)", "wing rock", "wing rock + noise", "sine",
              "perfect (clean < 0.05 deg)", "close (< 0.25 deg)", "verdict"]]
    verdicts = []
    for reading, suffix in (("cubic on p (as printed)", ""), ("cubic on phi", "_cubic_phi")):
        if suffix and not shared.phi:
            continue
        err = [rows[n + suffix]["max_error_deg"] if rows[n + suffix]["status"] == "ok" else math.inf for n in WING_ROCK_MFC]
        clean = rows["mfc_clean_step"]["max_error_deg"]
        parts = [HOLDS if clean < 0.01 * COMMAND else FAILS, HOLDS if max(err) < 0.05 * COMMAND else FAILS]
        verdicts.append((reading, all_hold(parts)))
        table.append([reading, number(clean), *[number(e) for e in err], *parts, verdict_cell(verdicts[-1][1])])
    sections.append(Section(
        "2.11, 2.13, 2.15, 2.17", "MFC without the gust: clean, wing rock, wing rock + noise (step), sine",
        [f"configs/{n}.yaml" for n in names], [f"fig_{f}.png" for f in ["2_11", "2_13", "2_15", "2_17"]],
        metrics_table(rows, names),
        [Claim("The MFC follows the reference model perfectly without disturbance and closely with wing rock and noise.",
               overall(verdicts, "wing-rock reading"),
               f"largest roll-angle error {worst:.3f} deg for a 5 deg command (clean: "
               f"{rows['mfc_clean_step']['max_error_deg']:.3f} deg, from the 1e-4 s zero-order hold). Parts: perfect "
               "= clean max error below 1 % of the command; close = max error with wing rock (and noise) below 5 %. "
               "Single runs (noise seed 2).", key="2.11", table=table)]))
    return sections


def gust_readings(jobs: Jobs, shared: Shared) -> tuple[list[Section], dict]:
    """Figure 2.18: the three gust readings next to the thesis's description; also the gust's RMS
    (rad) per (shape, seed), which Chapter 4 compares the FS-MRAC estimate with."""
    sections = []
    table = [["gust shape", "max / min, seed 1 (deg)", "spectrum peak (rad/s)", "power-per-decade peak (rad/s)",
              "zero-crossing frequency (rad/s)", "50 s periodogram peak in 0.5-2 rad/s", "RMS (deg)"]]
    gust_rms, panels = {}, []
    for shape in SHAPES:
        config = FilteredGustConfig(shape=shape)
        window = int(round(config.peak_window / config.grid)) + 1
        first = gust_table(config, config.peak_window)[:window] * DEG
        t = np.arange(window) * config.grid
        long = gust_table(config.model_copy(update={"seed": 1000}), 20000.0)
        freq, psd = welch(long, fs=1.0 / config.grid, nperseg=1 << 15)
        keep = 2 * np.pi * freq > 0.03  # the lowest Welch bins leak the segment mean
        w, psd = 2 * np.pi * freq[keep], psd[keep]
        crossings, in_band = [], 0
        for seed in shared.seeds:
            g = gust_table(config.model_copy(update={"seed": seed}), config.peak_window)[:window]
            crossings.append(math.pi * np.count_nonzero(np.diff(np.signbit(g))) / config.peak_window)
            power = np.abs(np.fft.rfft(g - g.mean()))[1:] ** 2
            peak = 2 * np.pi * np.fft.rfftfreq(window, config.grid)[1:][np.argmax(power)]
            in_band += 0.5 <= peak <= 2.0
            gust_rms[(shape, seed)] = float(np.sqrt(np.mean(g**2)))
        table.append([shape, f"{first.max():+.1f} / {first.min():+.1f}", number(w[np.argmax(psd)], 2),
                      number(w[np.argmax(w * psd)], 2), ci(crossings), f"{in_band} of {len(shared.seeds)} seeds",
                      ci([gust_rms[(shape, s)] * DEG for s in shared.seeds])])
        panels.append((shape, t, first, w, psd))
    gust_readings_figure(panels, jobs.img("fig_2_18.png"))
    sections.append(Section(
        "2.18", "The gust: three readings of \"filtering out high frequency content\"",
        ["disturbance: {kind: filtered_gust, shape: lowpass | resonant | bandpass, corner: 1.0}"], ["fig_2_18.png"],
        table, [], notes=(
            "The thesis: the gust \"is created by filtering out high frequency content and the peak frequencies of "
            "the data ... is around 1 rad/s\", chosen near the MFC's disturbance peak (2.1 rad/s) to make the case "
            "challenging, with \"peaks around +10 degrees and -15 degrees\". The signal is not published. Each "
            "reading is seeded white noise on a 0.01 s grid through its filter, scaled so that its largest "
            "absolute value over the first 50 s is 15 deg (one positive scale cannot set both signed peaks; "
            "an offset would add a constant gust the text does not mention). Zero-crossing frequency = "
            "pi x crossings per second (for a Gaussian process, sqrt(m2/m0) of its spectrum).\n\n"
            "**Which reading the shipped scenarios use, and why (not by which controller wins).** "
            "\"Filtering out high frequency content\" describes a low-pass and nothing that removes low "
            "frequencies, which speaks against the band-pass. \"Peak frequencies ... around 1 rad/s\" is met "
            "by both low-pass readings: the resonant one's power spectrum peaks at 1 rad/s; the plain low-pass's "
            "spectrum is flat below 1 rad/s, but its power per decade peaks at "
            f"{table[1][3]} rad/s and its swings cross zero at {table[1][4]} rad/s (exactly the corner, in "
            "theory), which is what one reads off a plotted time series like Figure 2.18. The words do not "
            "decide between the two; the plain low-pass is the simpler filter the words describe (a resonance "
            "is a design choice the text would have had to mention), and it is the reading the shipped traces "
            "already use, so changing it would change every shipped scenario's physics on an ambiguous "
            "argument. **The default stays `shape: lowpass`**; every verdict below that compares controllers "
            "under the gust is evaluated under all three shapes.")))
    return sections, gust_rms


def mfc_challenge(jobs: Jobs, shared: Shared) -> list[Section]:
    """Figures 2.19, 2.20: the MFC on the challenging case (wing rock + gust + noise)."""
    rows, runs = shared.rows, shared.runs
    sections = []
    names = ["mfc_challenge_step", "mfc_challenge_sine"]
    overlay([("MFC", runs["mfc_challenge_step"])], jobs.img("fig_2_19.png"), "MFC, challenging case, step")
    overlay([("MFC", runs["mfc_challenge_sine"])], jobs.img("fig_2_20.png"), "MFC, challenging case, sine")
    by, quiet = keyed(shared.challenge, "disturbance.shape", "command", "controller"), keyed(shared.no_gust, "wing_rock", "controller")
    table = [["gust shape", "diverged (step + sine)", "RMS error step (deg)", "RMS error sine (deg)",
              "with / without gust (step)", "seeds >= 5x", "stable", "degraded", "verdict"]]
    verdicts = []
    for shape in shared.readings:
        step = [by.get((shape, "step", "mfc", s)) for s in shared.seeds]
        sine = [by.get((shape, "sine", "mfc", s)) for s in shared.seeds]
        diverged = sum(not is_ok(r) for r in step + sine)
        ratio = [r["rms_error_deg"] / quiet[(wing_rock(shape), "mfc", s)]["rms_error_deg"] for s, r in zip(shared.seeds, step)
                 if is_ok(r) and is_ok(quiet.get((wing_rock(shape), "mfc", s)))]
        parts = [stable_verdict(diverged), interval_verdict(ratio, 5.0, below=False)]
        verdicts.append((shape, all_hold(parts)))
        table.append([shape, f"{diverged} of {2 * len(shared.seeds)}", ci([r["rms_error_deg"] for r in step if is_ok(r)]),
                      ci([r["rms_error_deg"] for r in sine if is_ok(r)]), ci(ratio, 2),
                      f"{sum(x >= 5 for x in ratio)} of {len(ratio)}", *parts, verdict_cell(verdicts[-1][1])])
    verdict = overall(verdicts, shared.axis)
    sections.append(Section(
        "2.19, 2.20", "MFC, challenging case (wing rock + gust + noise)", [f"configs/{n}.yaml" for n in names] +
        ["configs/sweeps/readings_challenge.yaml", "configs/sweeps/readings_no_gust.yaml"],
        ["fig_2_19.png", "fig_2_20.png"], metrics_table(rows, names),
        [Claim("The MFC stays stable but its tracking is visibly degraded by the gust.", verdict,
               f"seed 1: status ok; RMS error {rows['mfc_challenge_step']['rms_error_deg']:.2f} deg (step) and "
               f"{rows['mfc_challenge_sine']['rms_error_deg']:.2f} deg (sine) against "
               f"{rows['mfc_wingrock_noise_step']['rms_error_deg']:.3f} deg without the gust. Parts over "
               f"{len(shared.seeds)} seeds per gust reading: stable = no seed diverges (step and sine); degraded = the "
               "RMS error is at least 5x the same noise seed's without the gust (95 % interval above 5).",
               key="2.19", table=table)]))
    return sections
