# The main job: FS-MRAC on the challenging case (wing rock + gust + noise), step command.
#
# leakage: sigma, not the thesis's (4.29) as written. With Gamma = 0.2 and sigma = 100,
# (4.29) as written, W' = Gamma (beta e'PB - sigma W), leaks at Gamma*sigma = 20 1/s and
# its quasi-static adaptive gain is |beta|^2 (PB)_1 / sigma = 11 * 884 / 100 = 97 on the
# roll-rate error: with the 50 rad/s actuator that loop is unstable, and the run
# diverges after about 1.3 s (see configs/fsmrac_challenge_step_as_written.yaml).
# The form W' = Gamma beta e'PB - sigma W (leak 100 1/s, gain 19) is stable.
extends: base.yaml
name: challenge
controller: {kind: fsmrac, N: 10, T: 200.0, gamma: 0.2, sigma: 100.0, leakage: sigma, R: [1000, 0.01]}
output: {dir: results/challenge, plots: true}
