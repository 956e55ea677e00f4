# fwt output channel -> OpenFAST output channel: the one table behind `fwt simulate --output X.outb|X.out`,
# `fwt export BAG X.outb|X.out` (fwt_compose/openfast_output.py) and docs/openfast.md (test/test_openfast.py
# checks that the page lists exactly these rows).
#
# name, unit: the OpenFAST channel and its unit as OpenFAST's output lists give them
#   [OF] OpenFAST v4 OutListParameters.xlsx, as shipped in openfast_io/FAST_vars_out.py (openfast-io 5.0.0:
#   module[name] = False  # (unit); description); the test checks every name and unit against that file.
# sign: +1 or -1, the OpenFAST sign convention relative to fwt's (fwt_sim/model.py CHANNELS).
# wrap: the OpenFAST channel is an angle wrapped into [0, wrap).
# note: where the two quantities differ beyond units (shown in docs/openfast.md).
# The conversion factor follows from fwt's unit (SI) and the OpenFAST unit (fwt_compose/openfast_output.py
# UNIT_FACTORS: rad -> deg, rad/s -> rpm or deg/s, N -> kN, N m -> kN-m, W -> kW). Every fwt channel not listed
# here is written under its fwt name in its SI unit ("N m" written as "N-m": OpenFAST readers split on blanks).
source: "[OF] OpenFAST v4 output channel lists (openfast_io 5.0.0 FAST_vars_out.py)"
channels:
  time:              {name: Time, unit: s}
  wind:              {name: Wind1VelX, unit: m/s, note: "OpenFAST: the wind at InflowWind's first output point (WindVxiList, usually the hub)"}
  surge:             {name: PtfmSurge, unit: m}
  sway:              {name: PtfmSway, unit: m}
  heave:             {name: PtfmHeave, unit: m}
  roll:              {name: PtfmRoll, unit: deg, note: "fwt: exact z-y-x Tait-Bryan angles; ElastoDyn: its small-angle platform rotation (equal to first order)"}
  pitch:             {name: PtfmPitch, unit: deg, note: "as PtfmRoll"}
  yaw:               {name: PtfmYaw, unit: deg, note: "as PtfmRoll"}
  surge_velocity:    {name: PtfmTVxi, unit: m/s}
  sway_velocity:     {name: PtfmTVyi, unit: m/s}
  heave_velocity:    {name: PtfmTVzi, unit: m/s}
  roll_velocity:     {name: PtfmRVxi, unit: deg/s, note: "fwt: rate of the Tait-Bryan angle; OpenFAST: angular velocity about xi (equal to first order; exact in the 4-DOF model for pitch)"}
  pitch_velocity:    {name: PtfmRVyi, unit: deg/s, note: "as PtfmRVxi"}
  yaw_velocity:      {name: PtfmRVzi, unit: deg/s, note: "as PtfmRVxi"}
  tower_top:         {name: TTDspFA, unit: m, note: "fwt: rigid tower hinged at its base (one mode)"}
  tower_top_ss:      {name: TTDspSS, unit: m, note: "as TTDspFA"}
  tower_top_abs:     {name: YawBrTDxi, unit: m}
  tower_top_abs_y:   {name: YawBrTDyi, unit: m}
  azimuth:           {name: Azimuth, unit: deg, wrap: 360.0, note: "fwt's rotor is axisymmetric: its zero is the rotor angle at t = 0, not blade 1 up"}
  rotor_speed:       {name: RotSpeed, unit: rpm}
  gen_speed:         {name: GenSpeed, unit: rpm}
  blade_pitch:       {name: BldPitch1, unit: deg, note: "fwt: collective pitch (all three blades)"}
  gen_torque:        {name: GenTq, unit: kN-m}
  gen_power:         {name: GenPwr, unit: kW}
  thrust:            {name: RotThrust, unit: kN, note: "fwt: aerodynamic rotor thrust (rigid rotor); OpenFAST's low-speed-shaft force also carries the rotor's weight and inertia along the tilted shaft (AeroDyn's RtAeroFxh is the aerodynamic part)"}
  aero_torque:       {name: RtAeroMxh, unit: N-m}
  aero_power:        {name: RtAeroPwr, unit: W}
  v_rel:             {name: RtVAvgxh, unit: m/s, note: "fwt: rotor-effective wind minus the hub's motion along the rotor axis"}
  tsr:               {name: RtTSR, unit: '-'}
  cp:                {name: RtAeroCp, unit: '-'}
  ct:                {name: RtAeroCt, unit: '-'}
  tower_base_moment: {name: TwrBsMyt, unit: kN-m}
  tower_base_moment_ss: {name: TwrBsMxt, unit: kN-m, sign: -1, note: "OpenFAST: moment about xt, negative for a tower top displaced to +y; fwt: positive for +y"}
#: inputs of the run written beside the outputs (not channels of fwt's CSV): the wave elevation of the sea
#: state at the platform reference point (x = 0), when the run has waves
inputs:
  wave_elevation:    {name: Wave1Elev, unit: m, fwt_unit: m, note: "fwt: first-order (linear) waves at x = 0; written when the run has waves"}
