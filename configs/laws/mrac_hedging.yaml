# The thesis's MRAC (state basis, Gamma = 10 I5, no modification) with pseudo-control hedging:
# the reference model of the update is driven by r and by -(uc - u), the aileron the actuator did not
# deliver (Johnson & Calise). Thesis gains: the difference to laws/mrac.yaml is hedging alone.
extends: ../base.yaml
name: laws_mrac_hedging
controller:
  kind: adaptive
  basis: [state]
  gamma: 10.0
  hedging: {control_effectiveness: 1.0}
