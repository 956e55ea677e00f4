# Parameters of the `controller_discon` node (a Bladed-style DISCON library, ROSCO by default).
/**/controller_discon:   # this node in any namespace (default /fwt)
  ros__parameters:
    scenario: default          # duration, dt and gearbox ratio; the library has its own parameter file
    discon_lib: ''             # '' = ROSCO's libdiscon.so from the rosco wheel (bash setup.sh installs it)
    discon_in: ''              # '' = ROSCO's NREL-5MW DISCON.IN; config/discon/DISCON_spar*.IN for the spars
    work_dir: ''               # where the library writes its files ('' = a temporary directory)
    min_command_subscribers: 1
    startup_timeout: 30.0
    plant_timeout: 3.0         # s without any message from the plant -> exit 1 (0 = never)
    exit_on_plant_end: true
