# Shared testbed of the thesis: challenging case (wing rock + gust + noise), step command.
# Every scenario file extends this one and changes only what differs.
name: base
duration: 50.0          # s
plant_step: 1.0e-4      # s, fixed RK4 step of plant + actuator
sample_time: 1.0e-4     # s, controller period, multiple of plant_step
plant: {kind: delta_wing_roll, preset: thesis}  # wing_rock (2.4): [0.1414, 0.5504, -0.0624, 0.0095, 0.0215]
actuator: {kind: second_order, omega: 50.0, zeta: 0.7}
command: {kind: step_sequence, amplitude_deg: 5.0, period: 50.0}
disturbance: {kind: filtered_gust, seed: 1, corner: 1.0, peak_deg: 15.0}
noise: {kind: gaussian, variance: 1.0e-4, seed: 2}
reference: {omega: 0.4, zeta: 0.707}
controller: {kind: mfc, Qz: [0.1, 100, 1, 1, 1000, 1]}
output: {plots: true, decimate: 10}
