"""ROS 2 node graph of fwt: thin adapters around fwt_sim.plant.Plant, the fwt_controller
controllers and the fwt_env inputs (docs/interfaces.md has the topic contract).

Importing this package does not import rclpy: fwt_ros.topics holds the contract as plain
constants, the nodes import rclpy when they start.
"""
