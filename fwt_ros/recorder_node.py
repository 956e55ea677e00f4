"""ROS 2 node ``recorder``: writes every fwt topic and /clock to a rosbag2 bag with rosbags.

* raw subscriptions: the exact wire bytes are stored (no re-serialisation, no slack bytes);
* bag timestamps are simulation time, and deterministic: the header stamp (or /clock time)
  of each message, the ``time`` channel for /fwt/outputs, 0 for the latched topics published
  once at start-up (/fwt/outputs/names, /fwt/sea_state, /fwt/scenario), the status's own
  ``t`` for /fwt/status, the event's stamp for /parameter_events; a message repeating the
  last stamp of its topic (start-up re-sends, heartbeats) is written once;
* /parameter_events: only the events that change or delete a parameter (for example a gain
  set during the run), not the declarations of the nodes' start-up; an event stamped more than
  an hour past the simulated time (a node not on sim time, such as a tool's own node, stamps the
  wall clock) is written at the latest simulated stamp, so the bag's span stays the run's;
* every topic's ``offered_qos_profiles`` (docs/interfaces.md) is in metadata.yaml, so
  ``ros2 bag play`` re-offers the latched topics as latched;
* the recorder is off the lockstep's critical path: it drains its subscriptions every
  ``poll_period`` of wall time (every message queued since is taken in one pass: KEEP_ALL
  reliable, nothing is lost) rather than waking up for each message;
* storage mcap (default) or sqlite3; every ``flush_period`` seconds the pending mcap
  chunk is written out and flushed (sqlite3: committed), so a SIGKILLed recording keeps
  everything up to the last flush (``fwt recover-bag`` rebuilds the metadata);
* SIGINT/SIGTERM, the plant's final /fwt/status, or a vanished plant (nothing from it for
  ``plant_timeout`` s): drain what has arrived, close the bag (metadata.yaml written);
* once every required topic has a publisher it publishes /fwt/recorder/ready (latched);
  the plant (wait_for_recorder:=true) starts only after that;
* the 3-D view (parameter ``scene``, default true): from every /fwt/state it makes /tf, /fwt/platform_pose
  and /fwt/markers with the state's stamp (fwt_compose/scene.py, the geometry the plant sends in
  /fwt/scenario), and /tf_static once at time 0; it writes them into the bag and publishes
  /fwt/platform_pose and /fwt/markers (tf2_msgs has no typesupport in the Jazzy wheels, so /tf and
  /tf_static are in the bag and the live view only). The scene is made in batches every
  ``scene_period`` s of wall time, off the lockstep's path like the rest of the recorder; the bag gets
  every state's, DDS the latest of each batch;
* ``foxglove_port`` >= 0 (``fwt run --foxglove``): a Foxglove WebSocket server on loopback streams
  what is written to the bag while the run goes on, each topic's latest message at most
  ``foxglove_rate`` times a second (fwt_ros/live_view.py).
"""
from __future__ import annotations

import json
import os
import sys
import time

from . import topics as T
from ._node import NodeError, PlantWatch, Stop, run_node

#: ns a /parameter_events stamp may lie ahead of the latest simulated stamp seen: a node's clock follows
#: the plant's stamps and trails them by the queues (seconds at most); a wall-clock stamp (1.7e9 s) is far off
WALL_CLOCK_MARGIN = 3600 * 1_000_000_000


def main(argv=None) -> int:
    return run_node('recorder', _recorder, argv)


def _flush(w) -> None:
    st = w.storage
    if hasattr(st, 'close_chunk'):      # mcap (rosbags internals, see ros2-wheels.md §3.4)
        if st.chunk.msgs:
            st.close_chunk()
            st.bio.flush()
    elif hasattr(st, 'conn'):           # sqlite3
        st.conn.commit()


def mcap_write(st):
    """``st.write`` of rosbags' McapWriter (pinned 0.11.9) in a few Python calls instead of some twenty: the
    same record bytes, chunk index and statistics (test/test_ros_view.py compares the files). About half the
    recorder's time per message went into the generic write."""
    import struct
    pack = struct.Struct('<BQHIQQ').pack          # Message record: opcode, length, channel, sequence, times
    stats = st.channel_stats
    close = st.close_chunk

    def write(conn, t: int, data) -> None:
        if t < st.message_start_time:
            st.message_start_time = t
        if t > st.message_end_time:
            st.message_end_time = t
        cid = conn.id
        stats[cid] += 1
        ch = st.chunk
        if t < ch.message_start_time:
            ch.message_start_time = t
        if t > ch.message_end_time:
            ch.message_end_time = t
        bio = ch.bio
        pos = bio.tell()
        ch.msgs[cid].append((t, pos))
        bio.write(pack(5, 22 + len(data), cid, 0, t, t))
        bio.write(data)
        if pos + 31 + len(data) > 2**20:
            close()
    return write


