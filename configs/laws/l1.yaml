# L1 adaptive control (Cao & Hovakimyan): nominal -Kr x of the reference model (3.5), state predictor,
# piecewise-constant adaptation at the sample time, low-pass C(s) = wc / (s + wc).
# bandwidth: `fsmrac study laws --tune` (results/laws/LAWS.md, "How the gains were chosen").
extends: ../base.yaml
name: laws_l1
controller: {kind: l1, bandwidth: 20.0}
