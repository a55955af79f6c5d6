# GP-MRAC (Chowdhary, Kingravi, How & Vela, IEEE TNNLS 2015): the adaptive input is the posterior
# mean of a budgeted sparse online GP on (phi, p) (fsmrac_cli/controllers/gp.py). Budget 30 points,
# bandwidth 0.05 rad and rad/s (the operating box is |phi| <= 0.2 rad, |p| <= 0.1 rad/s), the
# controller sampling at 1 ms (the plant at 0.1 ms): the GP's target is the difference quotient of
# the measured roll rate, so its noise (s.d. 0.01 rad/s) enters as 0.01 sqrt(2) / (m dt); one data
# point per 20 ms window (noise s.d. of the target 0.7 rad/s^2 / L), noise variance 1 rad^2 set
# against it. Untuned; the laws study tunes the noise variance.
extends: ../base.yaml
name: laws_gp
sample_time: 1.0e-3
controller:
  kind: adaptive
  gamma: 0.0
  basis: [{kind: gp, budget: 30, bandwidth: 0.05, noise_variance: 0.1, tolerance: 1.0e-3, window: 0.02}]
