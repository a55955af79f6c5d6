# Figure 4.9 under every gust shape: FS-MRAC (sigma) against the actuator's natural
# frequency (2, 3, 4, 5, 6, 8, 10, 15, 20 Hz), 16 seeds.
base: ../challenge.yaml
grid:
  actuator.omega: [12.57, 18.85, 25.13, 31.42, 37.70, 50.27, 62.83, 94.25, 125.66]
  disturbance.shape: [lowpass, resonant, bandpass]
seeds: 0:16
set: {output.decimate: 100}
