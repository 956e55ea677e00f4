# Nonlinear gain optimization (paper section "Optimization with nonlinear model", Fig. 8 and 9).
# This is a SWEEP file for `fwt optimize` / `fwt gust` (fwt_studies/optimize.py), not a scenario for
# `fwt simulate`. Every key is range-checked (OPTIMIZE_SPEC in fwt_studies/optimize.py). SI units.
name: optimize
description: "PI gains of spars 1-3 in turbulent wind at 16 m/s without waves, J of eq. 15"
turbine: nrel5mw
controller: nrel5mw_oc3       # base controller; the sweep overrides its gains {kp, Ti}
dt: 0.05                      # s, controller sample time (20 Hz)
substeps: 2                   # RK4 steps per control step (25 ms)
spars: [spar1, spar2, spar3]

wind:                         # rotor-effective IEC NTM turbulence (fwt_env.wind, type turbulent)
  mean: 16.0                  # m/s
  class: A
seeds: 3                      # turbulence seeds first_seed .. first_seed + seeds - 1; every gain pair sees the same seeds
first_seed: 1
duration: 600.0               # s simulated per run (the issue: 600 s)
transient: 60.0               # s discarded at the start before any statistic

cost:                         # J = sigma^2(k_phi * rotor speed [rad/s]) + sigma^2(k_xt * x_t [m]), eq. 15
  k_phi: 10.0
  k_xt: 1.0

grid:
  # kp axis: from kp_min_fraction to kp_max_fraction times the largest kp of the linear stability boundary
  # (fwt_studies.linear.stability_boundary at wind.mean over the Ti axis). 1.3 gives the margin beyond the
  # boundary where the paper notes the nonlinear model still performs.
  n_kp: 10
  kp_min_fraction: 0.1
  kp_max_fraction: 1.3
  # Ti axis, s (the paper's Fig. 8 spans about 5 .. 100 s)
  n_Ti: 10
  Ti_min: 5.0
  Ti_max: 100.0
  Ti_spacing: linear          # linear or log
  # Which small-signal gain schedule the boundary uses: 'discon' is what the nonlinear simulation
  # (DISCON's stored integral times the current GK) does; 'paper' is eq. 14. discon's boundary lies at
  # about 1.6x higher kp, so a grid built on it also covers the 'paper' boundary.
  schedule: discon
  include_reference: true     # also run the controller file's own gains (OC3) on every spar, for comparison
  # Also run the gains ON the linear boundary (kp = kp_crit(Ti) at every Ti of the axis) for these
  # schedules: the paper's own candidate set ("all gains which yield poles on the imaginary axis").
  # [] for none.
  boundary_points: [paper, discon]

output: out/optimize.csv      # one row per (spar, kp, Ti, seed); a rerun resumes it
results: out/optimal_gains.json   # the optimal gains per spar and candidate set, written when the sweep is
                              # complete (format: docs/results.md); fwt gust, compare-spars, stability read it
# The candidate set whose optima the next studies use: 'grid' (the rectangular grid), 'boundary-paper'
# (ON the eq. 14 linear boundary), 'boundary-discon' (ON the boundary of the DISCON schedule that the
# simulation runs), 'all' (every point). The paper takes "all gains which yield poles on the imaginary
# axis" as its candidates; the boundary of the controller actually simulated is the DISCON one.
optimum: boundary-discon
# The third optimum (issue 19, 'motion-limit'): the least J among the gains whose platform motion stays within
# this limit: the seed-mean platform-pitch standard deviation (after the transient) at most platform_pitch_std and,
# with no_limit_cycle, no seed in a platform-pitch limit cycle (fwt_compose/motion_metrics.py). fwt's choice:
# 2 deg is above what spars 1 and 3 show inside or on their linear stability boundary in 1800-s records
# (0.8-2.0 deg) and below what the limit cycles past it reach (2.3-8.1 deg; docs/results.md "Platform motion"). `fwt optimize
# --max-pitch-std DEG` overrides it.
motion_limit:
  platform_pitch_std: 0.03490659   # rad (2 deg)
  no_limit_cycle: true
variant:                      # model variant, the same for every spar (fwt_sim/variant.py)
  model: 4dof                 # degrees of freedom
  added_mass: platform        # as the platform files say (strip theory, C_M = 1); table1: the paper's Table 1 set

gust:                         # `fwt gust`: extreme operating gust (IEC 61400-1 EOG), Fig. 9
  mean: 16.0                  # m/s
  class: A
  turbine_class: I
  start_time: 60.0            # s
  duration: 200.0             # s simulated
  output: out/gust.png
