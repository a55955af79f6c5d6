# The thesis's MRAC (chapter 3, Gamma = 10 I5) on the challenging case: a baseline of the laws study.
extends: ../base.yaml
name: laws_mrac
controller: {kind: mrac, gamma: 10.0, R: [1000, 0.01]}
