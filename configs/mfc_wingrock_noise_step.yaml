# Figure 2.15: MFC, step command, wing rock + roll-rate noise.
extends: base.yaml
name: mfc_wingrock_noise_step
disturbance: {kind: none}
