# MRAC (state basis (3.11)) with the projection operator (Chowdhary's projop form, epsilon 0.1).
# gamma and bound: `fsmrac study laws --tune` (results/laws/LAWS.md, "How the gains were chosen").
extends: ../base.yaml
name: laws_mrac_projection
controller:
  kind: adaptive
  basis: [state]
  gamma: 30.0
  update: {kind: projection, bound: 10.0, epsilon: 0.1, form: chowdhary}
