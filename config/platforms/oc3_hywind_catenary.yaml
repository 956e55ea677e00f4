# OC3-Hywind spar (Jonkman 2010, NREL/TP-500-47535), values from ../shared/reference/model_data.md §2.
name: oc3_hywind_catenary
description: "OC3-Hywind spar, 120 m draft, tapered hull; catenary mooring lines (MAP++ file of the OpenFAST regression test)"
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
mooring:                    # three catenary lines [MAP-OC3]: NRELOffshrBsline5MW_OC3Hywind_MAP.dat of OpenFAST's r-test
  model: catenary           # (5MW_OC3Spar_DLL_WTurb_WavesIrr; = Jonkman 2010 Table 3-2): line type Material (Diam,
                            # MassDenInAir, EA, CB), node 1 fix (anchor at 853.87 m, depth 320 m [HD-OC3] WtrDpth),
                            # node 2 Vessel (fairlead 5.2 m, z = -70 m), UnstrLen 902.2 m, "repeat 240 120"
  lines:
    - {anchor: [853.87, 0.0, -320.0], fairlead: [5.2, 0.0, -70.0], length: 902.2, diameter: 0.09,
       mass_per_length: 77.7066, EA: 384.243e+6, seabed_friction: 0.001}
    - {anchor: [-426.935, -739.47311, -320.0], fairlead: [-2.6, -4.50333, -70.0], length: 902.2, diameter: 0.09,
       mass_per_length: 77.7066, EA: 384.243e+6, seabed_friction: 0.001}
    - {anchor: [-426.935, 739.47311, -320.0], fairlead: [-2.6, 4.50333, -70.0], length: 902.2, diameter: 0.09,
       mass_per_length: 77.7066, EA: 384.243e+6, seabed_friction: 0.001}
  reference_z: 0.0          # the delta connection's additional yaw stiffness, which the lines alone lack:
  stiffness:                # [HD-OC3] AddCLin(6,6), about the platform reference point (MSL)
    K66: 9.834e+7           # N m/rad
