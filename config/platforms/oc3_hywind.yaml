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
  pitch_inertia: 4229230000.0   # kg m^2 about the platform CM [ED-OC3]
added_mass:                 # [BMI] hydro_M (WAMIT, infinite frequency), about MSL
  A11: 7759112.0            # kg
  A15: -483140618.0         # kg m (BModes sign: surge-pitch coupling with pitch about +y)
  A55: 3.7936e+10           # kg m^2
  about: msl
hydrodynamics:
  drag_coefficient: 0.6     # [HD-OC3] SimplCd
  added_mass_coefficient: 1.0
  strips: 40
mooring:
  surge_stiffness: 41180.0  # N/m [BMI] K11
  attachment_z: -70.0       # m, fairlead depth [MD-OC3]; reproduces K15 = -2.88e6 vs -2.82e6 N/rad
  vertical_pretension: 1.607e+6  # N, 3 x 535.7 kN [MAP-OC3] (buoyancy - weight = 1.613 MN)
  fairlead_z: -70.0         # m [MD-OC3]
