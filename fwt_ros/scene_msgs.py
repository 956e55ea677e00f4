"""CDR bytes of the 3-D view's messages (/tf, /tf_static, /fwt/platform_pose, /fwt/markers), with rosbags.

No rclpy: tf2_msgs has no typesupport in the Jazzy wheels, so /tf can only be serialised this way, and the
recorder writes these messages into the bag itself. Each message shape is serialised once by rosbags with
sentinel stamps and values; :class:`BatchCdr` finds their byte offsets and then fills a whole batch of
messages with two numpy assignments (about 1 µs a message instead of 50-100 µs for rosbags' serialiser on a
MarkerArray). The bytes are rosbags' own, so every reader (rosbags, rclpy, Foxglove) decodes them.

The geometry and the poses are fwt_compose/scene.py's; frame names and units there (m, unit quaternions).
"""
from __future__ import annotations

import struct

import numpy as np

from . import topics as T

_SEC0, _NSEC0 = 0x5A5A0000, 0x35A50000          # int32 sec, uint32 nanosec sentinels (nanosec < 1e9)
_F64 = 0x7FE5A5A500000000                      # float64 sentinels: huge finite numbers of a rare bit pattern


def _sentinel_f64(i: int) -> float:
    return struct.unpack('<d', struct.pack('<Q', _F64 + i))[0]


