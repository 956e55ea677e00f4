"""ROS 2 node ``recorder``: writes every fwt topic and /clock to a rosbag2 bag with rosbags.

* raw subscriptions: the exact wire bytes are stored (no re-serialisation, no slack bytes);
* bag timestamps are simulation time: the header stamp (or /clock time) of each message,
  the ``time`` channel for /fwt/outputs, the latest stamp seen for the latched strings;
  a message repeating the last stamp of its topic (start-up re-sends) is written once;
* storage mcap (default) or sqlite3; every ``flush_period`` seconds the pending mcap
  chunk is written out and flushed (sqlite3: committed), so a SIGKILLed recording keeps
  everything up to the last flush (``fwt recover-bag`` rebuilds the metadata);
* SIGINT/SIGTERM, or the plant's final /fwt/status: drain what has arrived, close the bag
  (metadata.yaml written), exit 0;
* once every required topic has a publisher it publishes /fwt/recorder/ready (latched);
  the plant (wait_for_recorder:=true) starts only after that.
"""
from __future__ import annotations

import json
import os
import sys
import time

from . import topics as T
from ._node import Stop, run_node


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


def _recorder(rt) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer

    from .bag import typestore
    from fwt_sim.schema import ConfigError
    path = rt.param('bag', '')
    if not path:
        raise ConfigError("parameter 'bag' is required (path of the bag directory to create)")
    storage = rt.param('storage', 'mcap', choices=('mcap', 'sqlite3'))
    topics = list(rt.param('topics', list(T.RECORDED + T.OPTIONAL)))
    require = list(rt.param('require', list(T.RECORDED)))
    flush_period = rt.param('flush_period', 1.0, 0.0, 3600.0, 's')
    drain_time = rt.param('drain_time', 0.5, 0.0, 60.0, 's')
    exit_on_end = rt.param('exit_on_plant_end', True)
    unknown = [t for t in topics + require if t not in T.TYPES]
    if unknown:
        raise ConfigError(f"parameter 'topics'/'require': unknown topic {unknown[0]}; accepted: "
                          f'{", ".join(sorted(T.TYPES))}')
    if os.path.exists(path):
        raise ConfigError(f"parameter 'bag': {path} exists already; give a new path")
    parent = os.path.dirname(os.path.abspath(path))
    os.makedirs(parent, exist_ok=True)

    ts = typestore()
    w = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP if storage == 'mcap' else StoragePlugin.SQLITE3)
    w.open()
    counts = {}
    try:
        subs = []
        for topic in topics:
            typ = T.TYPES[topic]
            conn = w.add_connection(topic, typ, typestore=ts)
            sub = rt.subscription(topic, raw=True)
            subs.append((topic, typ, conn, sub))
            counts[topic] = 0
        pub_ready = rt.publisher(T.RECORDER_READY)
        need = [s for (tp, _, _, s) in subs if tp in require]
        ready = False
        last = {tp: -1 for tp in topics}
        latest = [0]
        ending = None
        last_flush = time.monotonic()
        last_msg = time.monotonic()

        def drain() -> int:
            got = 0
            for topic, typ, conn, sub in subs:
                while True:
                    raw = rt.take(sub)
                    if raw is None:
                        break
                    got += 1
                    if typ in T.HEADER_FIRST:
                        t = T.header_stamp_ns(raw)
                        if t <= last[topic]:
                            continue
                        last[topic] = t
                        if t > latest[0]:
                            latest[0] = t
                    elif topic == T.OUTPUTS:
                        from .bag import _f64_multiarray, deserialize
                        a = _f64_multiarray(raw)
                        if a is None:
                            a = deserialize(raw, typ).data
                        t = T.stamp_ns(float(a[0]))
                        if t <= last[topic]:
                            continue
                        last[topic] = t
                    else:
                        t = latest[0]
                        if topic == T.STATUS and exit_on_end:
                            try:
                                st = json.loads(bytes(raw[8:]).rstrip(b'\x00').decode('utf-8', 'replace'))
                            except ValueError:
                                st = {}
                            if st.get('state') in ('done', 'error', 'stopped'):
                                nonlocal_end[0] = st.get('state')
                                t = max(t, T.stamp_ns(float(st.get('t', 0.0))))
                    w.write(conn, t, raw)
                    counts[topic] += 1
            return got

        nonlocal_end = [None]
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
                if nonlocal_end[0] and ending is None:
                    ending = now
                if ending is not None and now - last_msg >= drain_time:
                    break
                if not got:
                    rt.wait(0.05 if ending is not None else 0.1)
        except Stop:
            drain()
    finally:
        try:
            w.close()
        finally:
            total = sum(counts.values())
            rt.log(f'bag {path}: {total} messages ({", ".join(f"{k} {v}" for k, v in counts.items() if v)})')


if __name__ == '__main__':
    sys.exit(main())
