# Integrated co-design (issue 19): hull radius and controller gains optimized together over the Table 3 load
# cases, as a Pareto front of rotor-speed variance, tower-base DEL and hull mass, under platform-motion and
# blade-pitch-duty constraints. This is a STUDY file for `fwt codesign` (fwt_studies/codesign_problem.py,
# CODESIGN_SPEC: every key is range-checked), not a scenario for `fwt simulate`. SI units.
name: codesign
description: "hull radius, C55 and PI gains together; Table 3 sea states; NSGA-II"
turbine: nrel5mw
controller: nrel5mw_oc3       # base controller file; the study sets its gains (kp, Ti) and, if free, k_nv
hull_template: spar1          # platform file whose hydrodynamics and mooring every hull takes (Table 1 spars share them)
design_space: design_space    # hull mass model (steel wall, ballast) and top_z: config/design_space.yaml

# Design variables: each a range [min, max]; min = max fixes the variable (it is then not searched).
variables:
  radius: {min: 4.0, max: 6.0}      # m, hull radius; the draft follows from C55 (eq. 1, fwt_studies/design_space.py); Fig. 1 range
  C55: {min: 1.4e+9, max: 1.4e+9}   # N m/rad, hydrostatic pitch stiffness (eq. 1); fixed at the paper's value
  kp: {min: 0.004, max: 0.035}      # s, PI proportional gain at zero pitch (eq. 14 notation); spans the optimize grid
  Ti: {min: 5.0, max: 100.0}        # s, integral time (the optimize grid's axis)
  k_nv: {min: 0.0, max: 0.0}        # rad/(m/s), nacelle-velocity feedback; 0..0: the baseline controller (no feedback)

# Load cases: Table 3 (western North Sea), IEC class A rotor-effective turbulence and a JONSWAP sea per seed.
# Every design sees the same seeds (common random numbers: differences between designs are not seed noise).
turbulence_class: A
sea_states:
  - {wind: 16.0, Hs: 4.3, Tp: 13.5}   # m/s, m, s
  - {wind: 18.0, Hs: 4.7, Tp: 15.1}
  - {wind: 20.0, Hs: 5.1, Tp: 14.0}
seeds: [1, 2]                 # wind and wave seeds of every case: the fewest that give a spread (a paired standard
                              # error with 1 degree of freedom); --seeds 4 for firmer claims (docs/results.md §6)
duration: 1260.0              # s simulated per record: 1200 s analysed, so that a third (400 s, 10-13 pitch periods)
                              # tells a growing limit cycle (e-folding 290-1600 s, issue 19) from sampling spread
transient: 60.0               # s discarded before statistics
wohler_exponent: 4.0          # m of the tower-base DEL (welded steel), unnormalized (sum n_i S_i^m)^(1/m)

# Constraints: a design is feasible only if every one holds.
constraints:
  static_pitch_max: 0.1047        # rad (6 deg): platform pitch of the steady state at rated_wind
  rated_wind: 11.4                # m/s, NREL 5-MW rated wind speed (largest steady thrust) [Jonkman 2009]
  pitch_std_max: 0.0349           # rad (2 deg): platform-pitch std, seed mean, worst case
  limit_cycle_growth_max: 1.5     # -: platform-pitch envelope growth (RMS last third / first third of the window),
                                  # seed mean, worst case; above: a limit cycle (fwt_compose.motion_metrics.LIMIT_CYCLE_GROWTH)
  draft_margin: 50.0              # m: the keel stays this far above the sea bed (water depth of the turbine file)
  pitch_travel_max: 50.0          # rad/h: blade-pitch travel per hour, seed mean, worst case (bearing duty)
  rate_limit_fraction_max: 0.05   # -: fraction of the time the blade pitch moves at its rate limit

optimizer:                    # pymoo NSGA-II (fwt_studies/codesign.py)
  population: 32
  generations: 9
  seed: 1                     # the optimizer's random seed: the same seed replays the same designs (resume from the cache)

paper_spars:                  # the paper's three spars, each with its own optimal gains, evaluated on the same load cases
  spars: [spar1, spar2, spar3]
  gains:                      # the boundary-discon optima of fwt optimize (test/baselines/paper_quick.yaml); a
                              # results file of fwt optimize replaces them (fwt codesign --gains FILE)
    spar1: {kp: 0.01744, Ti: 100.0}
    spar2: {kp: 0.01902, Ti: 36.67}
    spar3: {kp: 0.02206, Ti: 100.0}

model: 4dof                   # the search model; the final front is re-evaluated with recheck_model (one model per table)
recheck_model: 9dof
recheck_max: 24               # at most this many front designs re-evaluated with recheck_model (spread along the front)
output: out/codesign          # directory: evaluations.jsonl (the resumable cache), codesign.json, the plots