def _qos(topic):
    """rosbags Qos of a topic's offered profile (docs/interfaces.md)."""
    from rosbags.interfaces import Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
    d = T.qos_description(topic)
    inf = QosTime(0x7FFFFFFF, 0xFFFFFFFF)     # "infinite" as rosbag2 writes it
    return Qos(history=QosHistory[d['history'].upper()], depth=d['depth'],
               reliability=QosReliability[d['reliability'].upper()],
               durability=QosDurability[d['durability'].upper()], deadline=inf, lifespan=inf,
               liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=inf,
               avoid_ros_namespace_conventions=False)


#: node names of an fwt graph (fwt_studies.graph_spec.NODES): such a node in another namespace is another graph's
FWT_NODES = ('plant', 'environment', 'recorder', 'player', 'controller', 'controller_nacelle_feedback',
             'controller_discon')


def _own_graph(rt, ns: str):
    """mine(topic, raw): whether a message of a ROS 2 standard topic that every graph on the domain shares
    (/parameter_events, /rosout, /diagnostics) is one to record: not one of another fwt graph's, so that two
    namespaced graphs on one domain keep apart. Another graph's: from an fwt node (FWT_NODES) in another
    namespace, or from any node of a namespace where a plant has been seen; a tool's own node (a parameter
    client, ...) is recorded."""
    from .bag import deserialize
    others = {'at': -1.0, 'set': set()}

    def other_graphs() -> set:
        now = time.monotonic()
        if now - others['at'] > 1.0:
            others['at'] = now
            others['set'] |= {n_s.strip('/') for n, n_s in rt.node.get_node_names_and_namespaces()
                              if n == 'plant' and n_s.strip('/') != ns}        # sticky: a graph that ended too
        return others['set']

    def mine(topic, raw) -> bool:
        try:
            m = deserialize(raw, T.TYPES[topic])
        except Exception:  # noqa: BLE001 - not ours to judge
            return False
        if topic == T.PARAMETER_EVENTS:
            where, _, node = m.node.rpartition('/')                     # /NS/node
        elif topic == T.ROSOUT:
            where, _, node = m.name.rpartition('.')                     # logger NS.node
        else:
            where, _, node = (m.status[0].name.split(':')[0] if m.status else '').rpartition('/')
        where = where.strip('/').replace('.', '/')
        if where == ns:
            return True
        return node not in FWT_NODES and where not in other_graphs()
    return mine


def open_writer(path: str, storage: str, reserved: bool):
    """A rosbags Writer on ``path``. reserved: the directory exists already, empty, created by the caller
    (fwt run reserves the path atomically with mkdir before it starts the graph)."""
    from pathlib import Path

    from rosbags.rosbag2 import StoragePlugin, Writer
    plugin = StoragePlugin.MCAP if storage == 'mcap' else StoragePlugin.SQLITE3
    p = Path(path)
    if not reserved:
        w = Writer(p, version=9, storage_plugin=plugin)
        w.open()
        return w
    w = Writer(p.parent / (p.name + '.does-not-exist'), version=9, storage_plugin=plugin)
    w.path, w.metapath = p, p / 'metadata.yaml'        # rosbags internals (pinned 0.11.9)
    w.storage = w.STORAGE_PLUGINS[plugin](p, w.compression_mode)
    return w


