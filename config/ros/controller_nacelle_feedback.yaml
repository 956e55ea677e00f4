# Parameters of the `controller_nacelle_feedback` node (PI + k_nv * nacelle velocity, fwt_controller.floating_feedback).
/**/controller_nacelle_feedback:   # this node in any namespace (default /fwt)
  ros__parameters:
    scenario: default          # controller.k_nv of the scenario (or of the controller file) sets the gain
    min_command_subscribers: 1
    startup_timeout: 30.0
    exit_on_plant_end: true
