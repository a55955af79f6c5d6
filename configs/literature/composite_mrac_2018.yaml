# Cho, Shin, Kim & Tsourdos, "Composite model reference adaptive control with parameter
# convergence under finite excitation", IEEE TAC 63(3) 2018 (code nhcho91/rlcmrac,
# LITERATURE.md section 2), as close as fsmrac's laws allow.
#
# Same: the Elzebda-Nayfeh-Mook alpha = 25 deg weights as that code uses them (x 1000:
# preset elzebda_nayfeh_mook_25_cho, L_delta = 1), x0 = [phi, p] = [0.3 rad, 0],
# square-wave command of period 20 from t = 10 (+1 rad on 10-20 and 30-40 s, -1 rad on
# 20-30 s), 40 s, the adaptive term on the model's basis [phi, p, |phi|p, |p|p, phi^3].
# Differs:
# - the reference model: the source's LQR design with the integral state int(phi - r)
#   (Qm = diag(2800, 1, 15000), Rm = 50, K ~ [15.85, 5.63, 17.32]); here the 2-state
#   model with the same wn^2 = 15.85, 2 zeta wn = 5.63 (wn = 3.98 rad/s, zeta = 0.707)
#   and no integral state;
# - Gamma = 1e4 with the composite (filtered, memory-based) term; here plain MRAC with
#   Gamma = 100: plain MRAC with Gamma = 1e3 or 1e4 diverges at the first command
#   reversal (t = 20.2 s; at 1e4 and a 1e-4 s sample time already at 10.4 s), Gamma = 100
#   stays ok (RMS error 25.7 deg: the reference model starts at rest, the plant at 0.3 rad);
# - no weight-drift stress case (W* + 30 tanh(t/60));
# - RK4 at 1e-4 s through a 200 rad/s, zeta 0.7 actuator (the source: none).
# This run: ok, RMS error 25.7 deg, |W| 20.8 at 40 s (|W*| = 70.9).
output: {plots: true, decimate: 10}
name: literature_composite_mrac_2018
duration: 40.0
plant_step: 1.0e-4
sample_time: 1.0e-3
plant: {kind: delta_wing_roll, preset: elzebda_nayfeh_mook_25_cho,
        initial_roll_angle_deg: 17.188733853924695, initial_roll_rate_deg: 0.0}
actuator: {kind: second_order, omega: 200.0, zeta: 0.7}
command: {kind: pulses, pulses: [{start: 10.0, duration: 10.0, value_deg: 57.29577951308232},
                                 {start: 20.0, duration: 10.0, value_deg: -57.29577951308232},
                                 {start: 30.0, duration: 10.0, value_deg: 57.29577951308232}]}
disturbance: {kind: none}
noise: {kind: none}
reference: {omega: 3.981205847478876, zeta: 0.7070722057194345}
controller: {kind: adaptive, basis: [{kind: state, terms: [phi, p, "|phi|p", "|p|p", "phi^3"]}],
             gamma: 100.0, R: [1.0, 1.0], update: {kind: sigma, sigma: 0.0}}
# the control is the pseudo-control of p' = u + Delta (L_delta = 1), not a surface angle: no 90 deg bound
simulation: {max_roll_angle_deg: 3600.0, max_roll_rate_deg_s: 1.0e5, max_aileron_deg: 1.0e5}
