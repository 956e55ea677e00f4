# Parameters of the `controller` node (baseline gain-scheduled PI, fwt_controller.baseline).
/**/controller:   # this node in any namespace (default /fwt)
  ros__parameters:
    scenario: default          # the controller block of this scenario gives file, gains and dt
    kind: baseline             # baseline | nacelle_feedback
    min_command_subscribers: 1 # wait for this many /fwt/command subscribers (2 with a recorder)
    startup_timeout: 30.0      # s
    exit_on_plant_end: true    # exit when /fwt/status reports done, error or stopped
