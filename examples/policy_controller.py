#!/usr/bin/env python3
"""A learned policy as a controller node: loads a policy file (fwt_learn.policy) and answers /fwt/measurement.

    fwt run learn --controller-cmd ".venv/bin/python examples/policy_controller.py out/policy.npz"

It runs the environment's step outside the environment (fwt_learn.policy.PolicyController): the observation
from the measurement (generator speed, applied pitch and torque, nacelle fore-aft velocity and acceleration),
the policy's residual on the baseline PI's pitch (the same compiled controller kernel), the actuator limits of
the controller file. The controller file is the policy's (saved in it) unless --controller names another.
A policy file that does not load stops the node before it joins the graph, with the reason (exit code 2).

Contract (docs/interfaces.md): one /fwt/command per /fwt/measurement stamp, same stamp, a repeated stamp gets
the same answer; exits 0 on the plant's final /fwt/status or on SIGINT/SIGTERM.
"""
import argparse
import json
import signal
import sys


def parse(argv):
    ap = argparse.ArgumentParser(description='run a fwt_learn policy file as the controller of fwt run')
    ap.add_argument('policy', help='policy file (.npz, fwt_learn.policy.LinearPolicy.save)')
    ap.add_argument('--controller', help="controller file of the baseline under the residual (default: the policy's)")
    args, _ros = ap.parse_known_args(argv)          # fwt run appends --ros-args --params-file ...
    return args


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    args = parse(argv)
    from fwt_config.schema import ConfigError, resolve_named
    from fwt_controller.baseline import load_controller_params
    from fwt_learn.policy import LinearPolicy, PolicyController, PolicyError
    try:
        policy = LinearPolicy.load(args.policy)
        params = load_controller_params(resolve_named(args.controller or policy.controller, 'controller',
                                                      'controller'))
    except (PolicyError, ConfigError) as exc:
        print(f'policy_controller: {exc}', file=sys.stderr)
        return 2
    ctl = PolicyController(policy, params)

    import rclpy
    from rclpy.node import Node
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.signals import SignalHandlerOptions
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String
    step_qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
    latched = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

    class PolicyNode(Node):
        def __init__(self):
            super().__init__('policy_controller')
            self.pub = self.create_publisher(JointState, '/fwt/command', step_qos)
            self.create_subscription(JointState, '/fwt/measurement', self.on_measurement, step_qos)
            self.create_subscription(String, '/fwt/status', self.on_status, latched)
            self.last_stamp, self.last_cmd, self.done = None, None, False
            self.get_logger().info(f'policy {args.policy}: {policy.note}')

        def on_status(self, msg):
            if json.loads(msg.data).get('state') in ('done', 'error', 'stopped'):
                self.done = True

        def on_measurement(self, m):
            stamp = (m.header.stamp.sec, m.header.stamp.nanosec)
            if stamp == self.last_stamp:            # a repeated measurement: the same answer, never a second step
                self.pub.publish(self.last_cmd)
                return
            j = {n: i for i, n in enumerate(m.name)}
            pitch, torque = ctl.command(m.velocity[j['generator']], m.position[j['blade_pitch']],
                                        m.effort[j['generator']], m.velocity[j['nacelle_fore_aft']],
                                        m.position[j['nacelle_fore_aft_acceleration']])
            c = JointState()
            c.header.stamp = m.header.stamp
            c.name = ['blade_pitch', 'generator']
            c.position = [pitch, 0.0]
            c.effort = [0.0, torque]
            self.pub.publish(c)
            self.last_stamp, self.last_cmd = stamp, c

    rclpy.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = []
    signal.signal(signal.SIGINT, lambda *a: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *a: stop.append(1))
    node = PolicyNode()
    try:
        while not stop and not node.done:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
