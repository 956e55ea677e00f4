"""Read fwt rosbag2 bags (mcap or sqlite3) with rosbags, without rclpy.

* :func:`read_bag` -> :class:`BagData`: numpy arrays per topic and per output channel,
  sorted by stamp, duplicates (same stamp on the same topic) dropped;
* :func:`read_raw`: the raw CDR messages of some topics (the player replays them);
* :func:`recover_bag`: rebuild a bag left without metadata.yaml by a killed recorder
  (mcap: salvage every complete record and add a footer; sqlite3: read the committed rows);
* CDR decoding is lenient: trailing slack bytes (rclpy's serialize_message can leave some)
  are ignored.

Topic names and layouts are the ones of fwt_ros/topics.py (docs/interfaces.md).
"""
from __future__ import annotations

import json
import os
import shutil
import struct
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from fwt_sim.schema import ConfigError

NS = 1_000_000_000
MCAP_MAGIC = b'\x89MCAP0\r\n'


class BagError(ConfigError):
    """A bag that cannot be read (names the path and what is wrong)."""


def _typestore():
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS2_JAZZY)


_TS = None


def typestore():
    global _TS
    if _TS is None:
        _TS = _typestore()
    return _TS


def deserialize(raw, msgtype: str):
    """Lenient CDR decode (ignores trailing slack bytes)."""
    ts = typestore()
    md = ts.get_msgdef(msgtype)
    fn = md.deserialize_cdr_le if raw[1] else md.deserialize_cdr_be
    return fn(memoryview(raw)[4:], 0, md.cls, ts)[0]


def _storage_files(path: Path):
    return sorted(list(path.glob('*.mcap')) + list(path.glob('*.db3')))


def _open_reader(path):
    """A rosbags Reader for a bag directory or a single .mcap/.db3 file, with clear errors."""
    from rosbags.rosbag2 import Reader
    p = Path(path)
    if not p.exists():
        raise BagError(f'{path}: no such bag (directory or .mcap/.db3 file)')
    if p.is_dir() and not (p / 'metadata.yaml').exists():
        files = _storage_files(p)
        if not files:
            raise BagError(f'{path}: not a rosbag2 bag (no metadata.yaml, no .mcap or .db3 file)')
        raise BagError(f'{path}: has no metadata.yaml (the recording did not finish cleanly); '
                       f'rebuild it with: fwt recover-bag {path}')
    try:
        r = Reader(p)
        r.open()
    except Exception as exc:  # rosbags raises several types
        raise BagError(f'{path}: cannot be read as a rosbag2 bag: {exc}') from None
    return r


def read_raw(path, topics=None):
    """[(topic, msgtype, t_ns, raw bytes)] in file order for the given topics (None: all)."""
    r = _open_reader(path)
    try:
        conns = [c for c in r.connections if topics is None or c.topic in topics]
        out = []
        try:
            for c, t, raw in r.messages(connections=conns):
                out.append((c.topic, c.msgtype, int(t), bytes(raw)))
        except Exception as exc:
            raise BagError(f'{path}: damaged bag ({exc}); try: fwt recover-bag {path}') from None
        return out
    finally:
        r.close()


def _f64_multiarray(raw) -> np.ndarray | None:
    """Fast decode of std_msgs/Float64MultiArray data (little-endian CDR); None if unusual."""
    if raw[1] != 1:
        return None
    b = memoryview(raw)[4:]
    pos = 0
    (ndim,) = struct.unpack_from('<I', b, pos)
    pos += 4
    for _ in range(ndim):
        (ln,) = struct.unpack_from('<I', b, pos)
        pos += 4 + ln
        pos = (pos + 3) & ~3
        pos += 8
    pos += 4  # data_offset
    (cnt,) = struct.unpack_from('<I', b, pos)
    pos += 4
    pos = (pos + 7) & ~7
    if pos + 8 * cnt > len(b):
        return None
    return np.frombuffer(b, dtype='<f8', count=cnt, offset=pos).copy()


