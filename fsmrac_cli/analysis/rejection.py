"""Empirical disturbance rejection (section 4.5, Figure 4.11).

A sinusoidal disturbance ``A sin(w t)`` at 20 log-spaced frequencies in
[1e-2, 1e2] rad/s and amplitudes 100, 1 and 0.01; no command, no noise, no
wing rock. After the transient, the roll angle's amplitude at the known
frequency is fitted by least squares (sin, cos and offset) over whole periods
at the end of the run; the ratio to ``A`` is compared, in dB, with the MFC's
analytic magnitude (2.38).
"""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np

from ..config import merge, scenario_from_dict
from ..sweep.execute import execute
from .frequency import mfc_frequency_analysis

FREQUENCIES = tuple(float(w) for w in np.logspace(-2, 2, 20))
AMPLITUDES = (100.0, 1.0, 0.01)
SETTLE = 40.0  # s of transient before the first fitted period (slowest closed-loop mode ~ 3.5 s)


def plan(omega: float, plant_step: float) -> tuple[float, int, int]:
    """``(duration, cycles fitted, decimate)`` for one frequency."""
    period = 2 * math.pi / omega
    cycles = 2 if period > 100 else 3
    steps = math.ceil((SETTLE + period * (1 + cycles)) / plant_step)
    decimate = max(1, int(min(period / 50.0, 0.05) / plant_step))
    steps = math.ceil(steps / decimate) * decimate
    return steps * plant_step, cycles, decimate


def rejection_scenarios(scenario, frequencies=FREQUENCIES, amplitudes=AMPLITUDES) -> list[tuple[float, float, dict]]:
    base = scenario.to_dict()
    base.pop("expect", None)
    # no wing rock, the same control effectiveness: a preset is replaced by its L_delta alone
    effectiveness = scenario.plant.model()[2]
    out = []
    for omega in frequencies:
        duration, _, decimate = plan(omega, scenario.plant_step)
        for amplitude in amplitudes:
            data = merge(copy.deepcopy(base), {
                "duration": duration,
                "plant": {"wing_rock": "none", "preset": None, "control_effectiveness": effectiveness,
                          "initial_roll_rate_deg": 0.0, "initial_roll_angle_deg": 0.0},
                "output": {"decimate": decimate, "plots": False, "dir": None},
                "simulation": {"max_roll_angle_deg": 1.0e12, "max_roll_rate_deg_s": 1.0e12, "max_aileron_deg": 1.0e12},
            })
            # whole sections replaced: whatever the base had, only the sine acts
            data["disturbance"] = {"kind": "sine", "amplitude": amplitude, "omega": omega, "phase_deg": 0.0}
            data["command"] = {"kind": "constant", "value_deg": 0.0}
            data["noise"] = {"kind": "none"}
            out.append((omega, amplitude, scenario_from_dict(data, "rejection").to_dict()))
    return out


def fitted_amplitude(t: np.ndarray, y: np.ndarray, omega: float, cycles: int) -> float:
    """Least-squares amplitude of ``y`` at ``omega`` over the last ``cycles`` whole periods."""
    period = 2 * math.pi / omega
    window = t >= t[-1] - cycles * period - 1e-12
    basis = np.column_stack([np.sin(omega * t[window]), np.cos(omega * t[window]), np.ones(window.sum())])
    (a, b, _), *_ = np.linalg.lstsq(basis, y[window], rcond=None)
    return float(math.hypot(a, b))


