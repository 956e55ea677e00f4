# Final comparison of the spars under turbulent wind and irregular waves (paper Fig. 10, Table 3).
# The paper uses its 9-DOF model; fwt runs the planar 4-DOF model with Morison drag and inertia.
spars: [spar1, spar2, spar3]
turbulence_class: A          # IEC 61400-1 ed. 3, paper: class A
sea_states:                  # Table 3, western North Sea
  - {wind: 16.0, Hs: 4.3, Tp: 13.5}   # m/s, m, s
  - {wind: 18.0, Hs: 4.7, Tp: 15.1}
  - {wind: 20.0, Hs: 5.1, Tp: 14.0}
duration: 3600.0             # s per simulation (paper: 1 h)
transient: 60.0              # s discarded before statistics
seeds: [1]                   # wind and wave seeds (same seed for every spar: same disturbance)
wohler_exponent: 4.0         # steel tower
gains: {}                    # per spar {kp: .., Ti: ..}; empty: the OC3 gains for all
variant:                      # model variant, the same for every spar (fwt_sim/variant.py)
  model: 4dof                 # degrees of freedom
  added_mass: platform        # as the platform files say (strip theory, C_M = 1); table1: the paper's Table 1 set
