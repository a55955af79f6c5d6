# CI: (4.29) as printed (leak Gamma*sigma) diverges with the 50 rad/s actuator, near 1.28 s.
extends: ../fsmrac_challenge_step_as_written.yaml
name: ci_fsmrac_as_written_diverges
duration: 5.0
output: {plots: false, decimate: 100}
expect:
  status: diverged
  diverged_at: {min: 1.278, max: 1.279}  # measured 1.2783 s
