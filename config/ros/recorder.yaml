# Parameters of the `recorder` node (rosbag2 bag written with rosbags).
/**/recorder:   # this node in any namespace (default /fwt)
  ros__parameters:
    bag: out/bags/run          # bag directory to create (must not exist)
    storage: mcap              # mcap | sqlite3
    flush_period: 1.0          # s of wall time between chunk flushes / commits (crash safety)
    drain_time: 0.5            # s without messages after the plant's final status before closing
    exit_on_plant_end: true
    # topics: [...]            # default: /clock and every /fwt topic (docs/interfaces.md)
    # require: [...]           # topics that need a publisher before /fwt/recorder/ready
