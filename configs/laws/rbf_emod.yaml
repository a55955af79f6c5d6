# RBF-MRAC (Chowdhary's wingrock_rbf_simple form: Gaussian centres + bias, e-modification), with the
# centres on a 5 x 5 grid over the operating box |phi| <= 0.2 rad, |p| <= 0.1 rad/s, widths = spacing
# (the RBF table in LAWS.md: 4.5 % RMS fit error of the wing-rock term there).
# gamma and sigma_e: `fsmrac study laws --tune` (results/laws/LAWS.md, "How the gains were chosen").
extends: ../base.yaml
name: laws_rbf_emod
controller:
  kind: adaptive
  basis: [{kind: rbf, grid: {phi: [-0.2, 0.2, 5], p: [-0.1, 0.1, 5]}, width: [0.1, 0.05], bias: true}]
  gamma: 0.03
  update: {kind: e_modification, sigma_e: 1.0}
