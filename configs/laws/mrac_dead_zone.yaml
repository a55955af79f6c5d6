# MRAC (state basis (3.11)) with a dead zone on |s| = |e'PB|.
# gamma and threshold: `fsmrac study laws --tune` (results/laws/LAWS.md, "How the gains were chosen").
extends: ../base.yaml
name: laws_mrac_dead_zone
controller:
  kind: adaptive
  basis: [state]
  gamma: 3.0
  update: {kind: dead_zone, threshold: 10.0}
