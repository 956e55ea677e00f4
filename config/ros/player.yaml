# Parameters of the `player` node (replays recorded inputs in step with the plant's clock).
/**/player:   # this node in any namespace (default /fwt)
  ros__parameters:
    bag: out/bags/run          # a bag recorded by fwt run
    topics: ['/fwt/wind']      # input topics to replay (/fwt/wind, /fwt/wave_elevation)
    duration: 0.0              # s; if > 0 the bag must cover it
    lookahead: 10.0            # s
    startup_timeout: 30.0
    poll_period: 0.01          # s of wall time between looks at /clock (keeps the node off the critical path)
    exit_on_plant_end: true
