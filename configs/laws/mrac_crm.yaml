# MRAC (state basis (3.11)) with a closed-loop reference model (Gibson, Annaswamy & Lavretsky
# 2013): x_c' = Ar x_c + Br r + l (x - x_c). Untuned: gamma as mrac_emod, l = 1 1/s.
# This file on the challenge, step: ok, RMS error 3.2507 deg against x_r (plain MRAC 3.2109).
extends: ../base.yaml
name: laws_mrac_crm
controller:
  kind: adaptive
  basis: [state]
  gamma: 10.0
  closed_loop_reference: {gain: 1.0}
