"""The 3-D view and the live view (issue 20, items 7 and 8).

One short lockstep run of the node graph (real processes, a private ROS_DOMAIN_ID, LOCALHOST discovery)
with ``foxglove=PORT`` (``fwt run --foxglove PORT``), and a WebSocket client (the websockets package,
protocol foxglove.sdk.v1) that connects to the recorder's Foxglove server, subscribes to every channel and
collects what arrives while the graph runs. Then:

* the bag: /tf, /tf_static, /fwt/platform_pose and /fwt/markers, read back with rosbags, place every frame
  and part where the model's kinematics put them at each recorded /fwt/state (test/scene_check.py,
  tolerance 1e-9 m: float rounding);
* the live view: messages of the scene and of the main signals arrived during the run, each byte for byte
  the bag's message of the same topic and stamp, at most 50 a second per topic;
* the layout config/foxglove/fwt_layout.json names only topics and fields that the bag has.
The 9-DOF bag of test/test_ros_9dof.py gets the same scene check (every coordinate moves there).
"""
from __future__ import annotations

import json
import os
import re
import socket
import struct
import threading
import time

import pytest

from ros_helpers import domain_id, write_scenario
from scene_check import check_scene

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LAYOUT = os.path.join(ROOT, 'config', 'foxglove', 'fwt_layout.json')


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


class Client(threading.Thread):
    """Connects (retrying until ``stop``) to ws://127.0.0.1:port, subscribes to every advertised channel and
    keeps [(topic, log time ns, payload)] of every message received."""

    def __init__(self, port: int):
        super().__init__(daemon=True)
        self.port, self.stop, self.got, self.channels, self.error = port, threading.Event(), [], {}, None
        self.connected = threading.Event()

    def run(self):
        from websockets.sync.client import connect
        try:
            while not self.stop.is_set():
                try:
                    ws = connect(f'ws://127.0.0.1:{self.port}', subprotocols=['foxglove.sdk.v1'], open_timeout=2)
                except OSError:
                    self.stop.wait(0.05)     # the recorder has not started its server yet
                    continue
                with ws:
                    self.connected.set()
                    self._serve(ws)
                return
        except Exception as exc:  # noqa: BLE001 - reported by the test
            self.error = exc

    def _serve(self, ws):
        import websockets
        while not self.stop.is_set():
            try:
                m = ws.recv(timeout=0.2)
            except TimeoutError:
                continue
            except websockets.ConnectionClosed:
                return
            if isinstance(m, str):
                j = json.loads(m)
                if j.get('op') == 'advertise':
                    subs = []
                    for ch in j['channels']:
                        self.channels[ch['id']] = ch
                        subs.append({'id': ch['id'], 'channelId': ch['id']})
                    ws.send(json.dumps({'op': 'subscribe', 'subscriptions': subs}))
            elif m[0] == 1:                  # messageData: subscription id u32, log time u64, payload
                sid, t = struct.unpack_from('<IQ', m, 1)
                self.got.append((self.channels[sid]['topic'], t, bytes(m[13:])))


@pytest.fixture(scope='module')
def live_run(tmp_path_factory):
    from fwt_studies.launcher import run_graph
    d = tmp_path_factory.mktemp('view')
    scn = write_scenario(d, name='view', duration=10.0)
    bag = d / 'bag'
    port = _free_port()
    client = Client(port)
    client.start()
    t0 = time.time()
    try:
        r = run_graph(scn, bag=str(bag), domain_id=domain_id(), progress=False, foxglove=port,
                      log_dir=str(bag) + '.logs')
    finally:
        t1 = time.time()
        client.stop.set()
        client.join(5)
    assert r.rc == 0, (r.message, r.logs and {k: open(v).read()[-2000:] for k, v in r.logs.items()})
    return {'scn': scn, 'bag': bag, 'client': client, 'wall': (t0, t1), 'port': port}


def test_bag_has_the_moving_scene(live_run):
    """/tf, /tf_static, /fwt/platform_pose and /fwt/markers of the bag place the platform, tower base and top,
    nacelle and hub frames and the hull, tower, hub and blade markers where the model's kinematics put them at
    every recorded state (1e-9 m), one of each per /fwt/state, stamped like it."""
    assert check_scene(live_run['bag'], live_run['scn']) == 201


