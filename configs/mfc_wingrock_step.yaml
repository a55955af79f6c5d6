# Figure 2.13: MFC, step command, wing rock only.
extends: base.yaml
name: mfc_wingrock_step
disturbance: {kind: none}
noise: {kind: none}
