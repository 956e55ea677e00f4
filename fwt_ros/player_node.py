"""ROS 2 node ``player``: replays recorded topics of a bag in step with the plant's clock.

Default: /fwt/wind only, so that a second controller sees exactly the disturbance of an
earlier run (the recorded wire bytes are published unchanged: bit-identical samples).
Like the environment node it publishes ``lookahead`` seconds ahead of the latest /clock;
it replaces the environment node in a run (``fwt run --replay-wind BAG``).

Parameters: bag (required), topics (default ['/fwt/wind']), duration (s; if > 0 the bag
must cover it), lookahead (s), startup_timeout (s), exit_on_plant_end.
"""
from __future__ import annotations

import sys

import numpy as np

from . import topics as T
from ._node import run_node


def main(argv=None) -> int:
    return run_node('player', _player, argv)


def _player(rt) -> None:
    from .bag import read_raw
    from fwt_config.schema import ConfigError

    from .environment_node import feed
    path = rt.param('bag', '')
    if not path:
        raise ConfigError("parameter 'bag' is required (a bag recorded by fwt run)")
    topics = list(rt.param('topics', [T.WIND]))
    duration = rt.param('duration', 0.0, 0.0, 1e6, 's')
    lookahead = rt.param('lookahead', 10.0, 0.0, 1e6, 's')
    startup_timeout = rt.param('startup_timeout', 30.0, 0.1, 3600.0, 's')
    exit_on_end = rt.param('exit_on_plant_end', True)
    poll = rt.param('poll_period', 0.01, 0.0, 1.0, 's')
    plant_timeout = rt.param('plant_timeout', 3.0, 0.0, 3600.0, 's', doc='0: never give up on the plant')
    bad = [t for t in topics if t not in T.INPUTS]
    if bad:
        raise ConfigError(f"parameter 'topics': {bad[0]} cannot be replayed; accepted: "
                          f'{", ".join(T.INPUTS)}')
    msgs = read_raw(path, set(topics))
    streams = []
    for topic in topics:
        rows = {}
        for tp, typ, t, raw in msgs:
            if tp == topic:
                if typ != T.TYPES[topic]:
                    raise ConfigError(f'{path}: {topic} has type {typ}; expected {T.TYPES[topic]}')
                rows.setdefault(T.header_stamp_ns(raw), raw)   # first message per stamp
        if not rows:
            if topic == T.WIND:
                raise ConfigError(f'{path}: no {topic} messages to replay')
            continue
        stamps = np.array(sorted(rows), dtype=np.int64)
        if duration > 0 and stamps[-1] < T.stamp_ns(duration) - 1000:
            raise ConfigError(f'{path}: {topic} ends at t = {stamps[-1] / T.NS:g} s; the run needs samples '
                              f'up to t = {duration:g} s (shorten the run or record a longer one)')
        data = [rows[int(s)] for s in stamps]
        streams.append((rt.publisher(topic), stamps, lambda i, d=data: d[i]))
    start = None
    scenario = rt.param('scenario', '', doc="scenario of the run (fwt run sets it): its waves are published "
                        "(/fwt/wave_elevation, /fwt/sea_state) unless the bag's are replayed; '': none")
    if scenario and T.WAVE_ELEVATION not in topics and streams:
        from fwt_compose.scenario import load_scenario
        from fwt_sim.variant import MODELS
        from .environment_node import wave_streams
        model = rt.param('model', '', choices=('', *MODELS), doc="degrees of freedom ('': the scenario's)")
        over = {'duration': duration} if duration > 0 else {}
        if model:
            over['variant'] = {'model': model}
        scn = load_scenario(scenario, over or None)
        n = int(round(scn.duration / scn.dt))
        times = np.arange(n + 1) * scn.dt             # the grid of fwt_compose.simulate.run (t0 = 0)
        more, start = wave_streams(rt, scn, T.Packer(), times,
                                   np.array([T.stamp_ns(t) for t in times], dtype=np.int64))
        streams += more
    rt.log(f'replaying {", ".join(f"{t}" for t in topics)} from {path}')
    feed(rt, streams, lookahead, startup_timeout, exit_on_end, poll, plant_timeout, None, start)


if __name__ == '__main__':
    sys.exit(main())
