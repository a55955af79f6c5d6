# MRAC (state basis (3.11)) with concurrent learning (Chowdhary & Johnson): stack of 30, novelty 0.081,
# model error from the measured roll rate over 1 s windows (noise 0.01 rad/s / 1 s; the motion is slow).
# gamma and gamma_cl: `fsmrac study laws --tune` (results/laws/LAWS.md, "How the gains were chosen").
extends: ../base.yaml
name: laws_mrac_cl
controller:
  kind: adaptive
  basis: [state]
  gamma: 3.0
  update: {kind: concurrent_learning, gamma_cl: 10.0, max_size: 30, threshold: 0.081, window: 1.0}
