# Extreme operating gust at 16 m/s (IEC class IA) on spar 1, still water (paper Fig. 9).
name: eog
description: "Spar 1, EOG at 16 m/s starting at 600 s, OC3 gains"
platform: spar1
controller: {file: nrel5mw_oc3, kind: baseline, dt: 0.05}
wind: {type: eog, mean: 16.0, class: A, turbine_class: I, start_time: 600.0}
duration: 900.0
output: out/{name}.csv
