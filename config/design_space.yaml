# Design space of spar hulls with equal hydrostatic stiffness (paper Fig. 1, eq. 1-2).
turbine: nrel5mw
# Hull mass model (not published in the paper; chosen so that Table 1 is reproduced:
# drafts 138.5 / 105.8 / 85.7 m at C55 = 1.4e9 N m/rad to 0.4 %, see docs/model.md).
hull_mass_model:
  wall_thickness: 0.06      # m, steel wall and end caps
  steel_density: 7850.0     # kg/m^3
  ballast_density: 2500.0   # kg/m^3, e.g. heavy concrete / olivine ballast
target_C55: 1.4e+9          # N m/rad, paper
radius: {min: 4.0, max: 6.0, count: 21}   # m, Fig. 1 range
top_z: 10.0                 # m above MSL, tower base
added_mass_coefficient: 1.0 # C_M for the added inertia of eq. 2