class BatchCdr:
    """One message shape whose stamps (all set to one time) and float64 values vary.

    ``build(stamps, values)`` returns the rosbags message for a list of (sec, nanosec) stamps and a list
    of floats; it is called once with sentinels. ``fill(t_ns, values)`` returns the CDR bytes of B messages
    (t_ns (B,) integer ns, values (B, n_values))."""

    def __init__(self, msgtype: str, n_stamps: int, n_values: int, build):
        from .bag import typestore
        ts = typestore()
        msg = build([(_SEC0 + i, _NSEC0 + i) for i in range(n_stamps)], [_sentinel_f64(i) for i in range(n_values)])
        raw = bytes(ts.serialize_cdr(msg, msgtype))
        self.msgtype = msgtype
        self.template = np.frombuffer(raw, dtype=np.uint8)

        def find(pattern: bytes, what: str) -> int:
            off = raw.find(pattern)
            if off < 0 or raw.find(pattern, off + 1) >= 0:
                raise AssertionError(f'{msgtype}: sentinel of {what} found {0 if off < 0 else "twice"}')
            return off
        so = [find(struct.pack('<iI', _SEC0 + i, _NSEC0 + i), f'stamp {i}') for i in range(n_stamps)]
        vo = [find(struct.pack('<Q', _F64 + i), f'value {i}') for i in range(n_values)]
        self._stamp_idx = (np.array(so)[:, None] + np.arange(8)).ravel()
        self._value_idx = (np.array(vo, dtype=np.int64)[:, None] + np.arange(8)).ravel()
        self.n_stamps, self.n_values = n_stamps, n_values

    def fill(self, t_ns, values) -> list:
        t_ns = np.asarray(t_ns, dtype=np.int64)
        B = len(t_ns)
        out = np.tile(self.template, (B, 1))
        st = np.empty((B, 2), dtype='<u4')
        st[:, 0] = (t_ns // T.NS).astype('<i4').view('<u4')
        st[:, 1] = t_ns % T.NS
        out[:, self._stamp_idx] = np.tile(st.view(np.uint8).reshape(B, 8), (1, self.n_stamps))
        out[:, self._value_idx] = np.ascontiguousarray(values, dtype='<f8').reshape(B, -1).view(np.uint8)
        return [row.tobytes() for row in out]


def _types():
    from .bag import typestore
    return typestore().types


def _header(ty, stamp, frame):
    return ty['std_msgs/msg/Header'](stamp=ty['builtin_interfaces/msg/Time'](sec=stamp[0], nanosec=stamp[1]),
                                     frame_id=frame)


def _tf_message(pairs, stamps, v):
    ty = _types()
    tr = []
    for i, (parent, child) in enumerate(pairs):
        x = v[7 * i:7 * i + 7]
        tr.append(ty['geometry_msgs/msg/TransformStamped'](
            header=_header(ty, stamps[i], parent), child_frame_id=child,
            transform=ty['geometry_msgs/msg/Transform'](
                translation=ty['geometry_msgs/msg/Vector3'](x=x[0], y=x[1], z=x[2]),
                rotation=ty['geometry_msgs/msg/Quaternion'](x=x[3], y=x[4], z=x[5], w=x[6]))))
    return ty['tf2_msgs/msg/TFMessage'](transforms=tr)


def _pose(ty, x):
    return ty['geometry_msgs/msg/Pose'](position=ty['geometry_msgs/msg/Point'](x=x[0], y=x[1], z=x[2]),
                                        orientation=ty['geometry_msgs/msg/Quaternion'](x=x[3], y=x[4], z=x[5],
                                                                                        w=x[6]))


def _marker_array(parts, stamps, v):
    ty = _types()
    empty = np.zeros(0, dtype=np.uint8)
    ms = []
    for i, p in enumerate(parts):
        ms.append(ty['visualization_msgs/msg/Marker'](
            header=_header(ty, stamps[i], T.FRAME_WORLD), ns=p.name, id=i, type=p.shape, action=0,
            pose=_pose(ty, v[7 * i:7 * i + 7]),
            scale=ty['geometry_msgs/msg/Vector3'](x=p.scale[0], y=p.scale[1], z=p.scale[2]),
            color=ty['std_msgs/msg/ColorRGBA'](r=p.rgba[0], g=p.rgba[1], b=p.rgba[2], a=p.rgba[3]),
            lifetime=ty['builtin_interfaces/msg/Duration'](sec=0, nanosec=0), frame_locked=False, points=[],
            colors=[], texture_resource='',
            texture=ty['sensor_msgs/msg/CompressedImage'](header=_header(ty, (0, 0), ''), format='', data=empty),
            uv_coordinates=[], text='', mesh_resource='',
            mesh_file=ty['visualization_msgs/msg/MeshFile'](filename='', data=empty),
            mesh_use_embedded_materials=False))
    return ty['visualization_msgs/msg/MarkerArray'](markers=ms)


class SceneCdr:
    """The 3-D view's messages of a scene geometry (fwt_compose.scene.Geometry)."""

    def __init__(self, g):
        from fwt_compose import scene as S
        self.g = g
        self.S = S
        n = len(g.parts)
        self.tf = BatchCdr(T.TYPES[T.TF], len(S.DYNAMIC), 7 * len(S.DYNAMIC),
                           lambda st, v: _tf_message(S.DYNAMIC, st, v))
        self.pose = BatchCdr(T.TYPES[T.PLATFORM_POSE], 1, 7,
                             lambda st, v: _types()['geometry_msgs/msg/PoseStamped'](
                                 header=_header(_types(), st[0], T.FRAME_WORLD), pose=_pose(_types(), v)))
        self.markers = BatchCdr(T.TYPES[T.MARKERS], n, 7 * n, lambda st, v: _marker_array(g.parts, st, v))

    def tf_static(self) -> bytes:
        """/tf_static (stamp 0): the STATIC transforms."""
        from .bag import typestore
        st = self.g.static
        msg = _tf_message(self.S.STATIC, [(0, 0)] * len(self.S.STATIC), list(st.ravel()))
        return bytes(typestore().serialize_cdr(msg, T.TYPES[T.TF_STATIC]))

    def messages(self, names, t_ns, q) -> dict:
        """{topic: [bytes per state]} of /tf, /fwt/platform_pose, /fwt/markers for states q (B, n) at t_ns."""
        dyn, pose, parts = self.S.scene(self.g, names, q)
        B = len(t_ns)
        return {T.TF: self.tf.fill(t_ns, dyn.reshape(B, -1)), T.PLATFORM_POSE: self.pose.fill(t_ns, pose),
                T.MARKERS: self.markers.fill(t_ns, parts.reshape(B, -1))}