def run_rejection(scenario, out: Path, workers=None, progress=None, frequencies=FREQUENCIES,
                  amplitudes=AMPLITUDES) -> list[dict]:
    """Run the study into ``out/runs`` and return one row per (frequency, amplitude)."""
    from ..storage import check_writable, read_signals

    check_writable(out / "runs")
    cases = rejection_scenarios(scenario, frequencies, amplitudes)
    jobs = []
    for omega, amplitude, data in cases:
        key = scenario_from_dict(data).identity()[:16]
        jobs.append((key, data, str(out / "runs" / f"{key}.h5")))
    rows_by_key = execute(jobs, "rejection", workers=workers, on_row=(lambda k, r: progress(k, r)) if progress else None)
    tf = mfc_frequency_analysis(scenario)["_tf"]["disturbance"]
    rows = []
    for (omega, amplitude, _), (key, _, path) in zip(cases, jobs):
        row = rows_by_key[key]
        _, cycles, _ = plan(omega, scenario.plant_step)
        amplitude_out = math.nan
        if row["status"] == "ok":
            traces = read_signals(path, ("time", "roll_angle"))
            amplitude_out = fitted_amplitude(traces["time"], traces["roll_angle"], omega, cycles)
        ratio_db = 20 * math.log10(amplitude_out / amplitude) if amplitude_out > 0 else math.nan
        analytic = float(tf.magnitude_db([omega])[0])
        rows.append({"omega": omega, "amplitude": amplitude, "status": row["status"],
                     "roll_angle_amplitude": amplitude_out, "ratio_db": ratio_db,
                     "mfc_analytic_db": analytic, "difference_db": ratio_db - analytic, "file": path})
    return rows


def write_table(rows: list[dict], path: Path) -> Path:
    import csv

    from ..storage import atomic_path

    names = ["omega", "amplitude", "status", "roll_angle_amplitude", "ratio_db", "mfc_analytic_db", "difference_db", "file"]
    with atomic_path(path) as tmp:
        with open(tmp, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=names)
            writer.writeheader()
            for row in rows:
                writer.writerow({k: (f"{v:.8g}" if isinstance(v, float) else v) for k, v in row.items() if k in names})
    return path


def plot_rejection(rows: list[dict], scenario, path: Path, title: str = "") -> Path:
    """Figure 4.11: ``20 log10(|phi| / A)`` — the roll angle's amplitude (rad) over
    the disturbance's (rad/s^2), in dB re 1 s^2 — against the disturbance
    frequency, one marker per amplitude, with the MFC's analytic magnitude (2.38)."""
    from ..plotting import _pyplot, _save, controller_color, legend_outside, plain_log_ticks
    from ..quantities import component_words

    plt = _pyplot()
    tf = mfc_frequency_analysis(scenario)["_tf"]["disturbance"]
    omega = np.logspace(-2, 2, 400)
    words = component_words(scenario.controller)
    fig, ax = plt.subplots(figsize=(9, 4.4), layout="constrained")
    ax.semilogx(omega, tf.magnitude_db(omega), color="black", label="MFC, analytic (2.38)")
    markers = {100.0: "x", 1.0: "*", 0.01: "o"}
    for amplitude in sorted({r["amplitude"] for r in rows}, reverse=True):
        pts = [r for r in rows if r["amplitude"] == amplitude and r["status"] == "ok"]
        ax.semilogx([r["omega"] for r in pts], [r["ratio_db"] for r in pts], markers.get(amplitude, "s"),
                    color=controller_color(words), mfc="none" if markers.get(amplitude) == "o" else None, ms=7,
                    label=f"{words}, A = {amplitude:g} rad/s²")
        failed = [r for r in rows if r["amplitude"] == amplitude and r["status"] != "ok"]
        if failed:
            ax.plot([r["omega"] for r in failed], [0.97] * len(failed), "x", color="crimson", ms=9, mew=2,
                    transform=ax.get_xaxis_transform(), label=f"A = {amplitude:g} rad/s²: diverged or failed")
    ax.set_xlabel("disturbance frequency ω (rad/s)")
    ax.set_ylabel("|φ| / A (dB re 1 s²)")
    ax.set_xlim(omega[0], omega[-1])
    plain_log_ticks(ax.xaxis)
    ax.set_title(title or "empirical disturbance rejection (Figure 4.11)", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    legend_outside(ax)
    _save(fig, path)
    plt.close(fig)
    return path
