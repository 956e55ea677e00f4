"""A separate rclpy process that tries parameter writes on running fwt nodes through their standard
SetParameters services, as `ros2 param set` would (ros2cli is not on PyPI), then reads the values back.

usage: python ros_param_set.py NODE:NAME=VALUE ...   (ROS_DOMAIN_ID from the environment)
VALUE is a JSON literal (true, 0.007, "x"); its type is the parameter type sent. Prints one JSON line per
write: {"node", "name", "ok", "reason"}, then {"get": {node: {name: value}}} for the names written on each
node that exists there. Last, the client changes a parameter of its own: rclpy stamps that event with
the wall clock (this node has no simulated time), the recorder must not let it stretch the bag.
"""
import json
import sys
import time

import rclpy
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from rclpy.node import Node
from rclpy.parameter import Parameter as RclpyParameter

from ros_param_client import call, wait_stepping     # the same service call and start wait (this folder)


def value_msg(v):
    if isinstance(v, bool):
        return ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=v)
    if isinstance(v, int):
        return ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=v)
    if isinstance(v, float):
        return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=v)
    return ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=str(v))


def plain(v):
    return {ParameterType.PARAMETER_BOOL: v.bool_value, ParameterType.PARAMETER_INTEGER: v.integer_value,
            ParameterType.PARAMETER_DOUBLE: v.double_value, ParameterType.PARAMETER_STRING: v.string_value
            }.get(v.type)


def fqn(target: str) -> str:
    """/fwt/NODE (fwt's default namespace) for a bare node name; a name with a slash as it is."""
    return target if target.startswith('/') else f'/fwt/{target}'


def main():
    rclpy.init()
    node = Node('param_setter')
    wait_stepping(node)
    clients, names = {}, {}
    for arg in sys.argv[1:]:
        target, rest = arg.split(':', 1)
        name, text = rest.split('=', 1)
        if target not in clients:
            clients[target] = (node.create_client(GetParameters, f'{fqn(target)}/get_parameters'),
                               node.create_client(SetParameters, f'{fqn(target)}/set_parameters'))
        r = call(node, clients[target][1],
                 SetParameters.Request(parameters=[Parameter(name=name, value=value_msg(json.loads(text)))]))
        res = r.results[0]
        print(json.dumps({'node': target, 'name': name, 'ok': res.successful, 'reason': res.reason}), flush=True)
        names.setdefault(target, []).append(name)
    got = {}
    for target, (get, _s) in clients.items():
        got[target] = {}
        for n in names[target]:         # one at a time: rclpy answers nothing if one name is unknown
            r = call(node, get, GetParameters.Request(names=[n]))
            if r.values:
                got[target][n] = plain(r.values[0])
    print(json.dumps({'get': got}), flush=True)
    node.declare_parameter('probe', 0)
    node.set_parameters([RclpyParameter('probe', value=1)])   # a wall-clock stamped event
    time.sleep(1.0)                   # the recorder takes it (volatile: it must still be there)
    node.destroy_node()
    rclpy.try_shutdown()


if __name__ == '__main__':
    main()
