# Final comparison of the spars under turbulent wind and irregular waves (paper Fig. 10, Table 3), each
# spar with its OWN gains, as the paper. The paper uses its 9-DOF model ("vertical Froude-Krylov forces and
# the horizontal velocity- and acceleration-dependent terms of Morison Equation"); fwt runs its 9-DOF model
# and, side by side in Fig. 10, the planar 4-DOF one (`models:`; `fwt compare-spars --models 4dof` for one).
# Every key is range-checked (COMPARISON_SPEC in fwt_studies/comparison.py). SI units.
name: fig10
description: "Table 3 sea states, IEC class A turbulence, 1 h per case, each spar with its optimal gains"
spars: [spar1, spar2, spar3]
turbulence_class: A          # IEC 61400-1 ed. 3, paper: class A
sea_states:                  # Table 3, western North Sea
  - {wind: 16.0, Hs: 4.3, Tp: 13.5}   # m/s, m, s
  - {wind: 18.0, Hs: 4.7, Tp: 15.1}
  - {wind: 20.0, Hs: 5.1, Tp: 14.0}
duration: 3600.0             # s per simulation (paper: 1 h)
transient: 60.0              # s discarded before statistics
seeds: [1, 2, 3]             # wind and wave seeds (same seeds for every spar: same disturbance)
wohler_exponent: 4.0         # m, steel tower
equivalent_frequency: 1.0    # Hz: N_eq = 1 Hz x analysed duration for the normalized DEL; the
                             # unnormalized sum (N_eq = 1) is reported beside it (fwt_studies/fatigue.py)
del_channels: [tower_base_moment, tower_base_moment_ss]   # load channels with a DEL (fore-aft first: "the"
                             # tower-base DEL); a channel a model does not have (side-side, 4-DOF) is skipped
models: [9dof, 4dof]         # side by side in Fig. 10, the first is the primary one; default: [variant.model]
gains:
  source: optimize           # optimize: each spar's optimal gains from the results file of `fwt optimize`;
                             # reference: the controller file's (OC3) gains for every spar
  # file: out/optimal_gains.json   # results file; default: `results` of config/studies/optimize.yaml
  # optimum: boundary-discon       # candidate set (grid, boundary-paper, boundary-discon, all); default: the file's `use`
  model: 4dof                # the model the gains were optimized with (the paper: 4-DOF, then 9-DOF runs)
  given: {}                  # {spar: {kp: .., Ti: ..}}: gains for single spars, instead of the file's
variant:                     # model variant, the same for every spar (fwt_sim/variant.py)
  model: 9dof                # degrees of freedom (the primary model, models[0])
  added_mass: platform       # as the platform files say (strip theory, C_M = 1); table1: the paper's Table 1 set
output: out/compare_spars.jsonl   # run log, one JSON line per run; a rerun resumes it
plot: out/fig10_spars.png
