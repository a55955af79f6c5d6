# Cho, Shin, Kim & Tsourdos, "Composite model reference adaptive control with parameter
# convergence under finite excitation", IEEE TAC 63(3) 2018 (FE-CMRAC; their code
# nhcho91/rlcmrac, envs.py FeCmrac and spec.json; LITERATURE.md section 2).
#
# Same: the Elzebda-Nayfeh-Mook alpha = 25 deg weights as that code uses them (x 1000:
# preset elzebda_nayfeh_mook_25_cho, L_delta = 1), x0 = [phi, p] = [0.3 rad, 0] with the
# reference model started there, square-wave command of period 20 from t = 10 (+1 rad on
# 10-20 and 30-40 s, -1 rad on 20-30 s), 40 s, no actuator, the adaptive term on the model's
# basis [phi, p, |phi|p, |p|p, phi^3], Q = I, and the code's FE-CMRAC numbers:
# Gamma_1 = 1e4, Gamma_2 = 10, filter tau = 1e-3 s, forgetting k in [k_l, k_u] = [1, 10]
# with theta = 0.1, normalisation eps 1e-10.
# Differs:
# - the reference model: the source's LQR design with the integral state int(phi - r)
#   (Qm = diag(2800, 1, 15000), Rm = 50, K ~ [15.8, 5.6, 17.3]); here the 2-state model with
#   the same wn^2 = 15.8, 2 zeta wn = 5.6 and no integral state;
# - the filtered model error comes from the sampled roll rate (Delta = p' - u), not from
#   Cho's filter state z (the same signal for this plant; docs/laws-new.md);
# - RK4 at 1e-4 s with the law sampled at 1e-4 s (the source: an ODE solver at 0.01 s);
# - no weight-drift stress case (W* + 30 tanh(t/60)).
# Published: the weights converge to W* (the paper's figures; no number printed).
# This run: ok, RMS error 0.31 deg; |W - W*| 69.9 at 1 s, 53.2 at 20 s, 45.5 at 40 s
# (|W*| = 70.9; plain MRAC with the same Gamma_1, gamma_c = 0: 62.6 at 40 s): the memory's
# smallest eigenvalue stays 1.3e-4, so Gamma_2 = 10 converges slowly; with Gamma_2 = 1e3
# (--set controller.update.gamma_c=1000) |W - W*| is 0.04 at 40 s, at an RMS error of 18 deg.
output: {plots: true, decimate: 10}
name: literature_composite_mrac_2018
duration: 40.0
plant_step: 1.0e-4
sample_time: 1.0e-4
plant: {kind: delta_wing_roll, preset: elzebda_nayfeh_mook_25_cho,
        initial_roll_angle_deg: 17.188733853924695, initial_roll_rate_deg: 0.0}
actuator: {kind: ideal}
command: {kind: pulses, pulses: [{start: 10.0, duration: 10.0, value_deg: 57.29577951308232},
                                 {start: 20.0, duration: 10.0, value_deg: -57.29577951308232},
                                 {start: 30.0, duration: 10.0, value_deg: 57.29577951308232}]}
disturbance: {kind: none}
noise: {kind: none}
reference: {omega: 3.9749213828703582, zeta: 0.7044164475972786, initial: plant}
controller:
  kind: adaptive
  basis: [{kind: state, terms: [phi, p, "|phi|p", "|p|p", "phi^3"]}]
  gamma: 10000.0
  R: [1.0, 1.0]
  update: {kind: composite, gamma_c: 10.0, tau: 0.001, memory: finite_excitation,
           k_low: 1.0, k_high: 10.0, theta: 0.1, norm_eps: 1.0e-10}
# the control is the pseudo-control of p' = u + Delta (L_delta = 1), not a surface angle: no 90 deg bound
simulation: {max_roll_angle_deg: 3600.0, max_roll_rate_deg_s: 1.0e5, max_aileron_deg: 1.0e5}
