name: literature_gp_mrac_2015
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
  basis: [{kind: gp, budget: 100, bandwidth: 0.3, noise_variance: 0.3, tolerance: 1.0e-4, delete: score}]
  gamma: 0.0
  nominal: {kind: pd_inversion, Kp: 1.2, Kd: 1.2, Q: [1.0, 1.0]}
simulation: {integrator: euler, max_roll_angle_deg: 3600.0, max_roll_rate_deg_s: 1.0e5, max_aileron_deg: 1.0e5}
output: {plots: true, decimate: 10}
