# Composite MRAC (Slotine & Li; Lavretsky), instant form: W' = gamma beta s - gamma_c beta_f eps,
# eps = W' beta_f - y, filters 1/(tau s + 1) of the regressor and of Delta = p' - u.
# Untuned: gamma as mrac_emod, gamma_c = 10, tau = 0.01 s.
# This file on the challenge, step: ok, RMS error 3.2107 deg (plain MRAC 3.2109).
extends: ../base.yaml
name: laws_mrac_composite
controller:
  kind: adaptive
  basis: [state]
  gamma: 10.0
  update: {kind: composite, gamma_c: 10.0, tau: 0.01}
