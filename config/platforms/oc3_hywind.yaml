# OC3-Hywind spar (Jonkman 2010, NREL/TP-500-47535), values from ../shared/reference/model_data.md §2.
name: oc3_hywind
description: "OC3-Hywind spar, 120 m draft, tapered hull"
hull:
  sections:                 # [z_bottom, z_top, d_bottom, d_top] in m [HD-OC3]
    - [-120.0, -12.0, 9.4, 9.4]
    - [-12.0, -4.0, 9.4, 6.5]
    - [-4.0, 10.0, 6.5, 6.5]
mass_model:
  mass: 7466330.0           # kg incl. ballast [ED-OC3] PtfmMass
  cm_z: -89.9155            # m [ED-OC3] PtfmCMzt
  pitch_inertia: 4229230000.0   # kg m^2 about the platform CM, roll = pitch [ED-OC3]
  yaw_inertia: 164230000.0  # kg m^2 about the platform axis [ED-OC3] PtfmYIner
added_mass:                 # [BMI] hydro_M (WAMIT, infinite frequency), about MSL
  A11: 7759112.0            # kg
  A15: -483140618.0         # kg m (BModes sign: surge-pitch coupling with pitch about +y)
  A55: 3.7936e+10           # kg m^2
  A33: 241255.0             # kg, heave [BMI] hydro_M
  about: msl
hydrodynamics:
  drag_coefficient: 0.6     # [HD-OC3] SimplCd
  added_mass_coefficient: 1.0
  end_drag_coefficient: 0.0 # [HD-OC3] AxCd = 0 (axial coefficients of the joints, the keel's joint 1 included):
                            # OC3-Hywind's heave damping is AddBLin B33 below ([RAFT]'s OC3spar.yaml puts
                            # CdEnd = 0.6 on the same hull instead). A33 is the WAMIT value (added_mass.A33)
  strips: 40
  linear_damping:           # [HD-OC3] AddBLin, about the platform reference point (MSL), platform axes
    reference_z: 0.0
    B11: 100000.0           # N/(m/s), surge
    B22: 100000.0           # N/(m/s), sway
    B33: 130000.0           # N/(m/s), heave
    B66: 1.3e+7             # N m/(rad/s), yaw
mooring:                    # Jonkman 2010 eq. 5-3 [BMI] mooring_K about the platform reference point (MSL)
  reference_z: 0.0
  stiffness:
    K11: 41180.0            # N/m
    K22: 41180.0            # N/m
    K33: 11940.0            # N/m
    K44: 3.111e+8           # N m/rad (the [BMI] file adds the platform weight term; not here: gravity is in the EOM)
    K55: 3.111e+8           # N m/rad
    K66: 1.0994e+8          # N m/rad: K66 1.156e7 [BMI] plus the additional yaw stiffness 9.834e7 [HD-OC3] AddCLin(6,6)
    K15: -2.8185e+6         # N/rad: mean of the published K15 = -2.821e6 and K51 = -2.816e6 (a potential needs K symmetric)
    K24: 2.8185e+6          # N/rad: K24 = +2.821e6, K42 = +2.816e6
  vertical_pretension: 1.607e+6  # N, 3 x 535.7 kN [MAP-OC3], downward at the reference point (its pitch
                                 # and roll stiffness is in K44, K55); buoyancy - weight = 1.613 MN
