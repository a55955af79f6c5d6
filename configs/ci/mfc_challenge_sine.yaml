# CI: MFC on the challenging case, sine command, 10 s.
extends: ../mfc_challenge_sine.yaml
name: ci_mfc_challenge_sine
duration: 10.0
output: {plots: false, decimate: 100}
expect:
  status: ok
  rms_error_deg: {max: 0.773}            # measured 0.7726
  max_error_deg: {max: 1.766}            # measured 1.7654
