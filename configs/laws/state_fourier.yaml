# A combined basis: the wing-rock state terms (3.11) and the Fourier series (4.38), with the FS-MRAC
# update (sigma = 100, leakage sigma). gamma: `fsmrac study laws --tune` (results/laws/LAWS.md).
extends: ../base.yaml
name: laws_state_fourier
controller:
  kind: adaptive
  basis: [state, {kind: fourier, N: 10, T: 200.0}]
  gamma: 0.1
  update: {kind: sigma, sigma: 100.0, leakage: sigma}
