"""fwt_ros/cdr.py writes and reads the CDR bytes of the fwt messages: every field decodes identically with
rclpy's own deserializer and with rosbags (what bags are read with), float64 values bit for bit."""
import numpy as np
from rclpy.serialization import deserialize_message, serialize_message
from sensor_msgs.msg import JointState

from fwt_ros import cdr, topics as T
from fwt_ros.bag import deserialize


def test_templates_decode_like_rclpy_and_rosbags():
    pk = T.Packer(('a', 'b', 'c', 'd'))
    vals = np.random.default_rng(1).normal(size=12) * 1e3
    raw = pk.measurement(123_456_789_012, *vals[:6], vals[6])
    m = deserialize_message(raw, JointState)
    r = deserialize(raw, 'sensor_msgs/msg/JointState')
    assert list(m.name) == list(T.MEAS_JOINTS) == list(r.name)
    assert m.header.stamp.sec == 123 and m.header.stamp.nanosec == 456_789_012
    assert list(m.position) == [vals[0], vals[1], vals[2], vals[6]] == list(r.position)
    assert list(m.velocity) == [vals[3], 0.0, vals[4], 0.0] and list(m.effort) == [vals[5], 0.0, 0.0, 0.0]
    assert pk.read_measurement(raw) == (123_456_789_012, vals[3], vals[1], vals[4], vals[5], vals[6])
    st = pk.state(5, np.arange(8.0))
    assert list(deserialize(st, 'sensor_msgs/msg/JointState').velocity) == [4.0, 5.0, 6.0, 7.0]
    out = pk.outputs(vals)
    assert np.array_equal(deserialize(out, 'std_msgs/msg/Float64MultiArray').data, vals)
    w = deserialize(pk.tower_base_loads(7, 3.5e7), 'geometry_msgs/msg/WrenchStamped')
    assert w.wrench.torque.y == 3.5e7 and w.header.frame_id == 'tower_base'
    assert deserialize(pk.wind(9, 16.5), 'geometry_msgs/msg/Vector3Stamped').vector.x == 16.5
    assert deserialize(pk.clock(10**9 + 3), 'rosgraph_msgs/msg/Clock').clock.nanosec == 3
    assert deserialize(pk.string('héllo'), 'std_msgs/msg/String').data == 'héllo'


def test_commands_from_any_layout():
    """A command serialized by rclpy (other joint order, padding of its own) reads like the fast path."""
    pk = T.Packer()
    c = JointState()
    c.name = ['generator', 'blade_pitch', 'extra']
    c.position = [0.0, 0.21, 1.0]
    c.effort = [43093.55, 0.0, 0.0]
    c.header.stamp.sec = 2
    assert pk.read_command(serialize_message(c)) == (2 * T.NS, 0.21, 43093.55)
    assert pk.read_command(pk.command(2 * T.NS, 0.21, 43093.55)) == (2 * T.NS, 0.21, 43093.55)
    try:
        pk.read_command(b'\x00\x01\x00\x00\x01')
    except T.ContractError as exc:
        assert '/fwt/command' in str(exc)
    else:
        raise AssertionError('truncated CDR accepted')
    assert cdr.stamp_of(pk.clock(42)) == 42
