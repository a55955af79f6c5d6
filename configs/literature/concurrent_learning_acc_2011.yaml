# Chowdhary & Johnson, "A singular value maximizing data recording algorithm for
# concurrent learning", ACC 2011 (LITERATURE.md section 2): the paper's own set-up.
#
# Same: Delta = W*' [1, phi, p, |phi|p, |p|p, phi^3] with W* = [0, 0.2314, 0.6918,
# -0.6245, 0.0095, 0.0214], L_delta = 1; reference model wn = 1 rad/s, zeta = 0.5, started
# at the plant's state; PD + approximate inversion with K = [2.5, 2.3]; Gamma_W = 2 for
# the instantaneous and the recorded-data terms; novelty threshold 0.08; explicit Euler
# at 0.005 s (plant and controller), 40 s; no actuator (the pseudo-control is applied).
# Recording: singular-value maximising here; concurrent_learning_acc_2011_static.yaml and
# _cyclic.yaml are the paper's two baselines. Published final sigma_min of the stack:
# static 0.0265, cyclic 0.0980, singular-value maximising 0.3519.
# Differs: nothing known; read, not printed in LITERATURE.md (unconfirmed): x0 = [1.2 rad, 1 rad/s] (the
# course code's; the paper writes 1.2 and 1), the command (the course code's pulses
# r = +1 rad on 15-17 s and -1 rad on 25-27 s), K = [Kp, Kd] in [phi, p] order, a stack of
# 30 points (the course code's), the novelty test on the basis vector
# |beta - beta_last| / |beta|. A recorded point's model error comes from the roll rate over
# one sample with pairing: forward, which under Euler without actuator is Delta exactly.
# This run (published in brackets): final sigma_min 0.5153 [0.3519]; static 0.0240 [0.0265],
# cyclic 0.0865 [0.0980]; |W - W*| at 20 s 0.0026 (converged within 20 s, as published),
# static 0.417, cyclic 0.121. Why sigma_min differs: docs/laws-new.md, "Literature set-ups".
name: literature_concurrent_learning_acc_2011
duration: 40.0
plant_step: 5.0e-3
sample_time: 5.0e-3
plant: {kind: delta_wing_roll, control_effectiveness: 1.0,
        wing_rock: {terms: ["1", phi, p, "|phi|p", "|p|p", "phi^3"],
                    weights: [0.0, 0.2314, 0.6918, -0.6245, 0.0095, 0.0214]},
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
  gamma: 2.0
  nominal: {kind: pd_inversion, Kp: 2.5, Kd: 2.3, Q: [1.0, 1.0]}
  update: {kind: concurrent_learning, gamma_cl: 2.0, max_size: 30, threshold: 0.08, window: 5.0e-3,
           pairing: forward, recording: sv_max}
simulation: {integrator: euler, max_roll_angle_deg: 3600.0, max_roll_rate_deg_s: 1.0e5, max_aileron_deg: 1.0e5}
output: {plots: true, decimate: 1}
