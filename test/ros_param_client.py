"""A separate rclpy process that uses the standard parameter services of a running fwt controller, as
`ros2 param get/set` would (ros2cli is not on PyPI): prints one JSON line per step.

usage: python ros_param_client.py NODE   (ROS_DOMAIN_ID from the environment)
"""
import json
import sys
import time

import rclpy
from rcl_interfaces.msg import Log, Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy


def call(node, cli, req, timeout=20.0):
    if not cli.wait_for_service(timeout_sec=timeout):
        raise SystemExit(f'no service {cli.srv_name}')
    fut = cli.call_async(req)
    rclpy.spin_until_future_complete(node, fut, timeout_sec=timeout)
    if fut.result() is None:
        raise SystemExit(f'no answer from {cli.srv_name}')
    return fut.result()


def dbl(name, v):
    return Parameter(name=name, value=ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v))


def wait_stepping(node, timeout=60.0):
    """Wait until the plant has stepped (/clock past 0): a gain set before would be stamped t = 0."""
    seen = []
    sub = node.create_subscription(Clock, '/clock', lambda m: seen.append(m.clock.sec * 10**9 + m.clock.nanosec), 10)
    end = time.monotonic() + timeout
    while not any(t > 0 for t in seen) and time.monotonic() < end:
        rclpy.spin_once(node, timeout_sec=0.1)
    node.destroy_subscription(sub)


def fqn(target: str) -> str:
    """/fwt/NODE (fwt's default namespace) for a bare node name; a name with a slash as it is."""
    return target if target.startswith('/') else f'/fwt/{target}'


def main():
    target = sys.argv[1]
    rclpy.init()
    node = Node('param_client')
    logs = []
    node.create_subscription(Log, '/rosout', lambda m: logs.append((m.name, m.msg)),
                             QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                                        durability=DurabilityPolicy.TRANSIENT_LOCAL))
    wait_stepping(node)
    get = node.create_client(GetParameters, f'{fqn(target)}/get_parameters')
    sset = node.create_client(SetParameters, f'{fqn(target)}/set_parameters')
    r = call(node, get, GetParameters.Request(names=['kp', 'Ti', 'use_sim_time']))
    print(json.dumps({'get': [v.double_value if v.type == ParameterType.PARAMETER_DOUBLE else v.bool_value
                              for v in r.values]}), flush=True)
    r = call(node, sset, SetParameters.Request(parameters=[dbl('kp', 50.0)]))
    print(json.dumps({'reject': [r.results[0].successful, r.results[0].reason]}), flush=True)
    r = call(node, sset, SetParameters.Request(parameters=[dbl('kp', 0.0070)]))
    print(json.dumps({'accept': [r.results[0].successful, r.results[0].reason]}), flush=True)
    r = call(node, get, GetParameters.Request(names=['kp']))
    print(json.dumps({'after': r.values[0].double_value}), flush=True)
    end = time.monotonic() + 3.0
    while time.monotonic() < end and not any('gains now' in m for _, m in logs):
        rclpy.spin_once(node, timeout_sec=0.1)
    print(json.dumps({'rosout': [m for n, m in logs if 'gains now' in m]}), flush=True)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
