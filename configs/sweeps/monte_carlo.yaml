# Monte Carlo: the challenging case under the three controllers, 32 gust and noise seeds each.
base: ../challenge.yaml
grid:
  controller:
    - {kind: fsmrac, leakage: sigma}
    - {kind: mrac}
    - {kind: mfc}
seeds: 0:32
set: {output.decimate: 100}
