# Chowdhary & Johnson's concurrent-learning wing-rock set-up (CDC 2011 workshop;
# Chowdhary's course code wingrock_concurrent.m, LITERATURE.md section 2): the source's
# own set-up (configs/laws/chowdhary_cl.yaml is it on the thesis's testbed).
#
# Same: the wing-rock model with its bias term (preset chowdhary_johnson, L_delta = 1),
# x0 = [phi, p] = [1.2 rad, 1 rad/s], r = +1 rad on 15-17 s and -1 rad on 25-27 s,
# reference model wn = 1 rad/s, zeta = 0.5, PD + approximate inversion Kp = 1.5,
# Kd = 1.3 with P from A'P + PA + I = 0, the model's own basis [1, phi, p, |phi|p,
# |p|p, phi^3], Gamma_W = 1, concurrent learning Gamma_CL = 1, stack <= 30 points,
# novelty threshold 0.081; 40 s; explicit Euler at 0.01 s (plant and controller), no
# actuator (the pseudo-control is applied), the reference model started at the plant state.
# Differs:
# - a recorded point's model error comes from the measured roll rate over one sample
#   (pairing: forward: Delta exactly under Euler without actuator), not a smoother;
# - the control is the pseudo-control of p' = u + Delta, so no 90 deg aileron bound.
# Published: the weights converge to W* (the course code's plots; no number printed).
# This run: ok, RMS error 2.26 deg (the transient from x0), W at 40 s = W* to 4 decimals
# [0.8, 0.2314, 0.6918, -0.6245, 0.0095, 0.0214], final sigma_min of the stack 0.564.
# With the testbed's defaults (a 200 rad/s servo, RK4 at 1e-3 s, the reference model at rest,
# a 0.05 s trapezoid window) the same law gave RMS 13.9 deg and |W| 1.25.
name: literature_concurrent_learning_2011
duration: 40.0
plant_step: 1.0e-2
sample_time: 1.0e-2
plant: {kind: delta_wing_roll, preset: chowdhary_johnson,
        initial_roll_angle_deg: 68.75493541569878, initial_roll_rate_deg: 57.29577951308232}  # 1.2 rad, 1 rad/s
actuator: {kind: ideal}
command: {kind: pulses, pulses: [{start: 15.0, duration: 2.0, value_deg: 57.29577951308232},
                                 {start: 25.0, duration: 2.0, value_deg: -57.29577951308232}]}
disturbance: {kind: none}
noise: {kind: none}
reference: {omega: 1.0, zeta: 0.5, initial: plant}
controller:
  kind: adaptive
  basis: [bias, {kind: state, terms: [phi, p, "|phi|p", "|p|p", "phi^3"]}]
  gamma: 1.0
  nominal: {kind: pd_inversion, Kp: 1.5, Kd: 1.3, Q: [1.0, 1.0]}
  update: {kind: concurrent_learning, gamma_cl: 1.0, max_size: 30, threshold: 0.081, window: 0.01,
           pairing: forward}
simulation: {integrator: euler, max_roll_angle_deg: 3600.0, max_roll_rate_deg_s: 1.0e5, max_aileron_deg: 1.0e5}
output: {plots: true, decimate: 10}
