# Figure 4.9: actuator natural frequency (thesis: 8, 10, 15, 20 Hz, "stable down to 8 Hz"),
# and lower, to find where each controller breaks. omega in rad/s = 2 pi f.
base: ../challenge.yaml
grid:
  actuator.omega: [12.57, 18.85, 25.13, 31.42, 37.70, 50.27, 62.83, 94.25, 125.66]   # 2, 3, 4, 5, 6, 8, 10, 15, 20 Hz
  controller:
    - {kind: fsmrac, leakage: sigma}
    - {kind: fsmrac, leakage: gamma_sigma}
    - {kind: mrac}
    - {kind: mfc}
set: {output.decimate: 100}
