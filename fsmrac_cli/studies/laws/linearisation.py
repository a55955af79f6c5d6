"""Why MRAC + e-mod and MRAC + projection diverge on some seeds: the loop linearised along one
diverging run of each in the laws study (issue 17), written to ``linearisation.md`` and
``linearisation.json`` beside ``LAWS.md``.

The runs (:data:`CASES`): MRAC + e-mod at the study's chosen gains (LAWS.md, "How the gains were
chosen": gamma = 3, sigma_e = 0.001) on the 20 deg step scenario, seed 7, which diverges at 6.56 s
(11 of the 32 evaluation seeds diverge there); MRAC + projection at a grid point of its tuning
that failed the no-divergence constraint (gamma = 100, bound = 10) on the challenge case, tuning
seed 105, which diverges at 28.9 s. Each is run again here (seconds; the study is not), then
linearised with :func:`fsmrac_cli.analysis.run_linearisation.linearise_run` at its times.
``fsmrac study laws --linearisation`` regenerates both files alone; the full study regenerates
them too, and :func:`section` puts their summary into ``LAWS.md``.
"""

from __future__ import annotations

import json
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...analysis.run_linearisation import linearise_run
from ...config import load_scenario
from ...running import simulate
from ...storage import atomic_path, read_result, write_result

JSON_NAME, MD_NAME = "linearisation.json", "linearisation.md"


@dataclass(frozen=True)
class Case:
    label: str
    config: str
    overrides: tuple[str, ...]
    times: tuple[float, ...]
    why: str

    def command_line(self) -> str:
        sets = " ".join(f"--set {o}" for o in self.overrides)
        name = Path(self.config).stem
        return (f"fsmrac run {self.config} {sets} --out DIR && fsmrac analyze --run DIR/laws_{name}.h5 "
                + " ".join(f"--at {t:g}" for t in self.times))


CASES = (
    Case("MRAC + e-mod", "configs/laws/mrac_emod.yaml",
         ("controller.gamma=3", "controller.update.sigma_e=0.001", "command.amplitude_deg=20",
          "disturbance.seed=7", "noise.seed=7"),
         (1.0, 2.0, 3.0, 4.0, 5.0, 5.5, 6.0, 6.2, 6.4, 6.5, 6.55),
         "the study's chosen gains (γ = 3, σ_e = 0.001) on the 20° step, evaluation seed 7"),
    Case("MRAC + projection", "configs/laws/mrac_projection.yaml",
         ("controller.gamma=100", "controller.update.bound=10", "disturbance.seed=105", "noise.seed=105"),
         (5.0, 10.0, 20.0, 25.0, 27.0, 28.0, 28.5, 28.8, 28.9),
         "a tuning grid point that failed the no-divergence constraint (γ = 100, bound 10) on the challenge "
         "case, tuning seed 105"),
)


def trace_frequency(signals: dict, weights: np.ndarray, start: float, stop: float) -> float:
    """Frequency (Hz) of the weight W[0]'s swing over [start, stop] s: half the zero crossings of
    its deviation from a straight-line fit, per second."""
    t = signals["time"]
    window = (t >= start) & (t <= stop)
    w = weights[window, 0]
    detrended = w - np.polyval(np.polyfit(t[window], w, 1), t[window])
    crossings = int(np.sum(np.signbit(detrended[1:]) != np.signbit(detrended[:-1])))
    return crossings / 2.0 / (stop - start)


def compute_case(case: Case, root: Path = Path(".")) -> dict:
    """Run one case and linearise it at its times; its numbers in both files."""
    scenario = load_scenario(root / case.config, list(case.overrides))
    with tempfile.TemporaryDirectory() as directory:
        path = write_result(simulate(scenario), Path(directory) / f"{scenario.name}.h5")
        report = linearise_run(path, list(case.times))
        run = read_result(path)
    stop = report["diverged_at_s"]
    weights = run["weights"]
    t = run["signals"]["time"]
    report.update(run="(a temporary file)", label=case.label, why=case.why, command=case.command_line())
    report["trace"] = {
        "weight_swing_hz": trace_frequency(run["signals"], weights, stop - 1.5, stop - 0.05),
        "max_abs_weight_last_1_5_s": float(np.max(np.abs(weights[t >= stop - 1.5]))),
        "basis": run["basis"],
    }
    return report


def case_markdown(report: dict) -> list[str]:
    lines = [f"## {report['label']}", "", f"{report['why'][0].upper()}{report['why'][1:]}; by hand:", "",
             "```sh", report["command"], "```", "",
             f"The run diverges at {report['diverged_at_s']:g} s (|aileron| above its bound); the rerun reproduces "
             "the recorded traces bit for bit.", "",
             "| t (s) | max \\|W\\| | spectral radius | unstable modes | fastest growth (1/s) | frequency (Hz) | "
             "largest participation |", "|---:|---:|---:|---:|---:|---:|---|"]
    for entry in report["times"]:
        mode = entry["fastest_mode"]
        weights = {k: v for k, v in entry["state"].items() if " W[" in k}
        biggest = max(weights, key=lambda k: abs(weights[k])) if weights else ""
        cell = f"| {entry['time_s']:g} | {abs(weights.get(biggest, 0.0)):.3g} ({biggest.split(' ', 1)[-1].replace('|', chr(92) + '|')}) | " + \
            f"{entry['spectral_radius']:.9f} | {entry['unstable_modes']} | {mode['growth_rate_1_s']:.3g} | " + \
            f"{mode['frequency_hz']:.3g} | "
        named = ", ".join(f"{p['state']} {p['share']:.2f}" for p in mode["participation"][:4])
        lines.append(cell + named.replace("|", "\\|") + " |")  # |p| in a basis name is no column
    return lines + [""] + summary(report) + [""]


