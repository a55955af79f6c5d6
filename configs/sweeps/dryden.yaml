# MIL-F-8785C Dryden roll-rate turbulence (light / moderate / severe at 500 ft,
# V = 300 ft/s, b = 30 ft, L_p = -1 1/s: sigma_p = 0.032 / 0.063 / 0.095 rad/s)
# in place of the thesis's filtered gust, under each thesis controller, 4 seeds.
base: ../challenge.yaml
grid:
  disturbance.severity: [light, moderate, severe]
  controller:
    - {kind: fsmrac, leakage: sigma}
    - {kind: mrac}
    - {kind: mfc}
seeds: 0:4
set: {disturbance: {kind: dryden_roll, altitude_ft: 500.0, airspeed_ft_s: 300.0, span_ft: 30.0,
                    time_scale_s: 1.0, damping_gain: -1.0}, output.decimate: 100}
