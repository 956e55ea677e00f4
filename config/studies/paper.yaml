# `fwt paper`: the paper's chain in one run (fwt_studies/paper.py) - design space -> three spars -> linear
# stability boundary -> nonlinear optimal gains -> gust -> wind-and-wave comparison with each spar's own
# optimal gains - and the report beside the paper (out/paper/report.md and report.html).
# Each stage reuses its finished result when its inputs (config and platform files, code, variant,
# settings; content-hashed) have not changed. Every key is range-checked (PAPER_SPEC). SI units.
name: paper
spars: [spar1, spar2, spar3]
# The added-mass variants run side by side (fwt_sim/variant.py): 'platform' = what the platform files say
# (strip theory, C_M = 1, for the three spars), 'table1' = the paper's published Table 1 set for all spars.
variants: [platform, table1]
wind: 16.0                   # m/s, operating point of the linear analysis (paper: v0 = 16 m/s)
linear:
  Ti: [15.0, 25.0, 35.0, 45.0, 55.0, 65.0, 75.0, 85.0, 95.0, 105.0, 115.0]   # s, Fig. 7's T_i
  fig6_Ti: 10.0              # s, Fig. 6: T_i = 10 s
  fig6_kp: [0.004, 0.05]     # s, Fig. 6: k_p = 0.004 ... 0.05
  fig6_count: 24             # k_p values in Fig. 6
# The full profile's records: at least 1800 s after a transient of at least 300 s (issue 19). Past the linear
# stability boundary the platform pitch builds up a limit cycle over 600-900 s from the steady start; shorter
# records (the sweep file's own 600 s) cannot see it, and J alone rewards it (fwt_compose/motion_metrics.py).
optimize:
  study: optimize            # the sweep file (config/studies/optimize.yaml); its keys, overridden below
  overrides: {duration: 2100.0, transient: 300.0}    # s: 1800 s analysed after 300 s
compare:
  study: fig10               # the comparison study (config/studies/fig10.yaml)
  overrides: {transient: 300.0}   # s; the runs are duration + 60 s long: 3360 s analysed
  variants: [platform]       # which of `variants` run Table 3 / Fig. 10 (1 h runs: the costly stage)
  reference_gains: true      # also run every spar with the controller file's (OC3) gains, for contrast
# --quick: a reduced chain for CI (under 2 minutes on 2 cores): fewer seeds, shorter runs, coarser grid.
# Its key numbers are the regression baseline test/baselines/paper_quick.yaml. Its records are too short to show
# a platform-pitch limit cycle; the report says so and leaves the claims that need one unchecked.
quick:
  optimize: {seeds: 1, duration: 240.0, transient: 40.0, grid: {n_kp: 4, n_Ti: 4}}
  compare: {seeds: [1], duration: 600.0, transient: 60.0}
  gust: {duration: 160.0}
  reference_gains: false     # the comparison with the OC3 gains runs in the full chain only
  codesign: false            # the co-design chapter runs in the full chain only (fwt codesign --quick is its CI check)
# Beyond the paper (issue 19): hull radius and PI gains optimized together, a Pareto front of rotor-speed variance,
# tower-base DEL and hull mass under platform-motion constraints, the paper's spars on the same axes
# (config/studies/codesign.yaml, fwt_studies/codesign.py). With the full profile's records (1800 s analysed after
# 300 s, where fwt_compose.motion_metrics decides the limit cycle also by the kurtosis): about 15 min on 2 cores.
codesign:
  study: codesign
  overrides: {duration: 2100.0, transient: 300.0}
  enabled: true
