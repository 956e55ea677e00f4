"""Read fwt rosbag2 bags (mcap or sqlite3) with rosbags, without rclpy.

* :func:`read_bag` -> :class:`BagData`: numpy arrays per topic and per output channel,
  sorted by stamp, duplicates (same stamp on the same topic) dropped;
* :func:`read_raw`: the raw CDR messages of some topics (the player replays them);
* :func:`recover_bag`: rebuild a bag left without metadata.yaml by a killed recorder
  (mcap: every complete record, also those inside a chunk cut short; sqlite3: the committed rows);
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

from fwt_config.files import OutputError, check_names, default_mode, enclosing_bag, is_bag_dir, os_error_of, \
    probe_directory
from fwt_config.schema import MAX_BTS_BYTES, MAX_YAML_BYTES, ConfigError, check_regular, parse_yaml, read_input

NS = 1_000_000_000
MCAP_MAGIC = b'\x89MCAP0\r\n'
#: largest storage file fwt recover-bag reads into memory (a 1-h fwt run at 20 Hz is some 100 MB)
MAX_RECOVER_BYTES = MAX_BTS_BYTES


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


def _exists(path) -> bool:
    """Whether ``path`` exists; a path the system refuses to look up (too long, ...) is a BagError."""
    try:
        os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        return False
    except (OSError, ValueError) as exc:
        raise BagError(f'{path}: cannot be read ({getattr(exc, "strerror", None) or exc})') from None
    return True


def _check_bag_files(p: Path) -> None:
    """The files of a bag that rosbags will open are regular files of a sane size (a FIFO would block the
    reader, a device such as /dev/zero would be read without end): BagError naming the file otherwise."""
    try:
        if p.is_dir():
            meta = p / 'metadata.yaml'
            if meta.exists() or meta.is_symlink():
                parse_yaml(read_input(str(meta), 'a bag metadata file (YAML)', MAX_YAML_BYTES), str(meta))
            for f in _storage_files(p):
                check_regular(str(f), 'a bag storage file (.mcap or .db3)')
        else:
            check_regular(str(p), 'a bag storage file (.mcap or .db3)')
    except BagError:
        raise
    except ConfigError as exc:
        raise BagError(str(exc)) from None


def _open_reader(path):
    """A rosbags Reader for a bag directory or a single .mcap/.db3 file, with clear errors."""
    from rosbags.rosbag2 import Reader
    p = Path(path)
    if not _exists(p):
        raise BagError(f'{path}: no such bag (directory or .mcap/.db3 file)')
    if p.is_dir() and not (p / 'metadata.yaml').exists():
        files = _storage_files(p)
        if not files:
            raise BagError(f'{path}: not a rosbag2 bag (no metadata.yaml, no .mcap or .db3 file)')
        raise BagError(f'{path}: has no metadata.yaml (the recording did not finish cleanly); '
                       f'rebuild it with: fwt recover-bag {path}')
    _check_bag_files(p)
    try:
        r = Reader(p)
        r.open()
    except Exception as exc:  # rosbags raises several types
        raise BagError(f'{path}: cannot be read as a rosbag2 bag ({" ".join(str(exc).split())}); if the '
                       f'recording was cut short, rebuild it with: fwt recover-bag {path}') from None
    return r


def bag_namespace(names_types) -> str:
    """The graph namespace of a bag's channels [(topic, msgtype)]: NS of its /NS/measurement (JointState), or the
    default when there is none (fwt run --namespace NS records /NS/<x> and /NS/clock)."""
    from . import topics as T
    for topic, typ in names_types:
        parts = topic.split('/')
        if len(parts) == 3 and parts[2] == 'measurement' and typ == T.TYPES[T.MEASUREMENT]:
            return parts[1]
    return T.DEFAULT_NS


def read_raw(path, topics=None):
    """[(topic, msgtype, t_ns, raw bytes)] in file order for the given topics (None: all). Topics have their
    contract names (/fwt/<x>, /clock) whatever the namespace of the recorded graph (bag_namespace)."""
    from . import topics as T
    r = _open_reader(path)
    try:
        ns = bag_namespace([(c.topic, c.msgtype) for c in r.connections])
        name = {c.id: T.contract_name(c.topic, ns) for c in r.connections}
        conns = [c for c in r.connections if topics is None or name[c.id] in topics]
        out = []
        try:
            for c, t, raw in r.messages(connections=conns):
                out.append((name[c.id], c.msgtype, int(t), bytes(raw)))
        except Exception as exc:
            raise BagError(f'{path}: damaged bag ({" ".join(str(exc).split())}); try: fwt recover-bag {path}') \
                from None
        return out
    finally:
        r.close()


def _f64_multiarray(raw) -> np.ndarray | None:
    """Fast decode of std_msgs/Float64MultiArray data (little-endian CDR); None if unusual or damaged."""
    try:
        return _f64_multiarray_le(raw)
    except (struct.error, IndexError, ValueError):
        return None


def _f64_multiarray_le(raw) -> np.ndarray | None:
    if len(raw) < 4 or raw[1] != 1:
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
    msgs = read_raw(path, set(T.TYPES) - set(T.SCENE))     # the 3-D view is most of a bag's bytes, and unused here
    bd = BagData(path=str(path))
    by_topic: dict[str, list] = {}
    for topic, typ, t, raw in msgs:
        want = T.TYPES.get(topic)
        if want is not None and typ != want:
            raise BagError(f'{path}: topic {topic} holds {typ} messages; the fwt contract (docs/interfaces.md) '
                           f'has {want}: not an fwt bag, or from an incompatible version')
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
        hdr = str(getattr(nm[-1][1], 'data', '')).split(',')
        names = [h.split('[')[0] for h in hdr]
        units = {h.split('[')[0]: h.split('[')[1].rstrip(']') if '[' in h else '' for h in hdr}
    rows = []
    seen = set()
    for t, typ, raw in by_topic.get(T.OUTPUTS, []):
        a = _f64_multiarray(raw)
        if a is None:
            try:
                a = np.asarray(deserialize(raw, typ).data, dtype=float)
            except Exception as exc:  # noqa: BLE001 - rosbags raises several types for damaged CDR
                raise BagError(f'{path}: a {typ} message on {T.OUTPUTS} at t = {t / NS:.3f} s does not decode: '
                               f'{" ".join(str(exc).split())}') from None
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

    def fields(topic, rows, get):
        """get(msg) for every row; a message without the fields of the contract is a BagError."""
        out = []
        for t, m in rows:
            try:
                out.append(get(m))
            except (ValueError, IndexError, AttributeError, TypeError) as exc:
                raise BagError(f'{path}: {topic} message at t = {t / NS:.3f} s does not have the layout of '
                               f'docs/interfaces.md ({type(exc).__name__}: {exc})') from None
        return out

    def joint(m, name, attr):
        names = list(m.name)
        if name not in names:
            raise ValueError(f'no joint {name!r} in {names}')
        return getattr(m, attr)[names.index(name)]

    w = decoded(T.WIND)
    bd.wind = (np.array([t for t, _ in w]) / NS, np.array(fields(T.WIND, w, lambda m: m.vector.x), dtype=float))
    we = decoded(T.WAVE_ELEVATION)
    bd.wave_elevation = (np.array([t for t, _ in we]) / NS,
                         np.array(fields(T.WAVE_ELEVATION, we, lambda m: m.point.z), dtype=float))
    c = decoded(T.COMMAND)
    bd.command = {'t': np.array([t for t, _ in c]) / NS,
                  'pitch': np.array(fields(T.COMMAND, c, lambda m: joint(m, 'blade_pitch', 'position')), dtype=float),
                  'gen_torque': np.array(fields(T.COMMAND, c, lambda m: joint(m, 'generator', 'effort')),
                                         dtype=float)}
    me = decoded(T.MEASUREMENT)
    meas = fields(T.MEASUREMENT, me, lambda m: (m.velocity[0], m.position[1], m.velocity[2], m.position[2],
                                                m.effort[0]))
    meas = np.array(meas, dtype=float).reshape(-1, 5)
    bd.measurement = {'t': np.array([t for t, _ in me]) / NS, 'gen_speed': meas[:, 0], 'pitch': meas[:, 1],
                      'nacelle_velocity': meas[:, 2], 'nacelle_displacement': meas[:, 3],
                      'gen_torque': meas[:, 4]}
    st = decoded(T.STATE)
    n_dof = len(st[0][1].name) if st else 0
    sv = fields(T.STATE, st, lambda m: (np.asarray(m.position, dtype=float).reshape(n_dof),
                                        np.asarray(m.velocity, dtype=float).reshape(n_dof)))
    bd.state = {'t': np.array([t for t, _ in st]) / NS, 'names': list(st[0][1].name) if st else [],
                'q': np.array([a for a, _ in sv]).reshape(len(sv), n_dof),
                'qd': np.array([b for _, b in sv]).reshape(len(sv), n_dof)}
    rl = decoded(T.ROTOR_LOADS)
    tl = decoded(T.TOWER_BASE_LOADS)
    rot = np.array(fields(T.ROTOR_LOADS, rl, lambda m: (m.wrench.force.x, m.wrench.torque.x)), dtype=float)
    bd.loads = {'t': np.array([t for t, _ in rl]) / NS,
                'thrust': rot.reshape(-1, 2)[:, 0], 'aero_torque': rot.reshape(-1, 2)[:, 1],
                'tower_base_moment': np.array(fields(T.TOWER_BASE_LOADS, tl, lambda m: m.wrench.torque.y),
                                              dtype=float)}
    bd.clock = np.array([t for t, _ in decoded(T.CLOCK)]) / NS
    for _, m in decoded(T.SEA_STATE, dedupe=False):
        try:
            bd.sea_state = json.loads(m.data)
        except ValueError:
            bd.sea_state = {'description': m.data}
    for _, m in decoded(T.STATUS, dedupe=False):
        try:
            st_ = json.loads(m.data)
        except ValueError:
            st_ = None
        bd.status.append(st_ if isinstance(st_, dict) else {'state': 'unknown', 'message': m.data})
    return bd


# --- recovery -------------------------------------------------------------------------------------------
def _mcap_messages(path):
    """(schemas {id: (name, data)}, channels {id: (topic, schema_id)}, [(log_time, channel_id, data)]) of
    every complete record of an (uncompressed-chunk) mcap file, footer or not.

    A chunk cut short by a killed writer is read as far as its records are complete (the records of a
    chunk follow its 40-byte header back to back), so a bag cut anywhere keeps every message before
    the cut.  A record that does not parse (damaged bytes) ends the salvage at that point."""
    try:
        buf = read_input(str(path), 'an mcap file', MAX_RECOVER_BYTES, binary=True)
    except ConfigError as exc:
        raise BagError(str(exc)) from None
    if not buf.startswith(MCAP_MAGIC):
        raise BagError(f'{path}: not an mcap file (bad magic)')
    schemas, channels, msgs = {}, {}, []
    qos: dict = {}              # channel id -> the raw metadata map of its record

    def string(b, p, end):
        (n,) = struct.unpack_from('<I', b, p)
        if p + 4 + n > end:
            raise ValueError('string runs past its record')
        return bytes(b[p + 4:p + 4 + n]).decode('utf-8'), p + 4 + n

    def records(b, p, end):
        """(op, body start, body end) of each complete record in b[p:end]."""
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
            name, q = string(b, a + 2, z)
            _enc, q = string(b, q, z)
            (n,) = struct.unpack_from('<I', b, q)
            schemas[sid] = (name, bytes(b[q + 4:q + 4 + n]).decode('utf-8'))
        elif op == 0x04:
            cid, sid = struct.unpack_from('<HH', b, a)
            topic, q = string(b, a + 4, z)
            channels[cid] = (topic, sid)
            try:                              # metadata map: rosbag2's offered_qos_profiles (issue 20.4)
                _enc, q = string(b, q, z)
                (n,) = struct.unpack_from('<I', b, q)
                meta = bytes(b[q + 4:q + 4 + n])
                if q + 4 + n <= z:
                    qos[cid] = meta
            except (struct.error, ValueError, UnicodeDecodeError):
                pass
        elif op == 0x05:
            if z < a + 22:
                raise ValueError('message record shorter than its header')
            (cid,) = struct.unpack_from('<H', b, a)
            (log_time,) = struct.unpack_from('<Q', b, a + 6)
            msgs.append((log_time, cid, bytes(b[a + 22:z])))

    mv = memoryview(buf)
    pos, end = len(MCAP_MAGIC), len(buf)
    try:
        while pos + 9 <= end:
            op = mv[pos]
            (ln,) = struct.unpack_from('<Q', mv, pos + 1)
            a = pos + 9
            z = a + ln
            if op in (0x0F, 0x02):                    # DataEnd, Footer: the summary follows
                break
            if op == 0x06:                            # Chunk, complete or cut short
                q = a + 8 + 8 + 8 + 4
                if q + 4 > end:
                    break
                comp, q = string(mv, q, end)
                if q + 8 > end:
                    break
                (n,) = struct.unpack_from('<Q', mv, q)
                q += 8
                if comp:
                    raise BagError(f'{path}: compressed chunks ({comp}) cannot be salvaged')
                for op2, a2, z2 in records(mv, q, min(q + n, end)):
                    handle(mv, op2, a2, z2)
                if z > end:
                    break
            elif z > end:
                break
            else:
                handle(mv, op, a, z)
            pos = z
    except (struct.error, ValueError, UnicodeDecodeError, IndexError):
        pass                                          # damaged from here on: keep what came before
    _mcap_messages.qos = qos
    return schemas, channels, msgs


def _recovered_final_status(rows: list) -> None:
    """A recovered recording without a final /fwt/status (the recorder was killed) gets one, 'error' naming the
    recorder, at the last time of the recording: the bag then says that the run did not end normally
    (issue 20.5) instead of 'running'. Appended to ``rows`` (t, topic, msgtype, raw), which stay in order."""
    from . import cdr
    from . import topics as T
    status = [r for r in rows if r[1].endswith('/status') and r[2] == T.TYPES[T.STATUS]
              and (r[1] == T.STATUS or r[1].count('/') == 2)]
    if not status:
        return
    try:
        last = json.loads(cdr.read_string(status[-1][3]))
    except (ValueError, cdr.CdrError):
        return
    if last.get('state') in ('done', 'error', 'stopped'):
        return
    t = rows[-1][0]
    text = json.dumps({'state': 'error', 't': t / T.NS, 'k': None, 'by': 'fwt recover-bag',
                       'message': f'the recorder ended without closing the bag (killed?) at t = {t / T.NS:.3f} s; '
                                  f'recovered by fwt recover-bag, the run\'s own end is not recorded'})
    rows.append((t, status[-1][1], status[-1][2], cdr.string(text)))


def set_ros_distro(bag) -> None:
    """metadata.yaml says ``ros_distro: jazzy`` (the distro of the messages and QoS written; rosbags writes
    'rosbags'). Rewritten through a temporary file and a rename."""
    meta = Path(bag) / 'metadata.yaml'
    try:
        text = meta.read_text('utf-8')
    except OSError:
        return
    new = text.replace('ros_distro: rosbags', 'ros_distro: jazzy')
    if new != text:
        tmp = meta.with_suffix('.yaml.tmp')
        tmp.write_text(new, 'utf-8')
        os.replace(tmp, meta)


def _bag_root(p: Path) -> Path | None:
    """The bag directory that ``p`` (a directory or a storage file) belongs to, if it is inside one."""
    if p.is_dir():
        return p if ((p / 'metadata.yaml').exists() or _storage_files(p)) else None
    # a storage file: its folder only if that is a bag (not a folder of loose .mcap files)
    return p.parent if is_bag_dir(str(p.parent)) else None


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
    if not _exists(p):
        raise BagError(f'{path}: no such bag directory or file')
    files = [p] if not p.is_dir() else _storage_files(p)
    if not files:
        raise BagError(f'{path}: no .mcap or .db3 file to recover')
    if len(files) > 1:
        raise BagError(f'{path}: several storage files ({", ".join(f.name for f in files)}); give one of them')
    src = files[0]
    root = _bag_root(p) or (p if p.is_dir() else p.parent / p.stem)
    if out is not None and not str(out).strip():
        raise BagError(f'-o/--output: {out!r} is an empty path; expected a new bag directory')
    dst = Path(out).absolute() if out else root.parent / (root.name + '-recovered')
    try:                                # a name too long or a path too deep, before anything is looked up
        check_names(str(dst), f'-o/--output: {dst}', None, suffix='')
    except ConfigError as exc:
        raise BagError(str(exc)) from None
    if _exists(dst) or dst.is_symlink():
        raise BagError(f'{dst}: exists already; choose another output with -o')
    rr = os.path.realpath(root)
    if os.path.realpath(dst) == rr or os.path.realpath(dst).startswith(rr + os.sep):
        raise BagError(f'{dst}: lies inside the bag being recovered ({root}); choose an output outside it')
    other = enclosing_bag(str(dst))
    if other:
        raise BagError(f'-o/--output: {dst} lies inside the bag directory {other}; choose an output outside it')
    for d in [dst.parent] + list(dst.parent.parents):
        if d.exists():
            if not d.is_dir():
                raise BagError(f'{dst}: {d} is a regular file, not a directory')
            if not os.access(d, os.W_OK | os.X_OK):
                raise BagError(f'{dst}: cannot write under {d} (permission denied)')
            try:
                probe_directory(str(d), f'-o/--output: {dst}')
                check_names(str(dst), f'-o/--output: {dst}', str(d))
            except ConfigError as exc:
                raise BagError(str(exc)) from None
            break
    try:
        dst.parent.mkdir(parents=True, exist_ok=True)
        tmpdir = Path(tempfile.mkdtemp(prefix='.fwt-recover-', dir=str(dst.parent)))
    except OSError as exc:
        raise OutputError(str(dst), exc, False) from None
    ts = typestore()
    try:
        rows = []       # (t, topic, msgtype, raw)
        offered = {}    # topic -> [rosbags Qos] of the killed file's channel
        if src.suffix == '.mcap':
            from rosbags.rosbag2.storage_mcap import get_qos
            schemas, channels, msgs = _mcap_messages(src)
            plugin = StoragePlugin.MCAP
            for cid, meta in _mcap_messages.qos.items():
                if cid in channels:
                    try:
                        offered[channels[cid][0]] = get_qos(meta)
                    except Exception:  # noqa: BLE001 - a damaged profile: the channel is kept without it
                        pass
            for t, cid, raw in msgs:
                if cid in channels and channels[cid][1] in schemas:
                    topic, sid = channels[cid]
                    rows.append((t, topic, schemas[sid][0], raw))
        elif src.suffix == '.db3':
            plugin = StoragePlugin.SQLITE3
            try:
                with Reader(src) as r:
                    for c in r.connections:
                        offered[c.topic] = list(getattr(c.ext, 'offered_qos_profiles', []) or [])
                    for c, t, raw in r.messages():
                        rows.append((t, c.topic, c.msgtype, bytes(raw)))
            except Exception as exc:
                raise BagError(f'{src}: nothing recoverable ({exc})') from None
        else:
            raise BagError(f'{src}: unknown storage (expected .mcap or .db3)')
        if not rows:            # nothing to keep: leave nothing behind (a bag of 0 messages helps no one)
            raise BagError(f'{src}: no complete message to recover (the file is cut or damaged before its '
                           f'first message); nothing written')
        rows.sort(key=lambda r: r[0])
        _recovered_final_status(rows)
        staged = tmpdir / dst.name
        try:
            w = Writer(staged, version=9, storage_plugin=plugin)
            w.open()
            conns = {}
            for t, topic, typ, raw in rows:
                key = (topic, typ)
                if key not in conns:
                    conns[key] = w.add_connection(topic, typ, typestore=ts,
                                                  offered_qos_profiles=offered.get(topic, []))
                w.write(conns[key], t, raw)
            w.close()
            set_ros_distro(staged)
            os.chmod(staged, default_mode(directory=True))     # mkdtemp's 0700 would hide the bag from others
            for f in staged.iterdir():
                os.chmod(f, default_mode())
            os.replace(staged, dst)
        except Exception as exc:        # a full disk, a file over ulimit -f (rosbags may wrap the OSError)
            err = os_error_of(exc)
            if err is None or isinstance(exc, ConfigError):
                raise
            raise OutputError(str(dst), err, False, 'bag') from None
    finally:
        shutil.rmtree(tmpdir, ignore_errors=True)
    return str(dst), len(rows)
