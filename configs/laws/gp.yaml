# GP-MRAC (Chowdhary, Kingravi, How & Vela, IEEE TNNLS 2015): the adaptive input is the posterior
# mean of a budgeted sparse online GP on (phi, p) (fsmrac_cli/controllers/gp.py). Budget 30 points,
# bandwidth 0.05 rad and rad/s (the operating box is |phi| <= 0.2 rad, |p| <= 0.1 rad/s), the
# controller sampling at 1 ms (the plant at 0.1 ms): the GP's target is the difference quotient of
# the measured roll rate, so its noise (s.d. 0.01 rad/s) enters as 0.01 sqrt(2) / (m dt); one data
# point per 20 ms window (noise s.d. of the target 0.7 rad/s^2 / L), noise variance 0.1 rad^2.
# Untuned (0.01, 1 and 10 gave 6.09, 6.60 and 13.2 deg; bandwidth 0.02 and 0.1: 5.5 and 6.4 deg); the
# laws study tunes noise variance and bandwidth. The gust is no function of the state, so the GP
# cannot learn it: without adaptation this case diverges at 35 s.
# This file on the challenge, step: ok, RMS error 6.64 deg, RMS aileron 8.37 deg.
extends: ../base.yaml
name: laws_gp
sample_time: 1.0e-3
controller:
  kind: adaptive
  gamma: 0.0
  basis: [{kind: gp, budget: 30, bandwidth: 0.05, noise_variance: 0.1, tolerance: 1.0e-3, window: 0.02}]
