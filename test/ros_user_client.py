"""A ROS user's own rclpy client beside a running fwt graph (issue 20.2 and 20.10), as `ros2 param describe/set`
and a `use_sim_time` controller would be (ros2cli is not on PyPI). Prints one JSON line at the end.

* a node with use_sim_time:=true (rclpy's TimeSource subscribes /clock) that subscribes /fwt/measurement:
  in each measurement callback it compares now() with the measurement's stamp (/clock(t_k) must come
  first, so now() >= t_k);
* at /clock >= T1 s: DescribeParameters of kp and Ti on /fwt/controller (their floating_point_range), and
  SetParameters Ti := INT (an integer for a float gain);
* at /clock >= T2 s: SetParameters kp := KP (a double).

usage: python ros_user_client.py T1 INT T2 KP   (ROS_DOMAIN_ID from the environment)
"""
import json
import sys
import time

import rclpy
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, SetParameters
from rclpy.node import Node
from rclpy.parameter import Parameter as RclpyParameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from sensor_msgs.msg import JointState
from std_msgs.msg import String

NS = 1_000_000_000


def main():
    t1, ti_int, t2, kp = float(sys.argv[1]), int(sys.argv[2]), float(sys.argv[3]), float(sys.argv[4])
    rclpy.init()
    node = Node('user_client', parameter_overrides=[RclpyParameter('use_sim_time', value=True)])
    seen = {'stamps': set(), 'behind': 0, 'done': False}

    def on_meas(m):
        stamp = m.header.stamp.sec * NS + m.header.stamp.nanosec
        seen['stamps'].add(stamp)        # a heartbeat re-sends a stamp: counted once
        if node.get_clock().now().nanoseconds < stamp:
            seen['behind'] += 1

    def on_status(m):
        if json.loads(m.data).get('state') in ('done', 'error', 'stopped'):
            seen['done'] = True
    node.create_subscription(JointState, '/fwt/measurement', on_meas,
                             QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE))
    node.create_subscription(String, '/fwt/status', on_status,
                             QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                                        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    desc = node.create_client(DescribeParameters, '/fwt/controller/describe_parameters')
    sset = node.create_client(SetParameters, '/fwt/controller/set_parameters')
    out = {}

    def call(cli, req):
        fut = cli.call_async(req)
        end = time.monotonic() + 20.0
        while not fut.done() and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.01)
        return fut.result()

    def spin_until(t_sim):
        end = time.monotonic() + 120.0
        while node.get_clock().now().nanoseconds < t_sim * NS and not seen['done'] and time.monotonic() < end:
            rclpy.spin_once(node, timeout_sec=0.05)
    if not (desc.wait_for_service(timeout_sec=60.0) and sset.wait_for_service(timeout_sec=60.0)):
        raise SystemExit('no parameter services on /fwt/controller')
    spin_until(t1)
    out['t_first'] = node.get_clock().now().nanoseconds / NS
    r = call(desc, DescribeParameters.Request(names=['kp', 'Ti']))
    out['describe'] = {d.name: [[f.from_value, f.to_value] for f in d.floating_point_range] for d in r.descriptors}
    r = call(sset, SetParameters.Request(parameters=[Parameter(
        name='Ti', value=ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=ti_int))]))
    out['set_int'] = [r.results[0].successful, r.results[0].reason]
    spin_until(t2)
    out['t_second'] = node.get_clock().now().nanoseconds / NS
    r = call(sset, SetParameters.Request(parameters=[Parameter(
        name='kp', value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=kp))]))
    out['set_kp'] = [r.results[0].successful, r.results[0].reason]
    end = time.monotonic() + 120.0
    while not seen['done'] and time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.05)
    out.update(measurements=len(seen['stamps']), clock_behind=seen['behind'], done=seen['done'])
    print(json.dumps(out), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