@dataclass
class BagData:
    """Contents of an fwt bag as arrays (SI units, time in s)."""

    path: str
    counts: dict = field(default_factory=dict)          # topic -> messages read (after de-duplication)
    outputs: dict = field(default_factory=dict)         # channel -> array over steps (/fwt/outputs)
    units: dict = field(default_factory=dict)           # channel -> unit
    wind: tuple = (np.empty(0), np.empty(0))            # (t, v m/s)
    command: dict = field(default_factory=dict)         # t, pitch (rad), gen_torque (N m)
    measurement: dict = field(default_factory=dict)     # t, gen_speed, pitch, nacelle_velocity, gen_torque, ...
    state: dict = field(default_factory=dict)           # t, names (the coordinates), q (n, n_dof), qd (n, n_dof)
    loads: dict = field(default_factory=dict)           # t, thrust, aero_torque, tower_base_moment
    clock: np.ndarray = field(default_factory=lambda: np.empty(0))
    status: list = field(default_factory=list)          # decoded JSON of /fwt/status, in order
    wave_elevation: tuple = (np.empty(0), np.empty(0))
    sea_state: dict = field(default_factory=dict)       # /fwt/sea_state (JSON), if the run had waves

    @property
    def final_status(self) -> dict:
        return self.status[-1] if self.status else {}

    def __getitem__(self, channel: str) -> np.ndarray:
        return self.outputs[channel]


def read_bag(path) -> BagData:
    """Read every fwt topic of a bag into arrays (see :class:`BagData`)."""
    from . import topics as T
    from fwt_sim.model import CHANNELS
    msgs = read_raw(path)
    bd = BagData(path=str(path))
    by_topic: dict[str, list] = {}
    for topic, typ, t, raw in msgs:
        by_topic.setdefault(topic, []).append((t, typ, raw))

    def decoded(topic, dedupe=True):
        rows = by_topic.get(topic, [])
        out, seen = [], set()
        for t, typ, raw in rows:
            try:
                m = deserialize(raw, typ)
            except Exception as exc:
                raise BagError(f'{path}: a {typ} message on {topic} at t = {t / NS:.3f} s does not decode: '
                               f'{exc}') from None
            key = t
            if dedupe and key in seen:
                continue
            seen.add(key)
            out.append((t, m))
        out.sort(key=lambda r: r[0])
        bd.counts[topic] = len(out)
        return out

    names = [c[0] for c in CHANNELS]
    units = {c[0]: c[1] for c in CHANNELS}
    nm = decoded(T.OUTPUT_NAMES, dedupe=False)
    if nm:
        hdr = nm[-1][1].data.split(',')
        names = [h.split('[')[0] for h in hdr]
        units = {h.split('[')[0]: h.split('[')[1].rstrip(']') if '[' in h else '' for h in hdr}
    rows = []
    seen = set()
    for t, typ, raw in by_topic.get(T.OUTPUTS, []):
        a = _f64_multiarray(raw)
        if a is None:
            a = np.asarray(deserialize(raw, typ).data, dtype=float)
        if a.size != len(names):
            raise BagError(f'{path}: {T.OUTPUTS} message at t = {t / NS:.3f} s has {a.size} values; '
                           f'{T.OUTPUT_NAMES} lists {len(names)} channels')
        if a[0] in seen:
            continue
        seen.add(a[0])
        rows.append(a)
    bd.counts[T.OUTPUTS] = len(rows)
    if rows:
        data = np.array(rows)
        data = data[np.argsort(data[:, 0], kind='stable')]
    else:
        data = np.empty((0, len(names)))
    bd.outputs = {nme: data[:, i] for i, nme in enumerate(names)}
    bd.units = units

    w = decoded(T.WIND)
    bd.wind = (np.array([t for t, _ in w]) / NS, np.array([m.vector.x for _, m in w]))
    we = decoded(T.WAVE_ELEVATION)
    bd.wave_elevation = (np.array([t for t, _ in we]) / NS, np.array([m.point.z for _, m in we]))
    c = decoded(T.COMMAND)
    bd.command = {'t': np.array([t for t, _ in c]) / NS,
                  'pitch': np.array([m.position[list(m.name).index('blade_pitch')] for _, m in c]),
                  'gen_torque': np.array([m.effort[list(m.name).index('generator')] for _, m in c])}
    me = decoded(T.MEASUREMENT)
    bd.measurement = {'t': np.array([t for t, _ in me]) / NS,
                      'gen_speed': np.array([m.velocity[0] for _, m in me]),
                      'pitch': np.array([m.position[1] for _, m in me]),
                      'nacelle_velocity': np.array([m.velocity[2] for _, m in me]),
                      'nacelle_displacement': np.array([m.position[2] for _, m in me]),
                      'gen_torque': np.array([m.effort[0] for _, m in me])}
    st = decoded(T.STATE)
    joints = list(st[0][1].name) if st else []   # the model's coordinates (4-DOF: 4, 9-DOF: 9)
    nq = len(joints) or 4
    bd.state = {'t': np.array([t for t, _ in st]) / NS, 'names': joints,
                'q': np.array([np.asarray(m.position) for _, m in st]).reshape(-1, nq),
                'qd': np.array([np.asarray(m.velocity) for _, m in st]).reshape(-1, nq)}
    rl = decoded(T.ROTOR_LOADS)
    tl = decoded(T.TOWER_BASE_LOADS)
    bd.loads = {'t': np.array([t for t, _ in rl]) / NS,
                'thrust': np.array([m.wrench.force.x for _, m in rl]),
                'aero_torque': np.array([m.wrench.torque.x for _, m in rl]),
                'tower_base_moment': np.array([m.wrench.torque.y for _, m in tl])}
    bd.clock = np.array([t for t, _ in decoded(T.CLOCK)]) / NS
    for _, m in decoded(T.SEA_STATE, dedupe=False):
        try:
            bd.sea_state = json.loads(m.data)
        except ValueError:
            bd.sea_state = {'description': m.data}
    for _, m in decoded(T.STATUS, dedupe=False):
        try:
            bd.status.append(json.loads(m.data))
        except ValueError:
            bd.status.append({'state': 'unknown', 'message': m.data})
    return bd


