# Chowdhary & Johnson's concurrent-learning wing-rock set-up (CDC 2011 workshop;
# Chowdhary's course code wingrock_concurrent.m, LITERATURE.md section 2), as close
# as fsmrac's laws allow.
#
# Same: the wing-rock model with its bias term (preset chowdhary_johnson, L_delta = 1),
# x0 = [phi, p] = [1.2 rad, 1 rad/s], r = +1 rad on 15-17 s and -1 rad on 25-27 s,
# reference model wn = 1 rad/s, zeta = 0.5, Gamma_W = 1, 40 s, controller period
# 0.01 s, an adaptive term on the model's own basis [1, phi, p, |phi|p, |p|p, phi^3].
# Differs:
# - the nominal law: fsmrac's (3.19), state feedback Kr = [2 zeta wn, wn^2] to the
#   reference model and P from Ar'P + P Ar = -diag(R); the source uses PD + approximate
#   inversion nu = nu_rm + Kp (phi_rm - phi) + Kd (p_rm - p) - nu_ad, Kp = 1.5,
#   Kd = 1.3, with P from A'P + PA + I = 0, A = [[0, 1], [-Kp, -Kd]];
# - no concurrent-learning history stack (Gamma_CL = 1, 30 points, sigma_min swap):
#   plain MRAC, which the source says tracks well but leaves |W - W*| near 0.8;
# - integration: RK4 at 1e-3 s through a 200 rad/s, zeta 0.7 actuator (the source has
#   no actuator and integrates by explicit Euler at 0.01 s); no gust, no noise.
# - the reference model starts at rest, the plant at x0 (this run: ok, RMS error 14.8 deg,
#   most of it the initial transient).
output: {plots: true, decimate: 10}
name: literature_concurrent_learning_2011
duration: 40.0
plant_step: 1.0e-3
sample_time: 1.0e-2
plant: {kind: delta_wing_roll, preset: chowdhary_johnson,
        initial_roll_angle_deg: 68.75493541569878, initial_roll_rate_deg: 57.29577951308232}
actuator: {kind: second_order, omega: 200.0, zeta: 0.7}
command: {kind: pulses, pulses: [{start: 15.0, duration: 2.0, value_deg: 57.29577951308232},
                                 {start: 25.0, duration: 2.0, value_deg: -57.29577951308232}]}
disturbance: {kind: none}
noise: {kind: none}
reference: {omega: 1.0, zeta: 0.5}
controller: {kind: adaptive, basis: [{kind: state, terms: ["1", phi, p, "|phi|p", "|p|p", "phi^3"]}],
             gamma: 1.0, R: [1.0, 1.0], update: {kind: sigma, sigma: 0.0}}
# the control is the pseudo-control of p' = u + Delta (L_delta = 1), not a surface angle: no 90 deg bound
simulation: {max_roll_angle_deg: 3600.0, max_roll_rate_deg_s: 1.0e5, max_aileron_deg: 1.0e5}
