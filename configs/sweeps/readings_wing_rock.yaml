# The wing-rock reading with the cubic term on phi (LITERATURE.md §1; the thesis's (2.4)
# prints it on p): the challenging case of readings_challenge.yaml (low-pass gust), step
# and sine, both update laws, 32 seeds. MRAC keeps the thesis's basis (3.11).
# `plant: null` first: the grid's plant section replaces the base's whole (the base names
# preset: thesis; a merge would replace that preset too).
base: ../challenge.yaml
grid:
  plant:
    - {kind: delta_wing_roll, preset: thesis_cubic_phi}
  command:
    - {kind: step_sequence}
    - {kind: sine, amplitude_deg: 5.0, frequency_hz: 0.02}
  controller:
    - {kind: fsmrac, leakage: sigma}
    - {kind: fsmrac, leakage: gamma_sigma}
    - {kind: mrac}
    - {kind: mfc}
seeds: 0:32
set: {plant: null, output.decimate: 100}
