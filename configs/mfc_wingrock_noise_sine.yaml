# Figure 2.17: MFC, sine command, wing rock + roll-rate noise.
extends: mfc_wingrock_noise_step.yaml
name: mfc_wingrock_noise_sine
command: {kind: sine, amplitude_deg: 5.0, frequency_hz: 0.02}
