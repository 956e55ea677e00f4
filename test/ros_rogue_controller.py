"""A controller written from docs/interfaces.md alone (plain rclpy, no fwt import) that
misbehaves on purpose, for the fault tests. It is a real node on the real topics.

usage: python ros_rogue_controller.py MODE K [--ros-args ...]
  MODE nan     answer correctly-shaped commands, pitch = NaN from step K on
  MODE torque  generator torque 1e9 N m (out of range) from step K on
  MODE die     answer steps 0..K-1, then exit (the controller process ends)
  MODE silent  subscribe, never answer
  MODE besteffort  publish /fwt/command best-effort (a QoS the plant's reliable subscription refuses)
  MODE short     from step K on: position has one entry for the two names
  MODE noeffort  from step K on: names generator first, effort has one entry (the generator's)
  MODE dup       from step K on: name lists blade_pitch twice (with different positions)
  MODE nanother  from step K on: position[generator] (an ignored entry) is NaN
  MODE velnan    from step K on: velocity has one NaN entry per name
  MODE vellen    from step K on: velocity has one entry for the two names
  MODE twice   answer every stamp twice: the valid command, then one with pitch + 0.05 rad
  MODE stuck   answer correctly, but ignore the final /fwt/status and leave with code 1 only when stopped
               (a node whose shutdown hangs and ends by its close timeout)
Before step K it sends a constant, valid command (pitch 0.2 rad, torque 43093.55 N m).
"""
import math
import signal
import sys

import rclpy
from rclpy.node import Node
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState

stop = []


def main():
    mode, k_bad = sys.argv[1], int(sys.argv[2])
    rclpy.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGTERM, lambda *a: stop.append(1))
    signal.signal(signal.SIGINT, lambda *a: stop.append(1))
    node = Node('rogue_controller')
    qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
    pub_qos = qos if mode != 'besteffort' else QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)
    pub = node.create_publisher(JointState, '/fwt/command', pub_qos)
    seen = set()
    count = [0]
    last = []

    def on_meas(m):
        t = (m.header.stamp.sec, m.header.stamp.nanosec)
        if t in seen:
            if last and last[0] == t:
                pub.publish(last[1])      # repeated measurement: same answer (contract)
            return
        seen.add(t)
        k = count[0]
        count[0] += 1
        if mode == 'silent' or (mode == 'die' and k >= k_bad):
            if mode == 'die':
                stop.append(1)
            return
        c = JointState()
        c.header.stamp = m.header.stamp
        c.name = ['blade_pitch', 'generator']
        pitch, torque = 0.2, 43093.55
        if k >= k_bad and mode == 'nan':
            pitch = math.nan
        if k >= k_bad and mode == 'torque':
            torque = 1e9
        c.position = [pitch, 0.0]
        c.effort = [0.0, torque]
        if k >= k_bad:
            if mode == 'short':
                c.position = [pitch]
            elif mode == 'noeffort':
                c.name, c.position, c.effort = ['generator', 'blade_pitch'], [0.0, pitch], [torque]
            elif mode == 'dup':
                c.name, c.position, c.effort = ['blade_pitch', 'generator', 'blade_pitch'], [pitch, 0.0, 0.5], \
                    [0.0, torque, 0.0]
            elif mode == 'nanother':
                c.position = [pitch, math.nan]
            elif mode == 'velnan':
                c.velocity = [math.nan, math.nan]
            elif mode == 'vellen':
                c.velocity = [0.0]
        pub.publish(c)
        last[:] = [t, c]
        if mode == 'twice':
            c2 = JointState()
            c2.header.stamp = m.header.stamp
            c2.name = list(c.name)
            c2.position = [pitch + 0.05, 0.0]
            c2.effort = [0.0, torque]
            pub.publish(c2)

    node.create_subscription(JointState, '/fwt/measurement', on_meas, qos)
    try:
        while not stop:
            rclpy.spin_once(node, timeout_sec=0.1)
        if mode == 'die':
            import time
            time.sleep(0.5)           # exit, not crash: the recorder takes the last answers first
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    if mode == 'stuck':
        sys.exit(1)


if __name__ == '__main__':
    main()
