# Figure 4.5: FS-MRAC, challenging case, step command (leakage form: see challenge.yaml).
extends: challenge.yaml
name: fsmrac_challenge_step
output: {dir: null}
