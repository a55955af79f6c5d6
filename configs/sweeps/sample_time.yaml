# Figure 4.10: controller sample time (thesis: 1e-4, 1e-3, 1e-2 s "coincide" for FS-MRAC),
# plant always integrated at 1e-4 s; the gust is the same in every run.
base: ../challenge.yaml
grid:
  sample_time: [1.0e-4, 2.0e-4, 5.0e-4, 1.0e-3, 2.0e-3, 5.0e-3, 1.0e-2, 2.0e-2]
  controller:
    - {kind: fsmrac, leakage: sigma}
    - {kind: mrac}
    - {kind: mfc}
set: {output.decimate: 100}
