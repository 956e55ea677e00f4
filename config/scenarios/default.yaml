# Built-in default: spar 1 of Table 1 at 16 m/s steady wind for 10 min, OC3 controller.
name: default
description: "Spar 1 (Table 1), 16 m/s, 10 min, OC3-Hywind baseline controller"
turbine: nrel5mw
platform: spar1
controller:
  file: nrel5mw_oc3         # config/controller/nrel5mw_oc3.yaml
  kind: baseline
  dt: 0.05                  # s, 20 Hz
wind: {type: step, speed: 16.0, step: 1.0, time: 100.0}   # m/s, a 1 m/s step at 100 s
duration: 600.0             # s
substeps: 2                 # RK4 steps per control step (25 ms)
initial: steady
output: out/{name}.csv
