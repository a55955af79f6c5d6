# Figure 4.7: FS-MRAC, challenging case, sine command 5 deg at 1/50 Hz.
extends: challenge.yaml
name: fsmrac_challenge_sine
command: {kind: sine, amplitude_deg: 5.0, frequency_hz: 0.02}
output: {dir: null}