def test_live_view_streams_the_run(live_run):
    """A WebSocket client subscribed to the recorder's Foxglove server receives the scene and the main
    signals while the graph runs; every message is byte for byte the bag's message of that topic and stamp
    (log time = simulation time), at most 50 a second per topic, and the channels carry the ROS 2 types as
    ros2msg schemas."""
    from fwt_ros.bag import read_raw
    c = live_run['client']
    assert c.error is None and c.connected.is_set()
    topics = {ch['topic']: ch for ch in c.channels.values()}
    for topic, typ in (('/tf', 'tf2_msgs/msg/TFMessage'), ('/tf_static', 'tf2_msgs/msg/TFMessage'),
                       ('/fwt/markers', 'visualization_msgs/msg/MarkerArray'),
                       ('/fwt/platform_pose', 'geometry_msgs/msg/PoseStamped'),
                       ('/fwt/measurement', 'sensor_msgs/msg/JointState'),
                       ('/fwt/tower_base_loads', 'geometry_msgs/msg/WrenchStamped'),
                       ('/fwt/outputs', 'std_msgs/msg/Float64MultiArray')):
        assert topics[topic]['schemaName'] == typ and topics[topic]['encoding'] == 'cdr'
        assert topics[topic]['schemaEncoding'] == 'ros2msg'
    got = {}
    for topic, t, payload in c.got:
        got.setdefault(topic, {})[t] = payload
    bag = {}
    for topic, _typ, t, raw in read_raw(live_run['bag']):
        bag.setdefault(topic, {})[t] = raw
    for topic in ('/tf', '/tf_static', '/fwt/markers', '/fwt/platform_pose', '/fwt/measurement', '/fwt/command',
                  '/fwt/outputs', '/fwt/tower_base_loads', '/fwt/scenario'):
        assert got.get(topic), f'nothing received on {topic}: {sorted(got)}'
        for t, payload in got[topic].items():
            assert bag[topic][t] == payload, (topic, t)
    # each topic's latest message at most 50 times a second of wall time (the recorder's foxglove_rate): the
    # run took t1 - t0 s in all, start-up included; + 2 for the first and the last message
    t0, t1 = live_run['wall']
    for topic, msgs in got.items():
        if topic not in ('/tf_static', '/fwt/scenario', '/fwt/outputs/names', '/fwt/status'):   # latched: re-sent
            assert len(msgs) <= 50 * (t1 - t0) + 2, (topic, len(msgs), t1 - t0)


def _fields(typ: str) -> dict:
    from fwt_ros.bag import typestore
    return dict(typestore().fielddefs[typ][1])


def test_layout_names_what_the_bag_has(live_run):
    """config/foxglove/fwt_layout.json: a 3-D panel on the world frame with /fwt/markers, and plots of rotor
    speed, pitch, platform motion and the tower-base moment whose message paths resolve against the bag's
    types (every field exists; array indices inside the recorded arrays)."""
    from fwt_ros.bag import read_bag
    from fwt_ros import topics as T
    with open(LAYOUT, encoding='utf-8') as fh:
        lay = json.load(fh)
    cfg = lay['configById']
    scene = [v for k, v in cfg.items() if k.startswith('3D!')]
    assert len(scene) == 1 and scene[0]['followTf'] == 'world' and scene[0]['topics']['/fwt/markers']['visible']
    b = read_bag(live_run['bag'])
    paths = [p['value'] for k, v in cfg.items() if k.startswith('Plot!') for p in v['paths']]
    assert len(paths) >= 6
    for path in paths:
        m = re.fullmatch(r'(/[\w/]+?)\.(.+)', path)
        topic, rest = m.group(1), m.group(2)
        typ = T.TYPES[topic]
        assert b.counts.get(topic, 0) > 0 or topic == T.PLATFORM_POSE, path
        for part in rest.split('.'):
            name, idx = re.fullmatch(r'(\w+)(?:\[(\d+)\])?', part).groups()
            f = _fields(typ)
            assert name in f, path
            kind = f[name]
            if idx is not None:                  # a sequence: the index is inside what is recorded
                if topic == T.OUTPUTS:
                    assert int(idx) < len(b.outputs), path
                else:
                    assert int(idx) < 2, path
            if kind[0].name == 'NAME':          # a nested message: walk into it
                typ = kind[1]
            else:                               # a base type or a sequence of one: the path ends here
                assert part == rest.split('.')[-1], path
                assert (idx is None) == (kind[0].name == 'BASE'), path
    titles = ' '.join(v['title'] for k, v in cfg.items() if k.startswith('Plot!'))
    for word in ('rotor speed', 'pitch', 'platform', 'tower-base'):
        assert word in titles


def test_recorder_mcap_write_gives_rosbags_bytes(tmp_path):
    """The recorder's own mcap message write (fwt_ros.recorder_node.mcap_write) gives the same file as rosbags'
    McapWriter.write, byte for byte, chunk boundaries (1 MiB) and index included: 3000 messages of 50 B to 2 KB
    on three channels."""
    import numpy as np
    from fwt_ros.bag import typestore
    from fwt_ros.recorder_node import mcap_write, open_writer
    rng = np.random.default_rng(1)
    msgs = [(i % 3, 1000 * i, rng.integers(0, 255, 50 + (37 * i) % 2000, dtype=np.uint8).tobytes())
            for i in range(3000)]
    files = []
    for fast in (False, True):
        (tmp_path / str(fast)).mkdir()
        w = open_writer(str(tmp_path / str(fast) / 'b'), 'mcap', False)
        conns = [w.add_connection(f'/t{i}', 'std_msgs/msg/String', typestore=typestore()) for i in range(3)]
        write = mcap_write(w.storage) if fast else w.storage.write
        for c, t, data in msgs:
            write(conns[c], t, data)
            w.counts[conns[c].id] += 1
        w.close()
        files.append((tmp_path / str(fast) / 'b' / 'b.mcap').read_bytes())
    assert len(files[0]) > 3 * 2**20 and files[0] == files[1]
