# Spar 1 in IEC class A turbulence at 16 m/s with the Table 3 sea state, 1 h.
name: turbulent
description: "Spar 1, IEC class A turbulence at 16 m/s, JONSWAP Hs 4.3 m Tp 13.5 s, 1 h"
platform: spar1
controller: {file: nrel5mw_oc3, kind: baseline, dt: 0.05}
wind: {type: turbulent, mean: 16.0, class: A, seed: 1, duration: 3660.0, dt: 0.05}
waves: {type: jonswap, Hs: 4.3, Tp: 13.5, seed: 1}   # water depth: the turbine file's (320 m)
duration: 3600.0
output: out/{name}.csv
