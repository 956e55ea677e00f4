"""The live view of ``fwt run --foxglove``: a Foxglove WebSocket server (foxglove-sdk) inside the recorder.

Every topic the recorder writes into the bag has a channel of the same name, with its ROS 2 type as a
``ros2msg`` schema (from rosbags' type store) and the CDR bytes as they are (``cdr`` encoding), so one Foxglove
layout (config/foxglove/fwt_layout.json) serves the bag and the live view. Log times are simulation time (ns),
like the bag's.

The rate is bounded: each topic's latest message is sent at most ``rate`` times a second of wall time (50 Hz by
default, about what a screen shows), whatever the lockstep's speed. In lockstep at 2000 steps/s the live view
shows every 40th step, in real time every step (20 Hz); the bag has them all. So the cost stays a few hundred
messages a second, not ten per control step (measured: bench/bench_graph.py --view).

Why in the recorder (and not a node of its own): the recorder already receives every topic's bytes and makes
the 3-D scene; a separate node would add one more DDS reader to every plant topic (each publish of the plant
would then go to one more process) and one more process start per run, and it would make the scene twice.
The server runs its own threads (Rust); logging a message costs a few µs, and nothing when no client is
connected.

WebSocket has no latching: the latched topics (the scenario, the output names, /tf_static, the last status)
are logged again every ``RELATCH_PERIOD`` s of wall time, so a client that connects late still gets them.
"""
from __future__ import annotations

import time

from . import topics as T

RELATCH_PERIOD = 1.0      # s of wall time


class LiveView:
    """A Foxglove WebSocket server on ``host:port`` (port 0: any free port; ``.port`` is the one taken)."""

    def __init__(self, host: str, port: int, topics, rate: float = 50.0):
        import foxglove
        from foxglove import Channel, Schema

        from .bag import typestore
        ts = typestore()
        try:
            self.server = foxglove.start_server(name='fwt', host=host, port=port)
        except Exception as exc:  # noqa: BLE001 - the SDK raises RuntimeError and others
            from fwt_config.schema import ConfigError
            raise ConfigError(f"parameter 'foxglove_port': cannot listen on {host}:{port} "
                              f"({' '.join(str(exc).split())}); give a free port, or 0 for any") from None
        self.host, self.port = host, self.server.port
        self.channels = {}
        for topic in topics:
            typ = T.TYPES[topic]
            text, _ = ts.generate_msgdef(typ, ros_version=2)
            self.channels[topic] = Channel(topic, message_encoding='cdr',
                                           schema=Schema(name=typ, encoding='ros2msg', data=text.encode()))
        self.latched = {}
        self.pending = {}                  # topic -> (bytes, t_ns) of the latest message not sent yet
        self.period = 1.0 / rate
        self.due = {}                      # topic -> wall time its next message may go
        self.next_relatch = time.monotonic() + RELATCH_PERIOD

    @property
    def url(self) -> str:
        return f'ws://{self.host}:{self.port}'

    def log(self, topic: str, raw, t_ns: int) -> None:
        """Queue a message; a latched topic's goes at once (and is kept for late clients)."""
        if topic in T.LATCHED:
            ch = self.channels.get(topic)
            if ch is not None:
                self.latched[topic] = (bytes(raw), t_ns)
                ch.base.log(bytes(raw), t_ns, None)       # Channel.log without its per-call type checks
            return
        self.pending[topic] = (raw, t_ns)

    def tick(self) -> None:
        """Send each topic's latest message if its period has passed; re-log the latched topics every
        RELATCH_PERIOD s (late clients)."""
        now = time.monotonic()
        for topic in [tp for tp in self.pending if now >= self.due.get(tp, 0.0)]:
            raw, t = self.pending.pop(topic)
            ch = self.channels.get(topic)
            if ch is not None:
                ch.base.log(bytes(raw), t, None)
            self.due[topic] = now + self.period
        if now >= self.next_relatch:
            self.next_relatch = now + RELATCH_PERIOD
            for topic, (raw, t) in self.latched.items():
                self.channels[topic].base.log(raw, t, None)

    def close(self) -> None:
        self.due.clear()
        self.tick()                        # the last message of each topic
        for ch in self.channels.values():
            ch.close()
        self.server.stop()
