# Figure 3.2: MRAC (wing-rock state basis, Gamma = 10 I5), challenging case, step command.
extends: base.yaml
name: mrac_challenge_step
controller: {kind: mrac, gamma: 10.0, R: [1000, 0.01]}
