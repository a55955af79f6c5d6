# The 2-D robustness map: actuator natural frequency (8, 10, 15, 20 Hz) x controller sample time,
# FS-MRAC (leakage sigma) and the MFC, challenging case. Diverged cells are marked on the map.
base: ../challenge.yaml
grid:
  actuator.omega: [50.27, 62.83, 94.25, 125.66]
  sample_time: [1.0e-4, 1.0e-3, 1.0e-2]
  controller:
    - {kind: fsmrac, leakage: sigma}
    - {kind: mfc}
set: {output.decimate: 100}
