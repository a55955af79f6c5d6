# Chowdhary's concurrent-learning wing-rock set-up (LITERATURE.md section 2, CDC 2011 workshop code),
# as published except where the testbed differs (said here):
#  - plant: Chowdhary & Johnson's wing-rock weights with their bias term, L_delta = 1;
#    x0 = [phi, p] = [1.2 rad, 1 rad/s];
#  - PD + approximate inversion, Kp = 1.5, Kd = 1.3; reference model omega_n = 1, zeta = 0.5;
#    P from A'P + PA + I = 0;
#  - r = +1 rad on 15-17 s, -1 rad on 25-27 s; 40 s; controller sample time 0.01 s;
#  - basis [1, phi, p, |phi| p, |p| p, phi^3] (the plant's own: W* is the plant's weights), Gamma_W = 1;
#  - concurrent learning: Gamma_CL = 1, stack <= 30 points, novelty threshold 0.081.
# Differences: the testbed always has an actuator (here a fast one, 200 rad/s, zeta 0.7) and integrates
# the plant by RK4 at 1 ms (Chowdhary: explicit Euler at the 0.01 s sample time, no actuator); the
# reference model starts at rest (Chowdhary's starts at the plant state); the model error of a recorded
# point comes from the measured roll rate over a 0.05 s window (concurrent_learning.py), not a smoother.
name: chowdhary_cl
duration: 40.0
plant_step: 1.0e-3
sample_time: 1.0e-2
plant:
  kind: delta_wing_roll
  preset: chowdhary_johnson   # wing_rock: {terms: ["1", phi, p, "|phi|p", "|p|p", "phi^3"], weights: [0.8, 0.2314, 0.6918, -0.6245, 0.0095, 0.0214]}
  initial_roll_angle_deg: 68.75493541569878   # 1.2 rad
  initial_roll_rate_deg: 57.29577951308232    # 1 rad/s
actuator: {kind: second_order, omega: 200.0, zeta: 0.7}
command:
  kind: pulses
  pulses: [{start: 15.0, duration: 2.0, value_deg: 57.29577951308232}, {start: 25.0, duration: 2.0, value_deg: -57.29577951308232}]
disturbance: {kind: none}
noise: {kind: none}
reference: {omega: 1.0, zeta: 0.5}
controller:
  kind: adaptive
  basis: [bias, {kind: state, terms: [phi, p, "|phi|p", "|p|p", "phi^3"]}]
  gamma: 1.0
  nominal: {kind: pd_inversion, Kp: 1.5, Kd: 1.3, Q: [1.0, 1.0]}
  update: {kind: concurrent_learning, gamma_cl: 1.0, max_size: 30, threshold: 0.081, window: 0.05}
simulation: {max_aileron_deg: 1.0e5}   # no actuator limit in the set-up; the first command is about -3 rad
output: {plots: true, decimate: 10}
