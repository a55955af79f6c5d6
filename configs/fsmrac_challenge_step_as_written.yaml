# Figure 4.5 with the update law exactly as printed, (4.29): W' = Gamma (beta e'PB - sigma W).
# Expected to diverge with the 50 rad/s actuator; kept to show it.
extends: base.yaml
name: fsmrac_challenge_step_as_written
controller: {kind: fsmrac, N: 10, T: 200.0, gamma: 0.2, sigma: 100.0, leakage: gamma_sigma, R: [1000, 0.01]}
