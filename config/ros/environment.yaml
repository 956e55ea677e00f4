# Parameters of the `environment` node (wind, and wave elevation if the scenario has waves).
/**/environment:   # this node in any namespace (default /fwt)
  ros__parameters:
    scenario: default
    duration: 0.0              # s; 0 = the scenario's duration
    lookahead: 10.0            # s of samples published ahead of the latest /clock
    startup_timeout: 30.0
    poll_period: 0.01          # s of wall time between looks at /clock (keeps the node off the critical path)
    exit_on_plant_end: true
