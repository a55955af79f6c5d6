# Figure 2.20: MFC, challenging case, sine command.
extends: base.yaml
name: mfc_challenge_sine
command: {kind: sine, amplitude_deg: 5.0, frequency_hz: 0.02}
