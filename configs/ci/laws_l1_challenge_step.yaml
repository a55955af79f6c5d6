# CI: L1 adaptive control on the challenging case, 10 s (configs/laws/l1.yaml).
extends: ../laws/l1.yaml
name: ci_laws_l1_challenge_step
duration: 10.0
output: {plots: false, decimate: 100}
expect:
  status: ok
  rms_error_deg: {max: 0.5}
