# CI: the zero-order-hold MFC is unstable at a 1 ms sample time (closed-loop pole near -2500 rad/s);
# the aileron passes simulation.max_aileron_deg (90 deg) at 0.0254 s (|roll angle| > 180 deg at 0.0642 s).
extends: ../mfc_challenge_step.yaml
name: ci_mfc_zoh_1ms_diverges
duration: 2.0
sample_time: 1.0e-3
output: {plots: false, decimate: 10}
expect:
  status: diverged
  diverged_at: {min: 0.025, max: 0.026}  # measured 0.0254 s
