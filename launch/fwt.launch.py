"""The fwt node graph for a full ROS 2 install: the same graph as `fwt run`.

    ros2 launch fwt fwt.launch.py scenario:=default controller:=baseline bag:=out/bags/run1
    ros2 launch fwt fwt.launch.py controller:=discon discon_in:=$(ros2 pkg prefix fwt)/share/fwt/config/discon/DISCON_spar.IN
    ros2 launch fwt fwt.launch.py controller:=external       # start your own controller node

Launch arguments: scenario (YAML path or shipped name), controller (baseline | nacelle_feedback | discon |
external), bag ('' = no recording), storage (mcap | sqlite3), real_time_factor (0 = lockstep),
discon_lib / discon_in ('' = ROSCO from the rosco wheel). Every node also reads its defaults from
share/fwt/config/ros/<node>.yaml. Set ROS_DOMAIN_ID and ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST yourself
(fwt run does both, and picks a free domain). The `launch` and `launch_ros` packages are not on PyPI, so
the test suite only checks that this file compiles and that what it names exists
(test/test_ros_launch.py), and that its nodes and parameters are those of `fwt run`'s graph spec
(fwt_studies/graph_spec.py: launch_nodes; test/test_graph_spec.py).
"""
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, OpaqueFunction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

from fwt_studies.graph_spec import launch_nodes

#: controller launch argument -> executable (None: none is started); the same mapping as `fwt run`'s
#: (fwt_studies.graph_spec.CONTROLLERS, checked by test/test_graph_spec.py)
CONTROLLERS = {'baseline': 'controller', 'nacelle_feedback': 'controller_nacelle_feedback',
               'discon': 'controller_discon', 'external': None}


def _graph(context):
    """The nodes of `fwt run`'s graph spec, in its start order, each with its config/ros/<executable>.yaml
    and the parameters the spec gives it (fwt_studies.graph_spec.launch_nodes)."""
    share = get_package_share_directory('fwt')
    arg = {k: LaunchConfiguration(k).perform(context) for k in
           ('scenario', 'controller', 'bag', 'storage', 'real_time_factor', 'discon_lib', 'discon_in')}
    if arg['controller'] not in CONTROLLERS:
        raise RuntimeError(f"controller: '{arg['controller']}' is not one of {', '.join(CONTROLLERS)}")
    nodes = launch_nodes(arg['controller'], arg['scenario'], arg['bag'], arg['storage'],
                         float(arg['real_time_factor']), arg['discon_lib'], arg['discon_in'])
    return [Node(package='fwt', executable=exe, name=exe, namespace='fwt', output='screen',
                 parameters=[os.path.join(share, 'config', 'ros', f'{exe}.yaml'), params])
            for exe, params in nodes]


def generate_launch_description():
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='default', description='scenario YAML or shipped name'),
        DeclareLaunchArgument('controller', default_value='baseline',
                              description='baseline | nacelle_feedback | discon | external'),
        DeclareLaunchArgument('bag', default_value='', description="bag directory to create ('' = no bag)"),
        DeclareLaunchArgument('storage', default_value='mcap', description='mcap | sqlite3'),
        DeclareLaunchArgument('real_time_factor', default_value='0.0', description='0 = lockstep'),
        DeclareLaunchArgument('discon_lib', default_value='', description="'' = ROSCO libdiscon.so"),
        DeclareLaunchArgument('discon_in', default_value='', description="'' = ROSCO NREL-5MW DISCON.IN"),
        OpaqueFunction(function=_graph),
    ])
