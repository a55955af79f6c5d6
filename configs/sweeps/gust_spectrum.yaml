# Gust-spectrum study: RMS roll-angle error of each controller against the gust's
# centre frequency (low-pass corner, resonant peak, band-pass centre), every shape.
# Centres: a 1-2-3-5 series over 0.1-10 rad/s (about log-spaced; holds the ex1-ex3
# corners 1, 3, 10 rad/s of Figure 4.12). 8 seeds per point, 50 s runs.
base: ../challenge.yaml
grid:
  disturbance.shape: [lowpass, resonant, bandpass]
  disturbance.corner: [0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0]
  controller:
    - {kind: fsmrac, leakage: sigma}
    - {kind: mrac}
    - {kind: mfc}
seeds: 0:8
set: {output.decimate: 100}
