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
  end_drag_coefficient: 0.6 # C_d,end of the keel's axial drag 0.5 rho C_d,end pi a^2 |w| w (heave): [RAFT]
                            # CdEnd (designs/OC3spar.yaml; the default of raft/raft_member.py); the paper
                            # has none (its model has no heave). docs/model.md §8
  # end_added_mass_coefficient not set: A33 stays the circular-disc value (8/3) rho a^3 = 590,400 kg
  # (fwt_sim/platform.py). [RAFT]'s CaEnd = 0.6, rho 0.6 (2/3) pi a^3 = 278,219 kg, would also move the
  # 4-DOF results (A33 enters its surge inertia as A33 sin^2(pitch)); docs/model.md §8
  strips: 40                # number of Morison strips along the draft
mooring:                    # linear 6x6 stiffness about the system CM (fwt_sim/platform.py; docs/model.md §6)
  reference_z: system_cm    # the paper applies c11 at the system CM
  stiffness:
    K11: 41180.0            # N/m, surge, Table 1 (= OC3 K11)
    K22: 41180.0            # N/m, sway: axisymmetric mooring, as surge
    # K33 = 0: no heave mooring stiffness, as the paper (its mooring is the surge spring c11); the OC3
    # lines give 11,940 N/m [BMI], 2-4 % of these spars' waterplane stiffness rho g A_wp = 0.51-1.14 MN/m
    K66: 1.0994e+8          # N m/rad, yaw: the OC3 lines' K66 1.156e7 [BMI] plus the delta-line yaw
                            # stiffness 9.834e7 [HD-OC3] AddCLin(6,6); a spar has no hydrostatic yaw restoring
    # K44 = K55 = 0: no rotational mooring stiffness about the system CM (the paper's pitch restoring is
    # hydrostatic only, eq. 1-2; roll the same by axisymmetry)
  vertical_pretension: 0.0  # N; buoyancy equals weight for the paper's spars
