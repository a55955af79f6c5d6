# Single-hidden-layer neural-network MRAC, both layers adapted with e-modification
# (Lewis, Yesildirek & Liu 1996; Calise & Rysdyk 1998). Untuned: gamma = 0.01 (0.03 diverges
# near 6.8 s on this case: the bias and nine near-constant features act like a strong bias term),
# 8 sigmoid units on [1, phi, p], gamma_v = 0.1, kappa = 0.1 on |s|.
# This file on the challenge, step: ok, RMS error 1.695 deg, RMS aileron 37.7 deg.
extends: ../base.yaml
name: laws_neural_emod
controller:
  kind: adaptive
  gamma: 0.01
  basis: [{kind: neural, hidden: 8, inputs: [phi, p], gamma_v: 0.1, v_modification: e_modification,
           kappa: 0.1, on: s}]
  update: {kind: e_modification, sigma_e: 1.0, on: s}
