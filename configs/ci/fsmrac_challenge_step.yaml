# CI: FS-MRAC (leakage sigma) on the challenging case, 10 s. Bounds: measured value, rounded up at 3 digits.
extends: ../challenge.yaml
name: ci_fsmrac_challenge_step
duration: 10.0
output: {dir: null, plots: false, decimate: 100}
expect:
  status: ok
  rms_error_deg: {max: 0.537}            # measured 0.5369
  max_error_deg: {max: 1.143}            # measured 1.1426
  rms_estimation_error: {max: 0.0162}    # measured 0.01617
