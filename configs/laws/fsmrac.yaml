# The thesis's FS-MRAC (chapter 4) on the challenging case, with the stable leakage form
# (W' = Gamma beta e'PB - sigma W, see configs/challenge.yaml): a baseline of the laws study.
extends: ../base.yaml
name: laws_fsmrac
controller: {kind: fsmrac, N: 10, T: 200.0, gamma: 0.2, sigma: 100.0, leakage: sigma, R: [1000, 0.01]}
