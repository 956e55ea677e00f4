#!/usr/bin/env python3
"""A complete fwt controller written from docs/interfaces.md alone: plain rclpy, no fwt import.

    python examples/pi_controller.py [--ros-args -p kp:=0.006 -p Ti:=7.0]
    fwt run --controller-cmd "python examples/pi_controller.py"       # hosted by fwt run
    fwt run --controller external                                     # then start it yourself

Control law (NREL 5-MW, SI units, generator side):
* generator torque: below rated the optimal-tip-speed-ratio law T = K·ω² (K = 2.332287 N m/(rad/s)²),
  capped at the rated torque 43 093.55 N m, which holds above rated (constant torque);
* collective pitch: PI on the generator-speed error, θ = kp·e + (kp/Ti)·∫e dt, gain-scheduled with
  1/(1 + θ/θ_K) (θ_K = 0.11 rad), clipped to [0, 90°] with anti-windup, rate-limited to 8°/s.
  Defaults are the OC3-Hywind detuned gains (kp = 0.006275604 s, Ti = 7 s), stable on the spars.
* the speed is low-pass filtered (0.25 Hz) as DISCON does.

It answers each /fwt/measurement stamp exactly once (a repeated stamp gets the same answer),
takes its dt from the stamps, and exits 0 on the plant's final /fwt/status or on SIGINT/SIGTERM.
"""
import json
import math
import signal
import sys

import rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from sensor_msgs.msg import JointState
from std_msgs.msg import String

STEP = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)
LATCHED = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.TRANSIENT_LOCAL)

RATED_SPEED = 122.9096        # rad/s, generator
RATED_TORQUE = 43093.55       # N m, generator
K_OPT = 2.332287              # N m/(rad/s)^2
THETA_K = 0.1099965           # rad
PITCH_MAX, PITCH_RATE = math.pi / 2, math.radians(8.0)
CORNER = 1.570796             # rad/s


class PIController(Node):
    def __init__(self):
        # relative topic names in the namespace /fwt (fwt run --namespace NS starts it with -r __ns:=/NS)
        super().__init__('pi_controller', namespace='fwt')
        self.kp = self.declare_parameter('kp', 0.006275604).value      # s
        self.Ti = self.declare_parameter('Ti', 7.0).value               # s
        self.pub = self.create_publisher(JointState, 'command', STEP)
        self.create_subscription(JointState, 'measurement', self.on_measurement, STEP)
        self.create_subscription(String, 'status', self.on_status, LATCHED)
        self.last_stamp = None
        self.last_cmd = None
        self.t_prev = None
        self.done = False

    def on_status(self, msg):
        if json.loads(msg.data).get('state') in ('done', 'error', 'stopped'):
            self.done = True

    def on_measurement(self, m):
        stamp = (m.header.stamp.sec, m.header.stamp.nanosec)
        if stamp == self.last_stamp:            # repeated measurement: same answer, never step twice
            self.pub.publish(self.last_cmd)
            return
        j = {n: i for i, n in enumerate(m.name)}
        w = m.velocity[j['generator']]          # generator speed, rad/s
        theta = m.position[j['blade_pitch']]    # applied pitch, rad
        t = stamp[0] + 1e-9 * stamp[1]
        if self.t_prev is None:                 # first measurement: start in steady state
            self.wf, self.theta, self.torque = w, theta, m.effort[j['generator']]
            gk = 1.0 / (1.0 + theta / THETA_K)
            self.integral = theta / (gk * self.kp / self.Ti) if self.kp > 0 else 0.0
            dt = 0.0
        else:
            dt = t - self.t_prev
        self.t_prev = t
        a = math.exp(-dt * CORNER)
        self.wf = (1 - a) * w + a * self.wf
        # torque: k*w^2 below rated, rated torque above (valid in every region)
        torque = min(K_OPT * self.wf ** 2, RATED_TORQUE) if self.theta < math.radians(1.0) else RATED_TORQUE
        # pitch: gain-scheduled PI with anti-windup and rate limit
        gk = 1.0 / (1.0 + self.theta / THETA_K)
        ki = self.kp / self.Ti
        e = self.wf - RATED_SPEED
        self.integral = min(max(self.integral + e * dt, 0.0), PITCH_MAX / (gk * ki))
        cmd = min(max(gk * (self.kp * e + ki * self.integral), 0.0), PITCH_MAX)
        if dt > 0:
            cmd = min(max(cmd, self.theta - PITCH_RATE * dt), self.theta + PITCH_RATE * dt)
        self.theta = cmd
        c = JointState()
        c.header.stamp = m.header.stamp         # answer with the measurement's stamp
        c.name = ['blade_pitch', 'generator']
        c.position = [cmd, 0.0]                 # pitch demand, rad
        c.effort = [0.0, torque]                # generator torque demand, N m
        self.pub.publish(c)
        self.last_stamp, self.last_cmd = stamp, c


def main():
    rclpy.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = []
    signal.signal(signal.SIGINT, lambda *a: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *a: stop.append(1))
    node = PIController()
    try:
        while not stop and not node.done:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
