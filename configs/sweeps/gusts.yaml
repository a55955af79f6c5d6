# Figures 4.12-4.13: gust variants ex1-ex3 (more high-frequency content: corners 1, 3, 10 rad/s)
# under each controller. The thesis says MFC and MRAC go unstable under ex2 and ex3.
base: ../challenge.yaml
grid:
  disturbance.corner: [1.0, 3.0, 10.0]
  controller:
    - {kind: fsmrac, leakage: sigma}
    - {kind: mrac}
    - {kind: mfc}
set: {output.decimate: 100}
