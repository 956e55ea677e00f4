"""A controller from another venv (issue 20.1), run by that venv's python through `fwt run --controller-cmd`.

Before it runs the worked example (examples/pi_controller.py, plain rclpy), it writes REPORT (JSON): its
interpreter's prefix, its LD_LIBRARY_PATH entries (as its venv's bootstrap set them), and whether
it could publish a test_msgs/msg/BasicTypes (a message package that only its own venv has: with fwt's
libraries on its path that fails with UnsupportedTypeSupport) and find test_msgs on its own
AMENT_PREFIX_PATH. Imports nothing of fwt.

usage: VENV2/bin/python ros_foreign_controller.py REPORT EXAMPLE [--ros-args ...]
"""
import json
import os
import runpy
import sys


def main():
    report, example = sys.argv[1], sys.argv[2]
    # after the ROS wheels' bootstrap of this venv (it re-exec'd this interpreter with its own library path)
    out = {'prefix': sys.prefix, 'ld': os.environ.get('LD_LIBRARY_PATH', '').split(os.pathsep),
           'domain': os.environ.get('ROS_DOMAIN_ID'), 'range': os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')}
    try:
        import rclpy
        from rclpy.node import Node
        from test_msgs.msg import BasicTypes
        ctx = rclpy.Context()
        rclpy.init(context=ctx, args=[])
        node = Node('foreign_probe', context=ctx, enable_rosout=False, start_parameter_services=False)
        pub = node.create_publisher(BasicTypes, 'foreign_probe', 10)
        pub.publish(BasicTypes(int32_value=7))
        node.destroy_node()
        rclpy.try_shutdown(context=ctx)
        out['test_msgs'] = 'ok'
    except Exception as exc:  # noqa: BLE001 - the report says what failed
        out['test_msgs'] = f'{type(exc).__name__}: {exc}'
    try:
        from ament_index_python.packages import get_package_prefix
        os.environ['AMENT_PREFIX_PATH'] = sys.prefix          # its own prefix (ros2-wheels.md pitfall 3)
        out['ament_prefix'] = get_package_prefix('test_msgs')
    except Exception as exc:  # noqa: BLE001
        out['ament_prefix'] = f'{type(exc).__name__}: {exc}'
    with open(report, 'w', encoding='utf-8') as fh:
        json.dump(out, fh)
    sys.argv = [example] + sys.argv[3:]
    runpy.run_path(example, run_name='__main__')


if __name__ == '__main__':
    main()
