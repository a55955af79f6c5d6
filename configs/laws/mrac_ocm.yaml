# MRAC (state basis (3.11)) with the optimal control modification (Nguyen 2012),
# W' = gamma beta (s + nu B'PA^-1B W' beta). Untuned: gamma as mrac_emod, nu = 1.
# This file on the challenge, step: ok, RMS error 3.2107 deg (plain MRAC 3.2109).
extends: ../base.yaml
name: laws_mrac_ocm
controller:
  kind: adaptive
  basis: [state]
  gamma: 10.0
  update: {kind: optimal_modification, nu: 1.0}
