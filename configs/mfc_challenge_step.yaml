# Figure 2.19: MFC, challenging case (wing rock + gust + noise), step command.
extends: base.yaml
name: mfc_challenge_step