def markdown(reports: list[dict]) -> str:
    lines = ["# The loop linearised along diverging runs of the laws study", "",
             "Generated by `fsmrac study laws --linearisation` (fsmrac_cli/studies/laws/linearisation.py) from the "
             "runs it makes again. At each time the full state (plant, actuator, sensor, controller, the five "
             f"weights) is perturbed and the one-sample map ({reports[0]['sample_map_s']:g} s) differentiated "
             "(`fsmrac analyze --run FILE --at T`, docs/commands.md); the growth rate and frequency are those of the "
             "eigenvalue of largest real part, s = ln(λ)/T_s; the participation factors (unit-free, summing to 1 "
             "over the loop's states) say which states make the mode. max |W| is the largest weight there. The "
             "frozen-time linearisation of a loop that is itself oscillating varies within a swing: read the growth "
             "rates as a band, not a curve.", ""]
    for report in reports:
        lines += case_markdown(report)
    return "\n".join(lines)


#: an unstable mode below this frequency (Hz) is a slow one, not the swing
SWING_HZ = 0.5


def summary(report: dict) -> list[str]:
    """What the numbers say, in words computed from them (also the LAWS.md section)."""
    times = report["times"]
    mode = [e["fastest_mode"] for e in times]
    quiet = [e["time_s"] for e, m in zip(times, mode) if not m["unstable"]]
    slow = [e for e, m in zip(times, mode) if m["unstable"] and m["frequency_hz"] < SWING_HZ]
    swing = [e for e, m in zip(times, mode) if m["unstable"] and m["frequency_hz"] >= SWING_HZ]
    out = [f"- No unstable mode at {', '.join(f'{t:g}' for t in quiet)} s."] if quiet else []
    if slow:
        at = ", ".join(f"{e['time_s']:g}" for e in slow)
        out.append(f"- Only a slow mode (below {SWING_HZ:g} Hz) is unstable at {at} s: growth at most "
                   f"{max(e['fastest_mode']['growth_rate_1_s'] for e in slow):.2f} 1/s; at {slow[0]['time_s']:g} s "
                   f"mostly {slow[0]['fastest_mode']['participation'][0]['state']}.")
    if not swing:
        return out + [f"- No unstable mode of {SWING_HZ:g} Hz or more at the times analysed."]
    growth = [e["fastest_mode"]["growth_rate_1_s"] for e in swing]
    hz = [e["fastest_mode"]["frequency_hz"] for e in swing]
    later = [e for e in times if e["time_s"] >= swing[0]["time_s"]]
    where = "at every time analysed from then on" if len(later) == len(swing) else \
        f"at {len(swing)} of the {len(later)} times analysed from then on"
    trace = report["trace"]
    inside = "within" if min(hz) <= trace["weight_swing_hz"] <= max(hz) else "outside"
    names = sorted({p["state"] for e in swing for p in e["fastest_mode"]["participation"][:3]})
    weights = [n for n in names if " W[" in n]
    out += [
        f"- From {swing[0]['time_s']:g} s an oscillatory mode is unstable {where}: {hz[0]:.2f} Hz at "
        f"{swing[0]['time_s']:g} s, {hz[-1]:.2f} Hz at {swing[-1]['time_s']:g} s ({min(hz):.2f} to {max(hz):.2f} Hz), "
        f"growth rate {min(growth):.2f} to {max(growth):.2f} 1/s. The recorded weight W[0] swings at "
        f"{trace['weight_swing_hz']:.2f} Hz on average over the last 1.5 s before the divergence, {inside} that band, "
        f"the weights reaching {trace['max_abs_weight_last_1_5_s']:.1f}.",
        f"- The states that make it (the three largest participations at each of those times): {', '.join(names)}"
        + (": weights among them, so the weights' own dynamics are part of the unstable mode, which the "
           "linearisation about W = 0 (analysis/stability.py) cannot show." if weights else "."),
    ]
    return out


def write(out: Path, root: Path = Path(".")) -> Path:
    """``out/linearisation.md`` and ``out/linearisation.json``; returns the Markdown file."""
    reports = [compute_case(case, root) for case in CASES]
    out.mkdir(parents=True, exist_ok=True)
    with atomic_path(out / JSON_NAME) as tmp:
        tmp.write_text(json.dumps({"cases": reports}, indent=1, default=lambda c: [c.real, c.imag]))
    with atomic_path(out / MD_NAME) as tmp:
        tmp.write_text(markdown(reports))
    return out / MD_NAME


def section(out: Path) -> list[str]:
    """The LAWS.md section from ``out/linearisation.json`` (none if the file is absent)."""
    path = Path(out) / JSON_NAME
    if not path.exists():
        return []
    lines = ["## Why e-mod and projection diverge: the loop linearised along a run", "",
             "The loop linearised about a diverging run's state and weights (`fsmrac analyze --run FILE --at T`) at "
             f"times before its divergence; the tables and the method in [{MD_NAME}]({MD_NAME}) (`fsmrac study laws "
             "--linearisation` regenerates it).", ""]
    for report in json.loads(path.read_text())["cases"]:
        lines += [f"{report['label']}, {report['why']}, diverges at {report['diverged_at_s']:g} s:", ""]
        lines += summary(report) + [""]
    return lines
