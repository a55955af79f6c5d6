# MRAC (state basis (3.11)) with e-modification, W' = Gamma (beta s - sigma_e |s| W) (Narendra & Annaswamy).
# gamma and sigma_e: `fsmrac study laws --tune` (results/laws/LAWS.md, "How the gains were chosen").
extends: ../base.yaml
name: laws_mrac_emod
controller:
  kind: adaptive
  basis: [state]
  gamma: 10.0
  update: {kind: e_modification, sigma_e: 0.01}
