"""MFC disturbance (2.38) and noise (2.46) transfer functions: numbers and Bode plots."""

from __future__ import annotations

import numpy as np

from ..design.mfc import MfcDesign, design_mfc
from ..design.transfer import TransferFunction, disturbance_to_roll_angle, noise_to_roll_angle
from .registry import AnalysisContext, register_analysis


def slope_db_per_decade(tf: TransferFunction, low: float, high: float) -> float:
    magnitude = tf.magnitude_db([low, high])
    return float((magnitude[1] - magnitude[0]) / np.log10(high / low))


def describe(tf: TransferFunction, below: tuple[float, float], above: tuple[float, float]) -> dict:
    omega, peak = tf.peak()
    return {
        "numerator": tf.num.tolist(),
        "denominator": tf.den.tolist(),
        "peak_frequency_rad_s": omega,
        "peak_magnitude_db": peak,
        "low_frequency_db": float(tf.magnitude_db([1e-3])[0]),
        "slope_below_peak_db_per_decade": slope_db_per_decade(tf, *below),
        "slope_above_peak_db_per_decade": slope_db_per_decade(tf, *above),
    }


def mfc_design_for(scenario) -> MfcDesign:
    """The MFC of the scenario (its Qz if the controller is MFC, the thesis's otherwise)."""
    qz = getattr(scenario.controller, "Qz", (0.1, 100.0, 1.0, 1.0, 1000.0, 1.0))
    return design_mfc(scenario.actuator.omega, scenario.actuator.zeta, scenario.reference.omega,
                      scenario.reference.zeta, qz)


def mfc_frequency_analysis(scenario) -> dict:
    design = mfc_design_for(scenario)
    w, z = scenario.actuator.omega, scenario.actuator.zeta
    disturbance = disturbance_to_roll_angle(design, w, z)
    noise = noise_to_roll_angle(design, w, z)
    return {
        "disturbance_to_roll_angle": describe(disturbance, (1e-3, 1e-2), (30.0, 300.0)),
        "noise_to_roll_angle": describe(noise, (1e-3, 1e-2), (20.0, 200.0)),
        "_tf": {"disturbance": disturbance, "noise": noise},
    }


def bode_plot(tf: TransferFunction, path, title: str, peak: tuple[float, float]):
    """Magnitude (dB) and phase (deg) against frequency (rad/s), the peak marked and
    named in the legend (right of the axes, clear of the title and the data)."""
    from ..plotting import _pyplot, _save, legend_outside, plain_log_ticks

    plt = _pyplot()
    omega = np.logspace(-2, 3, 600)
    fig, (mag, phase) = plt.subplots(2, 1, figsize=(8, 5.2), layout="constrained", sharex=True,
                                     gridspec_kw={"height_ratios": [3, 2]})
    mag.semilogx(omega, tf.magnitude_db(omega), color="black", label="|H(jω)|")
    mag.plot([peak[0]], [peak[1]], "o", color="tab:red", label=f"peak {peak[1]:.2f} dB\nat {peak[0]:.3g} rad/s")
    mag.set_ylabel("magnitude (dB)")
    phase.semilogx(omega, tf.phase_deg(omega), color="black", label="∠H(jω)")
    phase.set_ylabel("phase (deg)")
    phase.set_xlabel("frequency ω (rad/s)")
    for ax in (mag, phase):
        ax.grid(alpha=0.3, which="both")
        ax.set_xlim(omega[0], omega[-1])
        plain_log_ticks(ax.xaxis)
        legend_outside(ax)
    fig.suptitle(title, fontsize=10)
    _save(fig, path)
    plt.close(fig)
    return path


def _sections(context: AnalysisContext) -> dict:
    mfc = mfc_frequency_analysis(context.scenario)
    d, n = mfc["disturbance_to_roll_angle"], mfc["noise_to_roll_angle"]
    directory = context.directory
    plots = [
        str(bode_plot(mfc["_tf"]["disturbance"], directory / "fig_2_5.png",
                      "disturbance to roll angle (2.38)", (d["peak_frequency_rad_s"], d["peak_magnitude_db"]))),
        str(bode_plot(mfc["_tf"]["noise"], directory / "fig_2_7.png",
                      "roll-rate noise to roll angle (2.46)", (n["peak_frequency_rad_s"], n["peak_magnitude_db"]))),
    ]
    return {"mfc_frequency": mfc, "plots": plots}


register_analysis("mfc_frequency", _sections, order=30, servo=True,
                  summary="MFC disturbance (2.38) and noise (2.46) transfer functions, Bode plots (Figures 2.5, 2.7)")
