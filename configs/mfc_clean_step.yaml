# Figure 2.11: MFC, step command, no wing rock, no gust, no noise.
extends: base.yaml
name: mfc_clean_step
plant: {preset: none}       # no wing rock (the same as wing_rock: none)
disturbance: {kind: none}
noise: {kind: none}
