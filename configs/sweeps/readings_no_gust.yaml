# Wing rock + noise without the gust (Figures 2.15, 3.3), the same 32 noise seeds as
# readings_challenge.yaml: "the gust degrades the MFC", "without it MRAC improves".
base: ../challenge.yaml
grid:
  controller:
    - {kind: mrac}
    - {kind: mfc}
seeds: 0:32
set: {disturbance: {kind: none}, output.decimate: 100}
