"""Bag defects (issue 11): truncated recordings, bags with fwt topic names but other content, and the
rules of `fwt recover-bag` (never writes inside the input bag, never replaces an existing path).

The bags are real rosbag2 files written with rosbags' Writer (the recorder node's writer), with real
CDR from the Jazzy typestore; the damage is done to the bytes on disk, as a killed writer or a broken
disk would.  `fwt analyze`/`compare` run as subprocesses: a defect must give a non-zero status and one
line naming the bag (and the topic), never a traceback.
"""
from __future__ import annotations

import os
import struct
import subprocess
import sys

import numpy as np
import pytest

from fwt_ros.bag import MCAP_MAGIC, BagError, read_bag, recover_bag, typestore

FWT = [sys.executable, '-m', 'fwt_cli.main']
N_MSG = 3000


def _write_bag(path, n=N_MSG, wrong_wind_type=False, cmd_names=('blade_pitch', 'generator'),
               bad_outputs=False):
    """A small fwt-like bag: /fwt/wind, /fwt/command, /fwt/outputs(+names), one message each per step."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    ts = typestore()
    V3 = ts.types['geometry_msgs/msg/Vector3Stamped']
    JS = ts.types['sensor_msgs/msg/JointState']
    Hd = ts.types['std_msgs/msg/Header']
    Tm = ts.types['builtin_interfaces/msg/Time']
    F64 = ts.types['std_msgs/msg/Float64MultiArray']
    Lay = ts.types['std_msgs/msg/MultiArrayLayout']
    Str = ts.types['std_msgs/msg/String']
    w = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    w.open()
    wind_type = 'std_msgs/msg/String' if wrong_wind_type else 'geometry_msgs/msg/Vector3Stamped'
    cw = w.add_connection('/fwt/wind', wind_type, typestore=ts)
    cc = w.add_connection('/fwt/command', 'sensor_msgs/msg/JointState', typestore=ts)
    co = w.add_connection('/fwt/outputs', 'std_msgs/msg/Float64MultiArray', typestore=ts)
    cn = w.add_connection('/fwt/outputs/names', 'std_msgs/msg/String', typestore=ts)
    w.write(cn, 0, ts.serialize_cdr(Str(data='time[s],wind[m/s]'), 'std_msgs/msg/String'))
    for k in range(n):
        t = k * 50_000_000
        hd = Hd(stamp=Tm(sec=t // 10**9, nanosec=t % 10**9), frame_id='world')
        if wrong_wind_type:
            w.write(cw, t, ts.serialize_cdr(Str(data='16'), 'std_msgs/msg/String'))
        else:
            w.write(cw, t, ts.serialize_cdr(V3(header=hd, vector=ts.types['geometry_msgs/msg/Vector3'](
                x=16.0, y=0.0, z=0.0)), 'geometry_msgs/msg/Vector3Stamped'))
        w.write(cc, t, ts.serialize_cdr(JS(header=hd, name=list(cmd_names), position=np.array([0.2, 0.0]),
                                           velocity=np.array([]), effort=np.array([0.0, 4e4])),
                                        'sensor_msgs/msg/JointState'))
        raw = ts.serialize_cdr(F64(layout=Lay(dim=[], data_offset=0), data=np.array([t / 1e9, 16.0])),
                               'std_msgs/msg/Float64MultiArray')
        w.write(co, t, raw[:-9] if bad_outputs else raw)
    w.close()
    return path


def _message_ends(mcap: bytes):
    """End offsets of the message records of an uncompressed mcap file, in file order."""
    ends, pos = [], len(MCAP_MAGIC)
    while pos + 9 <= len(mcap):
        op = mcap[pos]
        (ln,) = struct.unpack_from('<Q', mcap, pos + 1)
        if op == 0x06:
            q = pos + 9 + 28
            (n,) = struct.unpack_from('<I', mcap, q)
            q += 4 + n
            (clen,) = struct.unpack_from('<Q', mcap, q)
            q += 8
            p2, stop = q, q + clen
            while p2 + 9 <= stop:
                (l2,) = struct.unpack_from('<Q', mcap, p2 + 1)
                if mcap[p2] == 0x05:
                    ends.append(p2 + 9 + l2)
                p2 += 9 + l2
        elif op in (0x0F, 0x02):
            break
        pos += 9 + ln
    return ends


@pytest.fixture(scope='module')
def good_bag(tmp_path_factory):
    return _write_bag(tmp_path_factory.mktemp('bags') / 'good')


@pytest.mark.parametrize('fraction', [0.1, 0.5, 0.9, 0.999])
def test_recover_keeps_every_complete_record(tmp_path, good_bag, fraction):
    """A bag cut at 10, 50, 90 and 99.9 % of its mcap keeps exactly the messages whose records end
    before the cut (counted independently on the intact file), including those of the cut chunk."""
    src = next(p for p in os.listdir(good_bag) if p.endswith('.mcap'))
    data = (good_bag / src).read_bytes()
    cut = int(len(data) * fraction)
    expected = sum(1 for e in _message_ends(data) if e <= cut)
    assert expected > 0
    bag = tmp_path / 'cut'
    bag.mkdir()
    (bag / 'cut.mcap').write_bytes(data[:cut])
    before = sorted(os.listdir(bag))
    out, n = recover_bag(bag)
    assert n == expected, (n, expected)
    assert sorted(os.listdir(bag)) == before            # nothing written inside the input bag
    b = read_bag(out)
    assert b.counts['/fwt/wind'] >= (expected - 1) // 3 - 1


def test_recover_never_writes_inside_or_over(tmp_path, good_bag):
    src = tmp_path / 'cut'
    src.mkdir()
    mcap = next(p for p in os.listdir(good_bag) if p.endswith('.mcap'))
    (src / 'cut.mcap').write_bytes((good_bag / mcap).read_bytes()[:20000])
    with pytest.raises(BagError, match='inside the bag being recovered'):
        recover_bag(src, src / 'inner')
    with pytest.raises(BagError, match='inside the bag being recovered'):
        recover_bag(src / 'cut.mcap', src / 'x')
    (tmp_path / 'taken').mkdir()
    with pytest.raises(BagError, match='exists already'):
        recover_bag(src, tmp_path / 'taken')
    with pytest.raises(BagError, match='cannot create files under /proc'):     # root passes os.access there
        recover_bag(src, '/proc/x')
    with pytest.raises(BagError, match='inside the bag directory'):             # into another bag
        recover_bag(src, good_bag / 'sub')
    (tmp_path / 'head').mkdir()
    (tmp_path / 'head' / 'head.mcap').write_bytes((good_bag / mcap).read_bytes()[:40])   # before any message
    with pytest.raises(BagError, match='no complete message to recover'):
        recover_bag(tmp_path / 'head', tmp_path / 'head-out')
    assert not (tmp_path / 'head-out').exists()
    out, n = recover_bag(src / 'cut.mcap')               # a storage file: the output goes beside the bag
    assert os.path.dirname(out) == str(tmp_path) and n > 0


def test_damaged_records_end_the_salvage_cleanly(tmp_path, good_bag):
    """Garbage in the middle of the file (a torn write): the messages before it are kept, no exception."""
    mcap = next(p for p in os.listdir(good_bag) if p.endswith('.mcap'))
    data = bytearray((good_bag / mcap).read_bytes())
    mid = len(data) // 2
    data[mid:mid + 64] = b'\xff' * 64
    bag = tmp_path / 'torn'
    bag.mkdir()
    (bag / 'torn.mcap').write_bytes(bytes(data[:mid + 2000]))
    _out, n = recover_bag(bag)
    assert 0 < n <= N_MSG * 3 + 1


def _analyze(path, *extra):
    return subprocess.run([*FWT, 'analyze', str(path), '--no-plot', *extra], capture_output=True, text=True,
                          timeout=120)


@pytest.mark.parametrize('kind,needle', [
    ('wrong_wind_type', 'topic /fwt/wind holds std_msgs/msg/String messages'),
    ('no_joint_names', "/fwt/command message at t = 0.000 s does not have the layout"),
    ('bad_outputs', '/fwt/outputs'),
])
def test_analyze_foreign_content(tmp_path, kind, needle):
    kw = {'wrong_wind_type': {'wrong_wind_type': True}, 'no_joint_names': {'cmd_names': ('a', 'b')},
          'bad_outputs': {'bad_outputs': True}}[kind]
    bag = _write_bag(tmp_path / kind, n=20, **kw)
    r = _analyze(bag)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and 'Traceback' not in r.stderr, r.stderr
    assert needle in lines[0] and str(bag) in lines[0], r.stderr


def test_analyze_truncated_bag_suggests_recover(tmp_path, good_bag):
    import shutil
    bag = tmp_path / 'trunc'
    shutil.copytree(good_bag, bag)
    mcap = next(p for p in os.listdir(bag) if p.endswith('.mcap'))
    data = (bag / mcap).read_bytes()
    (bag / mcap).write_bytes(data[:len(data) // 2])      # metadata.yaml still there, file cut
    r = _analyze(bag)
    assert r.returncode == 2 and 'fwt recover-bag' in r.stderr and 'Traceback' not in r.stderr, r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
