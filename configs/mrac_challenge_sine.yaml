# Figure 3.4: MRAC, challenging case, sine command.
extends: mrac_challenge_step.yaml
name: mrac_challenge_sine
command: {kind: sine, amplitude_deg: 5.0, frequency_hz: 0.02}
