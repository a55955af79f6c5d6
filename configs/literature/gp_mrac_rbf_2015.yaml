# The RBF-MRAC comparison case of Chowdhary et al., "Bayesian nonparametric adaptive
# control using Gaussian processes", IEEE TNNLS 2015 (GP-MRAC; Chowdhary's course
# code, LITERATURE.md section 2), as close as fsmrac's laws allow.
#
# Same: preset chowdhary_johnson (L_delta = 1), x0 = [phi, p] = [3 rad, 6 rad/s],
# pulses r = 2, -3, 3, -2 rad at 15, 25, 35, 45 s (2 s each), reference wn = 3 rad/s,
# zeta = 0.5, controller period 0.005 s, 50 s, measurement noise s.d. 0.01 (here on
# the roll rate, per sample), Gamma_W = 10.
# Differs:
# - the adaptive basis: the model's own six terms instead of 100 Gaussian RBF centres on
#   [-1, 1]^2 (width 0.3) with projection (bound 7): fsmrac has no RBF basis or projection;
# - the nominal law: fsmrac's (3.19) state feedback to the reference model instead of
#   PD + approximate inversion with Kp = Kd = 1.2 (see concurrent_learning_2011.yaml);
# - the roll angle fed back is the true angle (the source measures it with noise too);
# - RK4 at 1e-3 s through a 200 rad/s, zeta 0.7 actuator (the source: none, Euler).
# - the reference model starts at rest, the plant at x0 = 172 deg (this run: ok, RMS error
#   39.6 deg, most of it the initial transient).
output: {plots: true, decimate: 10}
name: literature_gp_mrac_rbf_2015
duration: 50.0
plant_step: 1.0e-3
sample_time: 5.0e-3
plant: {kind: delta_wing_roll, preset: chowdhary_johnson,
        initial_roll_angle_deg: 171.88733853924697, initial_roll_rate_deg: 343.77467707849394}
actuator: {kind: second_order, omega: 200.0, zeta: 0.7}
command: {kind: pulses, pulses: [{start: 15.0, duration: 2.0, value_deg: 114.59155902616465},
                                 {start: 25.0, duration: 2.0, value_deg: -171.88733853924697},
                                 {start: 35.0, duration: 2.0, value_deg: 171.88733853924697},
                                 {start: 45.0, duration: 2.0, value_deg: -114.59155902616465}]}
disturbance: {kind: none}
noise: {kind: gaussian, variance: 1.0e-4, seed: 2, feedback_angle: "true"}
reference: {omega: 3.0, zeta: 0.5}
controller: {kind: adaptive, basis: [{kind: state, terms: ["1", phi, p, "|phi|p", "|p|p", "phi^3"]}],
             gamma: 10.0, R: [1.0, 1.0], update: {kind: sigma, sigma: 0.0}}

# the control is the pseudo-control of p' = u + Delta (L_delta = 1), not a surface angle: no 90 deg bound
simulation: {max_roll_angle_deg: 3600.0, max_roll_rate_deg_s: 1.0e5, max_aileron_deg: 1.0e5}
