# L1 adaptive control with projection-based adaptation (Hovakimyan & Cao 2010, chapter 2):
# predictor, theta^' = Gamma Proj(theta^, -x~'Pb x), sigma^' = Gamma Proj(sigma^, -x~'Pb),
# u_l1 = C(s)(kg r - theta^'x - sigma^). Untuned: the piecewise-constant file's bandwidth,
# Gamma = 1000 (the laws/l1.yaml sample time of 1e-4 s; 500 at 1e-3 s chatters).
# This file on the challenge, step: ok, RMS error 0.389 deg; theta^ rests on its bound
# (|theta^| = 5: the gust and the servo lag load the roll-rate gain).
extends: ../base.yaml
name: laws_l1_projection
controller: {kind: l1, adaptation: projection, bandwidth: 20.0, gamma: 1000.0, theta_max: 5.0, sigma_max: 5.0,
             epsilon: 0.1}
