# The protocol of `fsmrac study laws` (fsmrac_cli/studies/laws/; results/laws/LAWS.md argues every default).
# Every scenario file configs/laws/*.yaml is a law of the study (except those in `skip`). A law listed
# under `laws:` gets that label and tuning grid; any other law is tuned on `default_grid` (its own
# controller.gamma times the factors), or not tuned if its controller has no gamma (the report says so).
reference: fsmrac          # the law every ranking is paired against (the thesis's FS-MRAC, thesis gains)
thesis: [mfc, mrac, fsmrac, mrac_hedging]   # evaluated twice: at the thesis gains and tuned
skip: [chowdhary_cl]       # not on the thesis testbed (its own section of the report)

tuning:
  seeds: "100:116"          # 16 gust and noise seeds; evaluation uses 0:32 (disjoint)
  delay_seeds: 4           # the first 4 tuning seeds also run with the constraint's delay
  budget: 24               # grid points per law at most, extensions included (the same for every law)
  default_grid: {key: controller.gamma, factors: [0.1, 0.3, 1.0, 3.0, 10.0]}

constraints:               # identical for every law; a grid point must meet all three
  diverged_tuning_runs: 0  # no divergence on any tuning seed
  delay_margin_s: 0.01     # measurement-path time-delay margin >= 10 ms: the run with delay.measurement
                           # = 0.01 s is acceptable by the margins bisection's rule (analysis/margins.py)
  rms_factor: 2.0          # that rule: not diverged and RMS error <= 2 x the undelayed run's
  max_command_gap_deg: 5.0 # command activity: mean RMS(uc - u) over the tuning seeds <= 5 deg

evaluation:
  seeds: "0:32"
  scenarios:               # name: [text, overrides of the law's scenario]
    challenge: ["thesis challenge (low-pass gust, noise, step 5 deg)", {}]
    gust_resonant: ["resonant gust", {disturbance.shape: resonant}]
    gust_bandpass: ["band-pass gust", {disturbance.shape: bandpass}]
    dryden: ["Dryden moderate turbulence, no gust", {disturbance: {kind: dryden_roll, severity: moderate}}]
    flight: ["flight-realistic: limits 25 deg, 60 deg/s, 10 ms command delay",
             {actuator.limit_deg: 25.0, actuator.rate_limit_deg_s: 60.0, delay.command: 0.01}]
    command_20: ["20 deg step command", {command.amplitude_deg: 20.0}]
    wing_rock: ["wing rock only (no gust, no noise)", {disturbance: {kind: none}, noise: {kind: none}}]

quick:                     # --quick: the same protocol, small (tests); never written over the full report
  duration: 5.0
  tuning_seeds: "100:102"
  delay_seeds: 1
  evaluation_seeds: "0:3"
  budget: 6
  scenarios: [challenge, flight, wing_rock]

laws:                      # label, and the tuning grid: key -> values (index: one entry of a list key)
  mfc:
    label: MFC (thesis)
    grid:
      - {key: controller.Qz, index: 5, name: "Qz_uc", values: [0.1, 0.3, 1.0, 3.0, 10.0]}
      - {key: controller.Qz, index: 4, name: "Qz_integral", values: [300.0, 1000.0, 3000.0]}
  mrac:
    label: MRAC (thesis)
    grid:
      - {key: controller.gamma, values: [0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0]}
  fsmrac:
    label: FS-MRAC (thesis, σ leakage)
    grid:
      - {key: controller.gamma, values: [0.05, 0.1, 0.2, 0.5, 1.0]}
      - {key: controller.sigma, values: [30.0, 100.0, 300.0]}
  mrac_hedging:
    label: MRAC (thesis) + hedging
    grid:
      - {key: controller.gamma, values: [0.3, 1.0, 3.0, 10.0, 30.0, 100.0, 300.0]}
  mrac_emod:
    label: MRAC + e-mod
    grid:
      - {key: controller.gamma, values: [1.0, 3.0, 10.0, 30.0, 100.0]}
      - {key: controller.update.sigma_e, values: [0.01, 0.1, 1.0]}
  mrac_projection:
    label: MRAC + projection
    why: "bounds around ‖W*‖ = 0.58 of the thesis weights, which a designer would not know: a decade each way"
    grid:
      - {key: controller.gamma, values: [1.0, 3.0, 10.0, 30.0, 100.0]}
      - {key: controller.update.bound, values: [0.5, 2.0, 10.0]}
  mrac_dead_zone:
    label: MRAC + dead zone
    why: "|s| = |e'PB| is about 9 from the roll-rate noise alone ((PB)_1 = 884, 0.01 rad/s)"
    grid:
      - {key: controller.gamma, values: [1.0, 3.0, 10.0, 30.0, 100.0]}
      - {key: controller.update.threshold, values: [1.0, 3.0, 10.0]}
  mrac_cl:
    label: MRAC + concurrent learning
    why: "window 1 s: the noise of the Δ estimate is 0.014 rad/s² there, the motion is slow (0.4 rad/s)"
    grid:
      - {key: controller.gamma, values: [1.0, 3.0, 10.0, 30.0, 100.0]}
      - {key: controller.update.gamma_cl, values: [1.0, 10.0, 100.0]}
  rbf_emod:
    label: RBF-MRAC + e-mod
    why: "γ two decades below MRAC's: near the origin ‖β‖² is several units (bias + Gaussians)"
    grid:
      - {key: controller.gamma, values: [0.001, 0.003, 0.01, 0.03, 0.1]}
      - {key: controller.update.sigma_e, values: [0.01, 0.1, 1.0]}
  state_fourier:
    label: MRAC state + Fourier basis
    grid:
      - {key: controller.gamma, values: [0.05, 0.1, 0.2, 0.5, 1.0]}
      - {key: controller.update.sigma, values: [30.0, 100.0, 300.0]}
  l1:
    label: L1 (piecewise constant, sample 1e-4 s)
    why: "the filter bandwidth is L1's design knob; its adaptation runs at the controller sample time"
    grid:
      - {key: controller.bandwidth, values: [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0]}
  l1_sampled:
    label: L1 (piecewise constant, sample 1e-3 s)
    why: "the same law adapting and commanding at 1 ms: the estimate no longer differentiates the noise at 10 kHz"
    grid:
      - {key: controller.bandwidth, values: [1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0]}
  gp:
    label: GP-MRAC (budget 30)
    why: "the noise variance sets how far one point moves the posterior (its learning rate); the bandwidth, the reach of a point (Grande et al. 2013 swept μ)"
    grid:
      - {key: controller.basis.0.noise_variance, values: [0.01, 0.03, 0.1, 0.3, 1.0]}
      - {key: controller.basis.0.bandwidth, values: [0.02, 0.05, 0.1, 0.2]}
