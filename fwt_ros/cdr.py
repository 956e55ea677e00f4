"""CDR (XCDR1, the encoding of ROS 2 messages on the wire and in bags) of the fwt message types, in
plain Python with ``struct``: no rclpy message objects on the lockstep path.

Why: converting a Python message object to its C form and serialising it costs 10-30 µs in rclpy
per message; building the bytes from a template costs about 1 µs, and rclpy publishes bytes as
they are (``Publisher.publish(bytes)``). The float64 values go into the bytes unchanged, so the
node graph still equals the in-process run bit for bit.

Layout rules (OMG CDR, as rmw_fastrtps writes them): a 4-byte encapsulation header
(``00 01 00 00`` little-endian, ``00 00 ..`` big-endian), then the fields in order, each aligned to
its own size (1, 4 or 8) counted from the end of the encapsulation header; a string is a uint32
length (including the terminating NUL), the bytes and the NUL; a sequence is a uint32 count and
its elements. test/test_ros_cdr.py checks every encoder against rclpy's and rosbags' decoders.
"""
from __future__ import annotations

import struct

NS = 1_000_000_000
ENCAPS_LE = b'\x00\x01\x00\x00'


class CdrError(ValueError):
    """Bytes that are not a valid CDR message of the expected type."""


# --- writing --------------------------------------------------------------------------------------
class _Buf:
    """Little-endian CDR writer (alignment counted after the encapsulation header)."""

    def __init__(self):
        self.b = bytearray(ENCAPS_LE)

    def align(self, n: int) -> None:
        pad = (-(len(self.b) - 4)) % n
        self.b += b'\x00' * pad

    def u32(self, v: int) -> int:
        self.align(4)
        off = len(self.b)
        self.b += struct.pack('<I', v)
        return off

    def i32(self, v: int) -> int:
        self.align(4)
        off = len(self.b)
        self.b += struct.pack('<i', v)
        return off

    def string(self, s: str) -> None:
        data = s.encode('utf-8')
        self.u32(len(data) + 1)
        self.b += data + b'\x00'

    def f64s(self, values) -> int:
        """float64[] fields without a count (fixed arrays); returns the offset of the first."""
        self.align(8)
        off = len(self.b)
        for v in values:
            self.b += struct.pack('<d', v)
        return off

    def f64_seq(self, values) -> int:
        self.u32(len(values))
        if not values:
            return len(self.b)
        return self.f64s(values)

    def header(self, t_ns: int, frame_id: str) -> int:
        off = self.i32(t_ns // NS)
        self.u32(t_ns % NS)
        self.string(frame_id)
        return off


class Template:
    """A message of fixed shape whose stamp and float64 fields are filled in place.

    ``fill(t_ns, values)`` returns the bytes with the stamp and the float64 values (in the
    order of the template's slots) written at their offsets.
    """

    def __init__(self, data: bytearray, stamp_off: int | None, slots: list[tuple[int, int]]):
        self._buf = bytearray(data)
        self._stamp = stamp_off
        self._n = sum(c for _, c in slots)
        self._packs = [(off, struct.Struct(f'<{c}d')) for off, c in slots]
        # the fixed bytes between the variable ones, for :meth:`read`
        var = sorted(([(stamp_off, stamp_off + 8)] if stamp_off is not None else [])
                     + [(off, off + 8 * c) for off, c in slots])
        fixed, pos = [], 0
        for a, b in var:
            if a > pos:
                fixed.append((pos, bytes(data[pos:a])))
            pos = b
        if pos < len(data):
            fixed.append((pos, bytes(data[pos:])))
        self._fixed = fixed
        self._len = len(data)

    @property
    def size(self) -> int:
        return self._n

    @property
    def length(self) -> int:
        """Bytes of a message of this shape."""
        return self._len

    @property
    def slot_offsets(self) -> list:
        """Byte offset of each slot's first float64 (for reading a batch of such messages with numpy)."""
        return [off for off, _ in self._packs]

    def fill(self, t_ns: int | None, values) -> bytes:
        b = self._buf
        if self._stamp is not None:
            struct.pack_into('<iI', b, self._stamp, t_ns // NS, t_ns % NS)
        i = 0
        for off, st in self._packs:
            j = i + st.size // 8
            st.pack_into(b, off, *values[i:j])
            i = j
        return bytes(b)

    def read(self, raw):
        """(t_ns, values) if ``raw`` has exactly this template's shape (same names, frame and sizes,
        little-endian, zero padding), else None: the caller then decodes it in full."""
        if len(raw) != self._len:
            return None
        for off, chunk in self._fixed:
            if raw[off:off + len(chunk)] != chunk:
                return None
        t = None
        if self._stamp is not None:
            sec, nsec = struct.unpack_from('<iI', raw, self._stamp)
            t = sec * NS + nsec
        vals = []
        for off, st in self._packs:
            vals.extend(st.unpack_from(raw, off))
        return t, vals


def clock(t_ns: int) -> bytes:
    """rosgraph_msgs/msg/Clock."""
    return ENCAPS_LE + struct.pack('<iI', t_ns // NS, t_ns % NS)


def string(text: str) -> bytes:
    """std_msgs/msg/String."""
    w = _Buf()
    w.string(text)
    return bytes(w.b)


def joint_state_template(names, frame_id: str = '', position=True, velocity=True, effort=True) -> Template:
    """sensor_msgs/msg/JointState with fixed names; slots: position, velocity, effort (len(names) each,
    in that order, for the fields that are present; absent fields are empty sequences)."""
    n = len(names)
    w = _Buf()
    st = w.header(0, frame_id)
    w.u32(n)
    for nm in names:
        w.string(nm)
    slots = []
    for present in (position, velocity, effort):
        if present:
            slots.append((w.f64_seq([0.0] * n), n))
        else:
            w.u32(0)
    return Template(w.b, st, slots)


def stamped_vectors_template(frame_id: str, count: int) -> Template:
    """Header + ``count`` float64 (Vector3Stamped: 3, PointStamped: 3, WrenchStamped: 6)."""
    w = _Buf()
    st = w.header(0, frame_id)
    off = w.f64s([0.0] * count)
    return Template(w.b, st, [(off, count)])


def float64_multiarray_template(count: int) -> Template:
    """std_msgs/msg/Float64MultiArray with an empty layout and ``count`` data values."""
    w = _Buf()
    w.u32(0)            # layout.dim: empty
    w.u32(0)            # layout.data_offset
    off = w.f64_seq([0.0] * count)
    return Template(w.b, None, [(off, count)])


# --- reading --------------------------------------------------------------------------------------
class _Reader:
    __slots__ = ('b', 'p', 'e')

    def __init__(self, raw):
        if len(raw) < 4 or raw[0] != 0 or raw[1] not in (0, 1):
            raise CdrError('not a CDR message (bad encapsulation header)')
        self.b = raw
        self.p = 4
        self.e = '<' if raw[1] == 1 else '>'

    def align(self, n: int) -> None:
        self.p += (-(self.p - 4)) % n

    def u32(self) -> int:
        self.align(4)
        try:
            (v,) = struct.unpack_from(self.e + 'I', self.b, self.p)
        except struct.error:
            raise CdrError('message ends inside a field') from None
        self.p += 4
        return v

    def i32(self) -> int:
        self.align(4)
        try:
            (v,) = struct.unpack_from(self.e + 'i', self.b, self.p)
        except struct.error:
            raise CdrError('message ends inside a field') from None
        self.p += 4
        return v

    def string(self) -> str:
        n = self.u32()
        if n == 0 or self.p + n > len(self.b):
            raise CdrError('bad string length')
        s = bytes(self.b[self.p:self.p + n - 1])
        self.p += n
        try:
            return s.decode('utf-8')
        except UnicodeDecodeError:
            raise CdrError('string is not UTF-8') from None

    def f64_seq(self) -> tuple:
        n = self.u32()
        if n == 0:
            return ()
        self.align(8)
        end = self.p + 8 * n
        if end > len(self.b):
            raise CdrError('message ends inside a float64 sequence')
        v = struct.unpack_from(f'{self.e}{n}d', self.b, self.p)
        self.p = end
        return v

    def stamp(self) -> int:
        sec = self.i32()
        nsec = self.u32()
        return sec * NS + nsec


def read_joint_state(raw):
    """(t_ns, frame_id, names, position, velocity, effort) of a sensor_msgs/msg/JointState."""
    r = _Reader(raw)
    t = r.stamp()
    frame = r.string()
    n = r.u32()
    if n > 10_000:
        raise CdrError(f'{n} joint names')
    names = [r.string() for _ in range(n)]
    return t, frame, names, r.f64_seq(), r.f64_seq(), r.f64_seq()


def read_stamped_vectors(raw, count: int):
    """(t_ns, frame_id, values) of a Header + ``count`` float64 message."""
    r = _Reader(raw)
    t = r.stamp()
    frame = r.string()
    r.align(8)
    end = r.p + 8 * count
    if end > len(raw):
        raise CdrError('message ends inside the vector')
    return t, frame, struct.unpack_from(f'{r.e}{count}d', raw, r.p)


def read_string(raw) -> str:
    """data of a std_msgs/msg/String."""
    return _Reader(raw).string()


def read_float64_multiarray(raw) -> tuple:
    """data of a std_msgs/msg/Float64MultiArray (layout skipped)."""
    r = _Reader(raw)
    for _ in range(r.u32()):
        r.string()
        r.u32()
        r.u32()
    r.u32()
    return r.f64_seq()


def stamp_of(raw) -> int:
    """Stamp (ns) of a message whose first field is a Header or a Time (Clock, *Stamped, JointState)."""
    e = '<' if raw[1] else '>'
    sec, nsec = struct.unpack_from(e + 'iI', raw, 4)
    return sec * NS + nsec
