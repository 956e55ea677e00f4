# Parameters of the `plant` node (ros2 run fwt plant --ros-args --params-file plant.yaml).
# SI units. Every node of a run must use the same scenario.
/**/plant:   # this node in any namespace (default /fwt)
  ros__parameters:
    scenario: default          # scenario YAML path or shipped name (config/scenarios/)
    duration: 0.0              # s; 0 = the scenario's duration
    real_time_factor: 0.0      # 0 = lockstep (as fast as possible); > 0 = wall-clock pacing, zero-order hold
    command_timeout: 10.0      # s of wall time without the awaited /fwt/command (or /fwt/wind) -> error, stop
    startup_timeout: 30.0      # s to wait for the inputs, a controller and (optionally) the recorder
    wait_for_recorder: false   # start only after /fwt/recorder/ready
    pitch_min: -1.5707963267948966   # rad, accepted /fwt/command blade pitch range
    pitch_max: 1.5707963267948966
    torque_min: -1000000.0     # N m (HSS), accepted /fwt/command generator torque range
    torque_max: 1000000.0
    progress_period: 0.0       # s of wall time between PROGRESS lines on stdout (0 = none)
    publish_loads: true        # /fwt/rotor_loads and /fwt/tower_base_loads
    stop_reason_file: ''       # the launcher writes why it stops the plant there (a node died): final status 'error'
