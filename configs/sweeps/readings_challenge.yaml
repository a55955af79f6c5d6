# The challenging case (Figures 2.19-2.20, 3.2-3.4, 4.5-4.8) under every gust-shape
# reading (SPEC §2) and both update-law readings of (4.29), step and sine command,
# 32 gust/noise seeds: the evidence of every verdict that compares controllers.
base: ../challenge.yaml
grid:
  disturbance.shape: [lowpass, resonant, bandpass]
  command:
    - {kind: step_sequence}
    - {kind: sine, amplitude_deg: 5.0, frequency_hz: 0.02}
  controller:
    - {kind: fsmrac, leakage: sigma}
    - {kind: fsmrac, leakage: gamma_sigma}
    - {kind: mrac}
    - {kind: mfc}
seeds: 0:32
set: {output.decimate: 100}
