"""Chapter 3 of the thesis, MRAC with the wing-rock state basis (Figures 3.2-3.4): it fails to follow the
command under the gust, and tracks better without it."""

from __future__ import annotations

import math

from .figures import overlay
from .jobs import Jobs, Shared, is_ok, keyed, wing_rock
from .verdicts import (COMMAND, Claim, Section, all_hold, ci, count_verdict, interval_verdict, metrics_table, overall,
                       verdict_cell)


def mrac(jobs: Jobs, shared: Shared) -> list[Section]:
    """Figures 3.2, 3.3, 3.4."""
    rows, runs = shared.rows, shared.runs
    sections = []
    names = ["mrac_challenge_step", "mrac_challenge_sine", "mrac_wingrock_noise_step", "mrac_wingrock_step"]
    overlay([("MRAC", runs["mrac_challenge_step"])], jobs.img("fig_3_2.png"), "MRAC, challenging case, step")
    overlay([("MRAC", runs["mrac_wingrock_noise_step"]), ("MRAC, noise off", runs["mrac_wingrock_step"])],
            jobs.img("fig_3_3.png"), "MRAC, wing rock + noise (no gust), step")
    overlay([("MRAC", runs["mrac_challenge_sine"])], jobs.img("fig_3_4.png"), "MRAC, challenging case, sine")
    w = runs["mrac_wingrock_noise_step"]["weights"]
    drift = float(w[-1, 1])
    mfc = rows["mfc_challenge_step"]["rms_error_deg"]
    challenge, wr = rows["mrac_challenge_step"]["rms_error_deg"], rows["mrac_wingrock_noise_step"]["rms_error_deg"]
    by, quiet = keyed(shared.challenge, "disturbance.shape", "command", "controller"), keyed(shared.no_gust, "wing_rock", "controller")

    def ratios(shape, command, a, b):
        return [by[(shape, command, a, s)]["rms_error_deg"] / by[(shape, command, b, s)]["rms_error_deg"]
                for s in shared.seeds if is_ok(by.get((shape, command, a, s))) and is_ok(by.get((shape, command, b, s)))]

    fails = [["gust shape", "MRAC RMS step (deg)", "MRAC RMS sine (deg)", "seeds >= 2 deg (step, sine)",
              "MRAC diverged", "MRAC / MFC RMS, step (information)", "fails (step)", "fails (sine)", "verdict"]]
    fail_v = []
    for shape in shared.readings:
        cells = {c: [by.get((shape, c, "mrac", s)) for s in shared.seeds] for c in ("step", "sine")}
        # a diverged run fails to follow the command: it counts as an error above any bound
        rms = {c: [r["rms_error_deg"] if is_ok(r) else math.inf for r in v] for c, v in cells.items()}
        diverged = sum(not is_ok(r) for v in cells.values() for r in v)
        parts = [interval_verdict(rms[c], 0.4 * COMMAND, below=False) if all(map(math.isfinite, rms[c]))
                 else count_verdict(sum(x >= 0.4 * COMMAND for x in rms[c]), len(rms[c])) for c in ("step", "sine")]
        fail_v.append((shape, all_hold(parts)))
        fails.append([shape, ci([x for x in rms["step"] if math.isfinite(x)]), ci([x for x in rms["sine"] if math.isfinite(x)]),
                      f"{sum(x >= 2 for x in rms['step'])}, {sum(x >= 2 for x in rms['sine'])} of {len(shared.seeds)}",
                      str(diverged), ci(ratios(shape, "step", "mrac", "mfc"), 2), *parts, verdict_cell(fail_v[-1][1])])
    better = [["gust shape", "MRAC RMS with gust (deg)", "without gust (deg)", "without / with", "seeds <= 0.7",
               "verdict"]]
    better_v = []
    for shape in shared.readings:
        pairs = [(by[(shape, "step", "mrac", s)]["rms_error_deg"], quiet[(wing_rock(shape), "mrac", s)]["rms_error_deg"])
                 for s in shared.seeds if is_ok(by.get((shape, "step", "mrac", s))) and is_ok(quiet.get((wing_rock(shape), "mrac", s)))]
        r = [b / a for a, b in pairs]
        better_v.append((shape, interval_verdict(r, 0.7, below=True)))
        better.append([shape, ci([a for a, _ in pairs]), ci([b for _, b in pairs]), ci(r, 2),
                       f"{sum(x <= 0.7 for x in r)} of {len(r)}", verdict_cell(better_v[-1][1])])
    sections.append(Section(
        "3.2, 3.3, 3.4", "MRAC with the wing-rock state basis",
        ["configs/mrac_challenge_step.yaml", "configs/mrac_challenge_sine.yaml", "configs/mrac_wingrock_noise_step.yaml",
         "configs/mrac_wingrock_noise_step.yaml --set noise='{kind: none}'", "configs/sweeps/readings_challenge.yaml",
         "configs/sweeps/readings_no_gust.yaml"],
        ["fig_3_2.png", "fig_3_3.png", "fig_3_4.png"], metrics_table(rows, names),
        [Claim("MRAC fails to follow the command under the challenging disturbance (step and sine).",
               overall(fail_v, shared.axis),
               f"seed 1: RMS error {challenge:.2f} deg (step), {rows['mrac_challenge_sine']['rms_error_deg']:.2f} deg "
               f"(sine), {challenge / mfc:.1f}x the MFC's. Criterion, per command: MRAC's RMS error is at least 2 deg, "
               "40 % of the 5 deg command (95 % interval above): an error of the order of the command, where the "
               "MFC's, which the thesis calls degraded but following, is 1.0-1.5 deg. The claim is about following "
               f"the command, so the ratio to the MFC's error is shown for information only. {len(shared.seeds)} seeds.",
               key="3.2", table=fails),
         Claim("Without the gust (wing rock + noise) MRAC's tracking improves fairly.", overall(better_v, shared.axis),
               f"seed 1: {wr:.2f} deg RMS against {challenge:.2f} deg with the gust. Criterion: without the gust the "
               "RMS error is at most 0.7x that with it, same seed (95 % interval below 0.7). The cause is the sensor "
               f"noise: without leakage the roll-rate weight drifts at Gamma P11 var(n) = 10 x 884 x 1e-4 = 0.88 per s "
               f"(it ends at {drift:.1f}); with the noise off the error is "
               f"{rows['mrac_wingrock_step']['rms_error_deg']:.2f} deg. (All three noise readings draw the same "
               "values at the thesis's 1e-4 s, so the noise reading cannot change this verdict.)",
               key="3.3", table=better,
               changed="now over 32 seeds under each gust reading: with a narrower-band gust the gust's share "
                       "of MRAC's error changes")]))
    return sections
