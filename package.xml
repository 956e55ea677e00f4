<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>fwt</name>
  <version>0.1.0</version>
  <description>Floating wind turbine simulator and design toolkit: the reduced nonlinear spar model of
    Sandner et al. (OMAE 2014), the NREL 5-MW baseline controller, wind and wave inputs, and ROS 2 nodes
    that run them on a simulated clock.</description>
  <maintainer email="fwt@example.org">fwt developers</maintainer>
  <license>Apache-2.0</license>

  <!-- Every run-time dependency of the nodes and the fwt command (issue 20.3); requirements.txt pins the
       versions. rosdep keys where one exists; the others are pip packages, named in a comment. -->
  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>      <!-- /diagnostics -->
  <exec_depend>rmw_fastrtps_cpp</exec_depend>     <!-- the RMW fwt is tested with (the discovery profile is Fast DDS XML) -->
  <exec_depend>ament_index_python</exec_depend>
  <!-- launch/fwt.launch.py only (not on PyPI; a full ROS 2 install has them) -->
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-scipy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-jinja2</exec_depend>       <!-- fwt paper: the report -->
  <exec_depend>python3-numba</exec_depend>        <!-- every node: the plant model and the controller kernels -->
  <exec_depend>python3-llvmlite</exec_depend>     <!-- numba's LLVM binding: fwt_config.jitcache loads cached kernels -->
  <exec_depend>python3-matplotlib</exec_depend>   <!-- fwt analyze / compare / studies: the plots -->
  <exec_depend>python3-sympy</exec_depend>        <!-- fwt_sim.derive: regenerating the equations of motion -->
  <!-- No rosdep key (pip install them, versions in requirements.txt):
       rosbags==0.11.9   the recorder, the player and every bag reader (fwt analyze, compare, recover-bag)
       rosco==2.10.6     the controller_discon node's default DISCON library (pip install - -no-deps rosco)
       control==0.10.2   fwt linear and the frequency-domain studies
       rainflow==3.2.0   the fatigue study
       distributed==2026.11.0 (with dask) the parallel sweeps
       weio==2.0.0       fwt simulate - -output X.outb and fwt export: OpenFAST binary output (pip install - -no-deps)
       foxglove-sdk==0.30.3  fwt run - -foxglove: the live view's WebSocket server (import foxglove)
       orjson==3.13.0    fwt simulate: the exact CSV writer
       pymoo==0.6.2      fwt codesign: NSGA-II
       moorpy==1.3.0     platforms with a catenary mooring: the line tables
       gymnasium==1.4.0  fwt_learn: the learning environment
       capytaine==3.0.0  fwt import-openfast: the panel-method added mass of a deck without its WAMIT file (pip install
                         - -no-deps; its imports xarray==2026.9.0, rich==15.0.0, and threadpoolctl==3.8.0) -->
  <exec_depend>visualization_msgs</exec_depend>   <!-- /fwt/markers (the 3-D view) -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
