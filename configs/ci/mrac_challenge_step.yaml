# CI: MRAC on the challenging case, 10 s.
extends: ../mrac_challenge_step.yaml
name: ci_mrac_challenge_step
duration: 10.0
output: {plots: false, decimate: 100}
expect:
  status: ok
  rms_error_deg: {max: 0.496}            # measured 0.4953
  final_weight_norm: {max: 9.36}         # measured 9.353
