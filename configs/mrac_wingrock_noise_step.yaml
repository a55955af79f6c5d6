# Figure 3.3: MRAC, wing rock + noise (no gust), step command.
extends: mrac_challenge_step.yaml
name: mrac_wingrock_noise_step
disturbance: {kind: none}
