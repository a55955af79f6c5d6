# CI: concurrent learning on Chowdhary's wing-rock set-up (configs/laws/chowdhary_cl.yaml): the weights
# converge to the plant's, |W*| = 1.2499 (tests/test_laws.py checks |W - W*| < 5 % of |W*|).
extends: ../laws/chowdhary_cl.yaml
name: ci_laws_chowdhary_cl
output: {plots: false, decimate: 100}
expect:
  status: ok
  final_weight_norm: {min: 1.24, max: 1.26}
