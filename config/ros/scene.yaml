# Drawing sizes and colours of the 3-D view (fwt_compose/scene.py: /fwt/markers, /tf). Drawing only: the
# physics never reads this file. The positions (hull sections, tower base and length, tower-top to hub
# offset, shaft tilt, rotor radius) come from the scenario's platform and turbine files, not from here.
hub_radius: 1.5            # m, NREL 5-MW hub diameter 3 m (Jonkman et al. 2009, NREL/TP-500-38060, Table 1-1)
blade_chord: 3.5           # m, drawn blade width: the 5-MW blade's root chord 3.542 m (same report, Table 2-1)
blade_thickness: 0.8       # m, drawn blade depth (drawing size; the root is a 3.5 m cylinder, the tip is thin)
nacelle:                   # m, drawn box from the hub back along the shaft; drawing size: the 5-MW report gives
  length: 14.0             #   only the nacelle mass (240 t, Table 1-1), so this box is sized by eye to the
  width: 5.0               #   rotor apex 5 m upwind of the tower axis (turbine rna.hub_x) and a ~4 m tower top
  height: 5.0
colours:                   # RGBA in [0, 1]
  hull: [0.85, 0.55, 0.10, 1.0]
  tower: [0.85, 0.85, 0.85, 1.0]
  nacelle: [0.95, 0.95, 0.95, 1.0]
  hub: [0.60, 0.60, 0.65, 1.0]
  blade: [0.92, 0.92, 0.92, 1.0]
