# Wing rock (cubic on phi) + noise without the gust: readings_no_gust.yaml under the
# literature's wing-rock reading, the same 32 noise seeds.
base: ../challenge.yaml
grid:
  plant:
    - {kind: delta_wing_roll, preset: thesis_cubic_phi}
  controller:
    - {kind: mrac}
    - {kind: mfc}
seeds: 0:32
set: {plant: null, disturbance: {kind: none}, output.decimate: 100}