# --- recovery -------------------------------------------------------------------------------------------
def salvage_mcap(src, dst) -> int:
    """Copy every complete record of a footer-less mcap file and close it with DataEnd + Footer.

    Returns the number of bytes kept. The result is readable by rosbags (it scans the chunks).
    """
    buf = Path(src).read_bytes()
    if not buf.startswith(MCAP_MAGIC):
        raise BagError(f'{src}: not an mcap file (bad magic)')
    pos = good = len(MCAP_MAGIC)
    while pos + 9 <= len(buf):
        op = buf[pos]
        (ln,) = struct.unpack_from('<Q', buf, pos + 1)
        end = pos + 9 + ln
        if end > len(buf) or op in (0x0F, 0x02) or op == 0:
            break
        pos = good = end
    out = bytearray(buf[:good])
    out += b'\x0f' + struct.pack('<Q', 4) + struct.pack('<I', 0)
    out += b'\x02' + struct.pack('<Q', 20) + struct.pack('<QQI', 0, 0, 0)
    out += MCAP_MAGIC
    Path(dst).write_bytes(bytes(out))
    return good


def _mcap_messages(path):
    """(schemas {id: (name, data)}, channels {id: (topic, schema_id)}, [(log_time, channel_id, data)]) of
    every complete record of an (uncompressed-chunk) mcap file, footer or not."""
    buf = Path(path).read_bytes()
    if not buf.startswith(MCAP_MAGIC):
        raise BagError(f'{path}: not an mcap file (bad magic)')
    schemas, channels, msgs = {}, {}, []

    def string(b, p):
        (n,) = struct.unpack_from('<I', b, p)
        return bytes(b[p + 4:p + 4 + n]).decode('utf-8'), p + 4 + n

    def records(b, p, end):
        while p + 9 <= end:
            op = b[p]
            (ln,) = struct.unpack_from('<Q', b, p + 1)
            body = p + 9
            if body + ln > end:
                return
            yield op, body, body + ln
            p = body + ln

    def handle(b, op, a, z):
        if op == 0x03:
            (sid,) = struct.unpack_from('<H', b, a)
            name, q = string(b, a + 2)
            _enc, q = string(b, q)
            (n,) = struct.unpack_from('<I', b, q)
            schemas[sid] = (name, bytes(b[q + 4:q + 4 + n]).decode('utf-8'))
        elif op == 0x04:
            cid, sid = struct.unpack_from('<HH', b, a)
            topic, _q = string(b, a + 4)
            channels[cid] = (topic, sid)
        elif op == 0x05:
            (cid,) = struct.unpack_from('<H', b, a)
            (log_time,) = struct.unpack_from('<Q', b, a + 6)
            msgs.append((log_time, cid, bytes(b[a + 22:z])))

    mv = memoryview(buf)
    for op, a, z in records(mv, len(MCAP_MAGIC), len(buf)):
        if op == 0x06:
            q = a + 8 + 8 + 8 + 4
            comp, q = string(mv, q)
            (n,) = struct.unpack_from('<Q', mv, q)
            q += 8
            if comp:
                raise BagError(f'{path}: compressed chunks ({comp}) cannot be salvaged')
            for op2, a2, z2 in records(mv, q, min(q + n, z)):
                handle(mv, op2, a2, z2)
        elif op in (0x0F, 0x02):
            break
        else:
            handle(mv, op, a, z)
    return schemas, channels, msgs


