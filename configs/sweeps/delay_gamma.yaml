# Time-delay margin of MRAC and FS-MRAC against the learning rate Gamma = gamma I on the
# challenging case (LITERATURE.md section 3: MRAC's delay margin shrinks as Gamma grows).
# A margins sweep, not a run sweep:
#   fsmrac margins configs/sweeps/delay_gamma.yaml --only delay_measurement
# (margins.json and delay_measurement.png in results/sweeps/delay_gamma). The controller
# axis comes first: a kind change replaces the section, and the gain is set after it.
base: ../challenge.yaml
grid:
  controller:
    - {kind: mrac}
    - {kind: fsmrac, leakage: sigma}
  controller.gamma: [0.01, 0.03, 0.1, 0.3, 1.0, 3.0, 10.0, 30.0]
set: {output.decimate: 100}
