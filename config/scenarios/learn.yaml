# Episodes of the learning environment (fwt_learn, docs/learning.md): spar 1 in IEC class A turbulence at 16 m/s
# with the Table 3 sea state, 10 min. The environment draws the wind and wave seeds of each episode from its
# reset seed; initial_wind fixes the steady initial state at the mean wind (solved once, then cached), so a
# reset costs the wind record and the first wave chunk only.
name: learn
description: "Spar 1, IEC class A turbulence at 16 m/s, JONSWAP Hs 4.3 m Tp 13.5 s, 10 min (learning episodes)"
platform: spar1
controller: {file: nrel5mw_oc3, kind: baseline, dt: 0.05}
wind: {type: turbulent, mean: 16.0, class: A, seed: 1, duration: 660.0, dt: 0.05}
waves: {type: jonswap, Hs: 4.3, Tp: 13.5, seed: 1}   # Table 3; water depth: the turbine file's (320 m)
duration: 600.0
initial_wind: 16.0          # m/s: the mean wind (a turbulent record's first sample differs by seed)
output: out/{name}.csv
