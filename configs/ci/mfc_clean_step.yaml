# CI: MFC follows the reference model when nothing disturbs it (Figure 2.11), 20 s.
extends: ../mfc_clean_step.yaml
name: ci_mfc_clean_step
duration: 20.0
output: {plots: false, decimate: 100}
expect:
  status: ok
  rms_error_deg: {max: 0.00461}          # measured 0.004602
  max_error_deg: {max: 0.0210}           # measured 0.02097
