# CI: (4.29) as printed (leak Gamma*sigma) diverges with the 50 rad/s actuator: the aileron passes
# simulation.max_aileron_deg (90 deg) at 0.452 s; |roll angle| would pass 180 deg at 1.278 s.
extends: ../fsmrac_challenge_step_as_written.yaml
name: ci_fsmrac_as_written_diverges
duration: 5.0
output: {plots: false, decimate: 100}
expect:
  status: diverged
  diverged_at: {min: 0.452, max: 0.453}  # measured 0.4522 s
