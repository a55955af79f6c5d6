# L1 adaptive control as configs/laws/l1.yaml, with the controller (predictor, piecewise-constant
# adaptation, filter) sampled at 1 ms instead of the thesis's 0.1 ms: at 0.1 ms the estimate
# sigma^ = -Phi(Ts)^-1 e^(Am Ts) x~ divides the prediction error by about Ts, so it is in effect a
# numerical derivative of the roll-rate noise (results/laws/LAWS.md, "L1 at the thesis's sample time").
# bandwidth: `fsmrac study laws` (results/laws/LAWS.md, "How the gains were chosen").
extends: ../base.yaml
name: laws_l1_sampled
sample_time: 1.0e-3
controller: {kind: l1, bandwidth: 20.0}
