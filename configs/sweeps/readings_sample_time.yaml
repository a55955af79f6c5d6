# Figure 4.10 under every noise reading (per_sample: variance per controller sample;
# density: fixed spectral density; fixed_rate: drawn every 1e-4 s and held; none) and
# every gust shape: FS-MRAC (sigma), 16 seeds. The plant is integrated at 1e-4 s.
base: ../challenge.yaml
grid:
  sample_time: [1.0e-4, 1.0e-3, 1.0e-2]
  noise:
    - {mode: per_sample}
    - {mode: density}
    - {mode: fixed_rate}
    - {kind: none}
  disturbance.shape: [lowpass, resonant, bandpass]
seeds: 0:16
set: {output.decimate: 100}
