# Spar 3 of Sandner et al. (OMAE 2014), Table 1: R = 6 m, draft 85.7 m, m_FWT = 9.9e6 kg.
# A straight steel cylinder from the keel to the tower base (10 m above MSL), ballasted to float
# with buoyancy equal to weight (no mooring pretension). Mass properties follow the hull mass
# model of config/design_space.yaml (wall thickness, steel and ballast density).
name: spar3
description: "Table 1 spar 3 (R = 6 m, draft 85.7 m)"
hull:
  radius: 6.0               # m, Table 1
  draft: 85.7              # m, Table 1
  top_z: 10.0               # m above MSL, tower base (paper: h_TwrBs = 10 m)
mass_model: hull            # mass properties from the hull mass model (design_space.yaml)
added_mass: strip_theory    # C_M = 1 strip theory about MSL, as every spar (variant table1: Table 1's set)
hydrodynamics:
  drag_coefficient: 0.6     # Morison C_D, Table 1
  added_mass_coefficient: 1.0   # C_M, paper
  strips: 40                # number of Morison strips along the draft
mooring:
  surge_stiffness: 41180.0  # N/m, Table 1 (= OC3 K11)
  attachment_z: system_cm   # the paper applies it at the system CM
  vertical_pretension: 0.0  # N; buoyancy equals weight for the paper's spars