def _recorder(rt) -> None:
    from . import cdr
    from .bag import deserialize, typestore
    from fwt_config.schema import ConfigError
    path = rt.param('bag', '')
    if not path:
        raise ConfigError("parameter 'bag' is required (path of the bag directory to create)")
    reserved = rt.param('bag_reserved', False, doc='the bag directory was created (empty) by fwt run')
    storage = rt.param('storage', 'mcap', choices=('mcap', 'sqlite3'))
    topics = list(rt.param('topics', list(T.RECORDED + T.OPTIONAL)))
    require = list(rt.param('require', list(T.RECORDED)))
    flush_period = rt.param('flush_period', 1.0, 0.0, 3600.0, 's')
    drain_time = rt.param('drain_time', 0.5, 0.0, 60.0, 's')
    poll_period = rt.param('poll_period', 0.02, 0.0, 1.0, 's')
    exit_on_end = rt.param('exit_on_plant_end', True)
    watch = PlantWatch(rt.param('plant_timeout', 3.0, 0.0, 3600.0, 's', doc='0: never give up on the plant'))
    with_scene = rt.param('scene', True, doc='write /tf, /tf_static, /fwt/platform_pose and /fwt/markers')
    scene_period = rt.param('scene_period', 0.1, 0.0, 10.0, 's', doc='wall time between scene batches')
    fox_port = rt.param('foxglove_port', -1, -1, 65535, doc='Foxglove WebSocket server port (-1: none, 0: any free)')
    fox_host = rt.param('foxglove_host', '127.0.0.1', doc='address the Foxglove server listens on')
    fox_rate = rt.param('foxglove_rate', 50.0, 0.1, 1000.0, 'Hz', doc='most messages per topic and second sent live')
    unknown = [t for t in topics + require if t not in T.TYPES]
    if unknown:
        raise ConfigError(f"parameter 'topics'/'require': unknown topic {unknown[0]}; accepted: "
                          f'{", ".join(sorted(T.TYPES))}')
    path = os.path.abspath(path)
    if reserved:
        if not os.path.isdir(path) or os.listdir(path):
            raise ConfigError(f"parameter 'bag': {path} is not an empty directory (bag_reserved is true)")
    else:
        if os.path.exists(path):
            raise ConfigError(f"parameter 'bag': {path} exists already; give a new path")
        parent = os.path.dirname(path)
        try:
            os.makedirs(parent, exist_ok=True)
        except OSError as exc:
            raise ConfigError(f"parameter 'bag': cannot create the directory {parent}: {exc.strerror}") from None
        if not os.access(parent, os.W_OK):
            raise ConfigError(f"parameter 'bag': {parent} is not writable")

    ts = typestore()
    try:
        w = open_writer(path, storage, reserved)
    except Exception as exc:  # rosbags raises WriterError, OSError, ...
        raise ConfigError(f"parameter 'bag': cannot create the bag {path}: {exc}") from None
    counts = {}
    live = None
    tmm = [2**63 - 1, 0]          # first and last bag time written (Writer.write would track them)
    plant_topics = {T.CLOCK, T.MEASUREMENT, T.STATE, T.OUTPUTS, T.STATUS, T.ROTOR_LOADS, T.TOWER_BASE_LOADS}
    try:
        subs = []
        ns = rt.namespace
        for topic in topics:
            typ = T.TYPES[topic]
            sub = rt.subscription(topic, raw=True)
            # the channel has the name on the wire (/NS/measurement under fwt run --namespace NS)
            conn = w.add_connection(sub.topic_name, typ, typestore=ts, offered_qos_profiles=[_qos(topic)])
            subs.append((topic, typ, conn, sub, topic in plant_topics))
            counts[topic] = 0
        mine = _own_graph(rt, ns)
        pub_ready = rt.publisher(T.RECORDER_READY)
        scene_conns, scene_pubs = {}, {}
        if with_scene:
            for topic in T.SCENE:
                scene_conns[topic] = w.add_connection(T.resolved(topic, ns), T.TYPES[topic], typestore=ts,
                                                      offered_qos_profiles=[_qos(topic)])
                counts[topic] = 0
            scene_pubs = {tp: rt.publisher(tp) for tp in (T.PLATFORM_POSE, T.MARKERS)}
        if fox_port >= 0:
            from .live_view import LiveView
            live = LiveView(fox_host, fox_port, topics + list(scene_conns), fox_rate)
            rt.log(f'live view (Foxglove WebSocket): {live.url}')
        scene = {'cdr': None, 'states': [], 'names': None, 'tmpl': None, 'next': 0.0}

        def put(topic, conn, t, raw):
            storage_write(conn, t, raw)
            wcounts[conn.id] += 1
            if t < tmm[0]:
                tmm[0] = t
            if t > tmm[1]:
                tmm[1] = t
            counts[topic] += 1

        def scene_geometry(raw):
            """The scene of the plant's /fwt/scenario (its 'scene' key); /tf_static written at time 0."""
            if not with_scene or scene['cdr'] is not None:
                return
            from fwt_compose.scene import from_dict
            from .scene_msgs import SceneCdr
            try:
                g = from_dict(json.loads(cdr.read_string(raw))['scene'])
            except (ValueError, KeyError, TypeError, cdr.CdrError) as exc:
                rt.log(f'{T.SCENARIO}: no scene geometry ({exc}); the bag gets no 3-D view', 'warning')
                scene['cdr'] = False
                return
            scene['cdr'] = SceneCdr(g)
            raw_static = scene['cdr'].tf_static()
            put(T.TF_STATIC, scene_conns[T.TF_STATIC], 0, raw_static)
            if live:
                live.log(T.TF_STATIC, raw_static, 0)

        def make_scene():
            """/tf, /fwt/platform_pose and /fwt/markers of the states taken since the last call."""
            sc, states = scene['cdr'], scene['states']
            if not sc or not states:
                return
            import numpy as np
            if scene['names'] is None:
                _t, _f, names, _p, _v, _e = cdr.read_joint_state(states[0][1])
                scene['names'] = tuple(names)
                scene['tmpl'] = cdr.joint_state_template(scene['names'], effort=False)
            n = len(scene['names'])
            tmpl = scene['tmpl']
            # the plant's states all have the template's shape: one numpy read of the batch (the first message
            # checked in full); any other layout is decoded one by one
            same = [(t, raw) for t, raw in states if len(raw) == tmpl.length]
            if same and tmpl.read(same[0][1]) is not None:
                buf = np.frombuffer(b''.join(raw for _, raw in same), dtype=np.uint8).reshape(len(same), -1)
                off = tmpl.slot_offsets[0]
                q = buf[:, off:off + 8 * n].copy().view('<f8')
                ts_ns = [t for t, _ in same]
            else:
                same, q, ts_ns = [], np.empty((0, n)), []
            if len(same) < len(states):
                rows = [q]
                for t, raw in states:
                    if len(raw) == tmpl.length and same:
                        continue
                    _t, _f, names, pos, _v, _e = cdr.read_joint_state(raw)
                    if tuple(names) == scene['names']:
                        ts_ns.append(t)
                        rows.append(np.asarray(pos, dtype=float)[None, :n])
                q = np.concatenate(rows)
            states.clear()
            if not ts_ns:
                return
            order = np.argsort(ts_ns, kind='stable')
            ts_ns, q = [ts_ns[i] for i in order], q[order]
            out = sc.messages(scene['names'], ts_ns, q)
            for topic, raws in out.items():
                conn = scene_conns[topic]
                for t, raw in zip(ts_ns, raws):
                    put(topic, conn, t, raw)
                # DDS and the live view get the latest state of each batch (scene_period): a view, not a record
                pub = scene_pubs.get(topic)
                if pub is not None:
                    pub.publish(raws[-1])
                if live:
                    live.log(topic, raws[-1], ts_ns[-1])
        need = [s for (tp, _, _, s, _) in subs if tp in require]
        ready = False
        last = {tp: -1 for tp in topics}
        latest = [0]
        plant_t = [0]                 # the latest stamp of a plant message (the time the plant reached)
        wall_warned = [False]
        ending = None
        last_flush = time.monotonic()
        last_msg = time.monotonic()
        # rosbags' Writer.write adds only checks per message; the mcap storage's own write, a faster copy
        storage_write = mcap_write(w.storage) if storage == 'mcap' else w.storage.write
        wcounts = w.counts
        end_state = [None]
        end_t = [0]
        step_topics = [tp for tp in (T.CLOCK, T.WIND, T.MEASUREMENT, T.COMMAND, T.STATE, T.OUTPUTS, T.ROTOR_LOADS,
                                     T.TOWER_BASE_LOADS) if tp in topics]

        def own_final(state: str, message: str) -> None:
            """The bag's final /fwt/status when the plant's never came (the recorder stops or fails first):
            says who ended the recording (issue 20.5), at the last simulated time the plant reached."""
            if end_state[0] or T.STATUS not in topics:
                return
            from ._node import status_text
            conn = next(c for tp, _typ, c, _s, _p in subs if tp == T.STATUS)
            t = plant_t[0]
            raw = T.Packer().string(status_text(state, t / T.NS, None, message, by='recorder'))
            storage_write(conn, t, raw)
            wcounts[conn.id] += 1
            counts[T.STATUS] += 1
            tmm[0], tmm[1] = min(tmm[0], t), max(tmm[1], t)

        def complete() -> bool:
            """After a 'done' status: every step topic has reached the final stamp (a reliable sample the
            transport had to resend may arrive after the status)."""
            return end_state[0] != 'done' or all(last[tp] >= end_t[0] for tp in step_topics)

        def drain() -> int:
            got = 0
            for topic, typ, conn, sub, from_plant in subs:
                msgs = rt.take_all(sub)
                if not msgs:
                    continue
                got += len(msgs)
                if from_plant:
                    if topic == T.MEASUREMENT:
                        watch.arm()          # the plant is stepping
                    watch.seen()
                for raw in msgs:
                    if topic in T.SHARED and not mine(topic, raw):
                        continue                # another graph's (namespace) on this domain
                    if topic == T.DIAGNOSTICS:
                        t = T.header_stamp_ns(raw)      # every status change, at its simulated time
                    elif typ in T.HEADER_FIRST:
                        t = T.header_stamp_ns(raw)
                        if t <= last[topic]:
                            continue
                        last[topic] = t
                        if t > latest[0]:
                            latest[0] = t
                        if from_plant and t > plant_t[0]:
                            # the plant's own stamps: the inputs run ahead of it (the environment's look-ahead)
                            plant_t[0] = t
                            watch.t_sim = t / T.NS
                    elif topic == T.OUTPUTS:
                        from .bag import _f64_multiarray
                        a = _f64_multiarray(raw)
                        if a is None:
                            a = deserialize(raw, typ).data
                        t = T.stamp_ns(float(a[0]))
                        if t <= last[topic]:
                            continue
                        last[topic] = t
                    elif topic in T.STARTUP_LATCHED:
                        t = 0
                    elif topic == T.STATUS:
                        try:
                            st = json.loads(cdr.read_string(raw))
                        except (ValueError, cdr.CdrError):
                            st = {}
                        t = T.stamp_ns(float(st.get('t', 0.0) or 0.0))
                        if exit_on_end and st.get('state') in ('done', 'error', 'stopped'):
                            end_state[0] = st.get('state')
                            end_t[0] = t
                    elif topic == T.PARAMETER_EVENTS:
                        try:
                            ev = deserialize(raw, typ)
                        except Exception:  # noqa: BLE001 - not ours to judge
                            continue
                        if not (len(ev.changed_parameters) or len(ev.deleted_parameters)):
                            continue           # declarations at start-up
                        t = ev.stamp.sec * T.NS + ev.stamp.nanosec or latest[0]
                        if t > latest[0] + WALL_CLOCK_MARGIN:
                            # not the simulated time (a node off sim time, or not ours): written at the
                            # latest sim stamp, so that the bag's time span stays the run's
                            if not wall_warned[0]:
                                wall_warned[0] = True
                                rt.log(f'{T.PARAMETER_EVENTS}: an event of {ev.node} stamped {t / T.NS:.0f} s, '
                                       f'not on the simulated time (at {latest[0] / T.NS:.3f} s); written at the '
                                       f'simulated time (warned once per run)', 'warning')
                            t = latest[0]
                    else:
                        t = latest[0]
                    put(topic, conn, t, raw)
                    if live:
                        live.log(topic, raw, t)
                    if topic == T.STATE and with_scene:
                        scene['states'].append((t, raw))
                    elif topic == T.SCENARIO:
                        scene_geometry(raw)
            rt.set_sim_time(latest[0])
            if live:
                live.tick()
            now = time.monotonic()
            if scene['states'] and now >= scene['next']:
                scene['next'] = now + scene_period
                make_scene()
            return got

        try:
            while True:
                if not ready and all(s.get_publisher_count() >= 1 for s in need):
                    ready = True
                    pub_ready.publish(T.Packer().string('ready'))
                got = drain()
                now = time.monotonic()
                if got:
                    last_msg = now
                if flush_period and now - last_flush >= flush_period:
                    _flush(w)
                    last_flush = now
                if end_state[0] and ending is None:
                    ending = now
                if ending is not None and now - last_msg >= drain_time and (complete() or now - ending > 10.0):
                    break
                if ending is None:
                    watch.check()
                if got and poll_period > 0:
                    rt.sleep(poll_period)
                elif not got:
                    rt.wait(0.05 if ending is not None else 0.1)
        except Stop as exc:
            drain()
            own_final('stopped', f'recorder stopped by {exc} before the plant\'s final status')
        except NodeError as exc:
            drain()
            own_final('error', f'recorder: {exc}')
            raise
        finally:
            make_scene()
    finally:
        try:
            if live:
                live.close()
            w.min_timestamp = min(w.min_timestamp, tmm[0])
            w.max_timestamp = max(w.max_timestamp, tmm[1])
            w.close()
            from .bag import set_ros_distro
            set_ros_distro(path)
        finally:
            total = sum(counts.values())
            rt.log(f'bag {path}: {total} messages ({", ".join(f"{k} {v}" for k, v in counts.items() if v)})')


if __name__ == '__main__':
    sys.exit(main())