def recover_bag(path, out=None) -> tuple[str, int]:
    """Rebuild a bag directory (with metadata.yaml) from a recording that was killed.

    path: the bag directory (or its .mcap/.db3 file). out: new bag directory (default
    PATH-recovered). mcap: every complete record is salvaged (the last, unflushed chunk is
    lost); sqlite3: every committed row. Messages are written in timestamp order. The bag is
    staged in a temporary directory and renamed at the end: nothing half-written is left.
    Returns (out, messages).
    """
    from rosbags.rosbag2 import Reader, StoragePlugin, Writer
    p = Path(path)
    if not p.exists():
        raise BagError(f'{path}: no such bag directory or file')
    files = [p] if p.is_file() else _storage_files(p)
    if not files:
        raise BagError(f'{path}: no .mcap or .db3 file to recover')
    if len(files) > 1:
        raise BagError(f'{path}: several storage files ({", ".join(f.name for f in files)}); give one of them')
    src = files[0]
    base = p if p.is_dir() else p.parent / p.stem
    dst = Path(out) if out else base.parent / (base.name + '-recovered')
    if dst.exists():
        raise BagError(f'{dst}: exists already; choose another output with -o')
    dst.parent.mkdir(parents=True, exist_ok=True)
    tmpdir = Path(tempfile.mkdtemp(prefix='.fwt-recover-', dir=str(dst.parent)))
    ts = typestore()
    try:
        rows = []       # (t, topic, msgtype, raw)
        if src.suffix == '.mcap':
            schemas, channels, msgs = _mcap_messages(src)
            plugin = StoragePlugin.MCAP
            for t, cid, raw in msgs:
                if cid in channels and channels[cid][1] in schemas:
                    topic, sid = channels[cid]
                    rows.append((t, topic, schemas[sid][0], raw))
        elif src.suffix == '.db3':
            plugin = StoragePlugin.SQLITE3
            try:
                with Reader(src) as r:
                    for c, t, raw in r.messages():
                        rows.append((t, c.topic, c.msgtype, bytes(raw)))
            except Exception as exc:
                raise BagError(f'{src}: nothing recoverable ({exc})') from None
        else:
            raise BagError(f'{src}: unknown storage (expected .mcap or .db3)')
        rows.sort(key=lambda r: r[0])
        staged = tmpdir / dst.name
        w = Writer(staged, version=9, storage_plugin=plugin)
        w.open()
        conns = {}
        for t, topic, typ, raw in rows:
            key = (topic, typ)
            if key not in conns:
                conns[key] = w.add_connection(topic, typ, typestore=ts)
            w.write(conns[key], t, raw)
        w.close()
        os.replace(staged, dst)
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
    return str(dst), len(rows)
