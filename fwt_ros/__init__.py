"""fwt_ros: the ROS 2 nodes of fwt (environment, plant, controller, controller_nacelle_feedback,
controller_discon, recorder, player): thin adapters that receive, call the layers below and publish;
`topics` holds the contract of docs/interfaces.md, `bag` reads and recovers rosbag2 files without rclpy.

The nodes layer: may import fwt_compose, fwt_sim, fwt_env, fwt_controller and fwt_config, never the
studies or the command line. Importing this package does not import rclpy: the nodes import it when they
start.
"""
