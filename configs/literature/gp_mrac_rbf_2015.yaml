# The RBF-MRAC comparison case of Chowdhary et al., "Bayesian nonparametric adaptive
# control using Gaussian processes", IEEE TNNLS 2015 (GP-MRAC; Chowdhary's course
# code, LITERATURE.md section 2), as close as fsmrac's laws allow.
#
# Same: preset chowdhary_johnson (L_delta = 1), x0 = [phi, p] = [3 rad, 6 rad/s],
# pulses r = 2, -3, 3, -2 rad at 15, 25, 35, 45 s (2 s each), reference wn = 3 rad/s,
# zeta = 0.5, PD + approximate inversion Kp = Kd = 1.2, 100 Gaussian RBF centres on
# [-1, 1]^2 of width 0.3, Gamma_W = 10, projection bound 7, measurement noise s.d. 0.01,
# controller period 0.005 s, 50 s.
# Differs:
# - the RBF basis here has a bias term first (fsmrac's rbf part with bias: true);
#   projection in Chowdhary's form (epsilon 0.1);
# - the noise is on the roll rate only, per sample, and the angle fed back is the true
#   angle (the source measures both with noise);
# - the control is the pseudo-control of p' = u + Delta, so no 90 deg aileron bound;
# - this file runs the paper's RBF-MRAC comparison case; GP-MRAC itself (the paper's subject) is
#   gp_mrac_2015.yaml, the same set-up (there: RMS 3.98 deg against this file's 9.60).
# As the source: explicit Euler at 0.005 s, no actuator, the reference model started at
# the plant state. Published: no number for this case in LITERATURE.md (figures only).
# This run: ok, RMS error 9.60 deg (most of it the transient from 172 deg), |W| 7.12 at 50 s
# (at the projection radius 7 sqrt(1.1) = 7.34, not reached). With the testbed's defaults
# (a 200 rad/s servo, RK4 at 1e-3 s, the reference at rest) it was RMS 36.5 deg.
name: literature_gp_mrac_rbf_2015
duration: 50.0
plant_step: 5.0e-3
sample_time: 5.0e-3
plant: {kind: delta_wing_roll, preset: chowdhary_johnson,
        initial_roll_angle_deg: 171.88733853924697, initial_roll_rate_deg: 343.77467707849394}  # 3 rad, 6 rad/s
actuator: {kind: ideal}
command: {kind: pulses, pulses: [{start: 15.0, duration: 2.0, value_deg: 114.59155902616465},
                                 {start: 25.0, duration: 2.0, value_deg: -171.88733853924697},
                                 {start: 35.0, duration: 2.0, value_deg: 171.88733853924697},
                                 {start: 45.0, duration: 2.0, value_deg: -114.59155902616465}]}
disturbance: {kind: none}
noise: {kind: gaussian, variance: 1.0e-4, seed: 2, feedback_angle: "true"}
reference: {omega: 3.0, zeta: 0.5, initial: plant}
controller:
  kind: adaptive
  basis: [{kind: rbf, grid: {phi: [-1.0, 1.0, 10], p: [-1.0, 1.0, 10]}, width: 0.3, bias: true}]
  gamma: 10.0
  nominal: {kind: pd_inversion, Kp: 1.2, Kd: 1.2, Q: [1.0, 1.0]}
  update: {kind: projection, bound: 7.0, epsilon: 0.1, form: chowdhary}
simulation: {integrator: euler, max_roll_angle_deg: 3600.0, max_roll_rate_deg_s: 1.0e5, max_aileron_deg: 1.0e5}
output: {plots: true, decimate: 10}
