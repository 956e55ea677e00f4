# Parameters of the `recorder` node (rosbag2 bag written with rosbags).
/**/recorder:   # this node in any namespace (default /fwt)
  ros__parameters:
    bag: out/bags/run          # bag directory to create (must not exist)
    storage: mcap              # mcap | sqlite3
    flush_period: 1.0          # s of wall time between chunk flushes / commits (crash safety)
    drain_time: 0.5            # s without messages after the plant's final status before closing
    exit_on_plant_end: true
    scene: true                # write the 3-D view (/tf, /tf_static, /fwt/platform_pose, /fwt/markers; docs/interfaces.md)
    scene_period: 0.1          # s of wall time between scene batches (DDS gets the latest pose and markers of each)
    foxglove_port: -1          # Foxglove WebSocket live view on foxglove_host:port (-1: none, 0: any free port)
    foxglove_host: 127.0.0.1   # loopback only
    foxglove_rate: 50.0        # Hz of wall time: most messages per topic sent live
    # topics: [...]            # default: /clock and every /fwt topic (docs/interfaces.md)
    # require: [...]           # topics that need a publisher before /fwt/recorder/ready
