# NREL 5-MW reference turbine on the OC3-Hywind tower.
# SI units throughout (REP-103). Sources are the keys of ../shared/reference/model_data.md.
environment:
  gravity: 9.80665          # m/s^2, [FST-OC3]
  air_density: 1.225        # kg/m^3, IEC standard air
  water_density: 1025.0     # kg/m^3, [FST-OC3]
  water_depth: 320.0        # m, [FST-OC3] WtrDpth
rotor:
  radius: 63.0              # m, TipRad [ED-OC3]
  table: ../rotor/Cp_Ct_Cq.NREL5MW.txt   # ROSCO rotor table [ROSCO-Cp22]
  drivetrain_inertia: 4.3784e7  # kg m^2 on the low-speed shaft, J_R + 97^2 J_G [SWE-NMPC]
  generator_inertia: 534.116    # kg m^2 on the HSS, GenIner [ED-OC3]; the rotor's own J_R follows as
                                # drivetrain_inertia - 97^2 J_G = 3.8759e7 kg m^2 (report value, [SWE-SLOW])
  gearbox_ratio: 97.0       # GBRatio [ED-OC3]
  generator_efficiency: 0.944   # GenEff [SrvD-OC3]
  interpolation: linear     # bilinear on the table, as the paper; 'cubic' = bicubic spline sampled
  refine: 8                 # ... on a grid 8x finer (used with interpolation: cubic)
rna:
  mass: 349389.8            # kg, tower-top mass [ED-sum] (rotor 109389.8 + nacelle 240000)
  cm_x: -0.414              # m, RNA CM upwind of the tower axis [BMI] cm_loc
  cm_z: 1.967               # m, RNA CM above the tower top [BMI] cm_axial
  pitch_inertia: 2.353e7    # kg m^2 about the RNA CM [BMI] Iyy
  roll_inertia: 4.370e7     # kg m^2 about the RNA CM [BMI] Ixx (the rotor's spin inertia included, as a rigid body)
  yaw_inertia: 2.542e7      # kg m^2 about the RNA CM [BMI] Izz
  product_xz: -1.169e6      # kg m^2, inertia-tensor entry I_xz (x downwind, z up): |I_zx| [BMI]; the sign from
                            # the 5-deg tilted rotor, (I_polar - I_diam) e_x e_z = -1.7e6, hand estimate
  shaft_tilt: 0.0872665     # rad, 5 deg, rotor axis tilted up toward the (upwind) hub [ED-OC3] ShftTilt
  hub_x: -5.0000            # m, rotor apex: -OverHang*cos(5 deg) = -5.0191*0.99619 [ED-OC3]
  hub_z: 2.4000             # m, above tower top: Twr2Shft + OverHang*sin(5 deg) = 1.96256 + 0.43745 [ED-OC3]
tower:
  base_z: 10.0              # m above MSL [ED-OC3] TowerBsHt
  top_z: 87.6               # m above MSL [ED-OC3] TowerHt
  base_diameter: 6.5        # m [RAFT]
  top_diameter: 3.87        # m [RAFT]
  base_thickness: 0.027     # m [RAFT]
  top_thickness: 0.019      # m [RAFT]
  density: 8500.0           # kg/m^3, steel plus paint/flanges [RAFT] rho_shell
  youngs_modulus: 2.10e11   # Pa; with the RAFT geometry this reproduces the [BMI] EI at base and top to 0.5 %
  damping_ratio: 0.01       # -, first fore-aft mode, 1 % [ED-on] TwrFADmp
