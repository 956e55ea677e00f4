"""ROS 2 node ``environment``: publishes the exogenous inputs of a scenario from fwt_env.

* /fwt/wind (geometry_msgs/Vector3Stamped): vector.x = rotor-effective wind speed (m/s,
  +x downwind, frame ``world``) at the stamp t_k = k·dt, for k = 0..n;
* /fwt/wave_elevation (geometry_msgs/PointStamped): point.z = free-surface elevation (m)
  at the platform (x = 0), and /fwt/sea_state (std_msgs/String, latched, once): JSON of the
  sea state, only if the scenario has a ``waves`` block.

The samples are the ones fwt_compose.simulate.run uses (the same vectorised call on the same
time grid), so the graph and the in-process run see bit-identical inputs. Inputs are
exogenous, so the node publishes ahead of the plant: it keeps ``lookahead`` seconds of
samples published beyond the latest /clock it has seen, and is not on the lockstep
critical path. The topics are RELIABLE, KEEP_ALL, TRANSIENT_LOCAL: a late-joining plant
or recorder still receives every sample.
"""
from __future__ import annotations

import json
import sys

import numpy as np

from . import topics as T
from ._node import PlantWatch, ScenarioCheck, run_node, scenario_param


def main(argv=None) -> int:
    return run_node('environment', _environment, argv)


def feed(rt, streams, lookahead: float, startup_timeout: float, exit_on_end: bool,
         poll_period: float = 0.01, plant_timeout: float = 3.0, check=None, start=None) -> None:
    """Publish time-ordered samples ahead of the plant's clock.

    streams: list of (publisher, stamps_ns (sorted int array), make(i) -> message or bytes).
    The clock is polled every ``poll_period`` s of wall time (only its latest value is kept)
    rather than handled message by message: the node stays off the CPU the lockstep needs.
    check: a ScenarioCheck that must pass before anything is published. A plant that sends
    nothing (not even its 0.5 s /clock heartbeat) for ``plant_timeout`` s is taken as gone.
    """
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    latest_only = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE)
    from . import cdr
    sub_clock = rt.subscription(T.CLOCK, raw=True, qos=latest_only)
    sub_status = rt.subscription(T.STATUS, raw=True)
    watch = PlantWatch(plant_timeout)
    rt.wait_until(lambda: sub_clock.get_publisher_count() >= 1 and (check is None or check.poll()), startup_timeout,
                  lambda: f'no publisher on {T.CLOCK} within {startup_timeout:g} s (is the plant running on this '
                  f'ROS_DOMAIN_ID?)' if check is None or check.ok else
                  f'no message on {T.SCENARIO} within {startup_timeout:g} s (is the plant running on this '
                  f'ROS_DOMAIN_ID?)')
    if start is not None:
        start()
    ahead = int(lookahead * T.NS)
    pos = [0] * len(streams)
    clock = 0

    def publish_until(limit):
        for j, (pub, stamps, make) in enumerate(streams):
            i = pos[j]
            end = int(np.searchsorted(stamps, limit, side='right'))
            while i < end:
                pub.publish(make(i))
                i += 1
            pos[j] = i

    publish_until(clock + ahead)
    try:
        while True:
            for s in rt.take_all(sub_status):
                watch.seen()
                if exit_on_end and json.loads(cdr.read_string(s)).get('state') in ('done', 'error', 'stopped'):
                    return
            clocks = rt.take_all(sub_clock)
            if clocks:
                c = max(T.header_stamp_ns(m) for m in clocks)
                if c > 0:
                    watch.arm()              # the plant is stepping
                watch.seen(c / T.NS)
                rt.set_sim_time(c)
                if c > clock:
                    clock = c
                    publish_until(clock + ahead)
                if poll_period > 0:
                    rt.sleep(poll_period)
            else:
                watch.check()
                rt.wait(0.5)
    finally:
        rt.flush_publishers(2.0)


def _environment(rt) -> None:
    from fwt_compose.scenario import build_wind
    from fwt_config.schema import ConfigError
    duration = rt.param('duration', 0.0, 0.0, 1e6, 's')
    scn = scenario_param(rt, {'duration': duration} if duration > 0 else None)
    lookahead = rt.param('lookahead', 10.0, 0.0, 1e6, 's')
    startup_timeout = rt.param('startup_timeout', 30.0, 0.1, 3600.0, 's')
    exit_on_end = rt.param('exit_on_plant_end', True)
    poll = rt.param('poll_period', 0.01, 0.0, 1.0, 's')
    plant_timeout = rt.param('plant_timeout', 3.0, 0.0, 3600.0, 's', doc='0: never give up on the plant')
    n = int(round(scn.duration / scn.dt))
    times = 0.0 + np.arange(n + 1) * scn.dt          # the grid of fwt_compose.simulate.run (t0 = 0)
    v = np.asarray(build_wind(scn).speed(times), dtype=float)
    bad = np.flatnonzero(~np.isfinite(v) | (v < 0) | (v > 70.0))
    if bad.size:
        raise ConfigError(f"{scn.source}: key 'wind': wind speed {float(v[bad[0]]):g} m/s at t = "
                          f'{times[bad[0]]:g} s is out of range; expected [0, 70] m/s')
    stamps = np.array([T.stamp_ns(t) for t in times], dtype=np.int64)
    pk = T.Packer()
    streams = [(rt.publisher(T.WIND), stamps, lambda i: pk.wind(int(stamps[i]), v[i]))]
    more, start = wave_streams(rt, scn, pk, times, stamps)
    streams += more
    check = ScenarioCheck(rt, scn)
    feed(rt, streams, lookahead, startup_timeout, exit_on_end, poll, plant_timeout, check, start)


def wave_streams(rt, scn, pk, times, stamps):
    """(streams, start) of the scenario's sea: /fwt/wave_elevation on the control grid and a start() that
    publishes /fwt/sea_state (latched); ([], no-op) for a scenario without waves. The environment node and
    the player (a --replay-wind run: the waves still come from the scenario) use it."""
    from fwt_compose.scenario import build_waves
    waves = build_waves(scn)
    if waves is None or type(waves).__name__ == 'NoWaves':
        return [], lambda: None
    eta = np.asarray(waves.elevation(times), dtype=float)
    streams = [(rt.publisher(T.WAVE_ELEVATION), stamps, lambda i: pk.wave_elevation(int(stamps[i]), eta[i]))]
    sea = {k: v for k, v in scn.data['waves']['_raw'].items()}
    sea.update(description=getattr(waves, 'description', ''), Hs_m=float(getattr(waves, 'Hs', 0.0)))
    sea_pub = rt.publisher(T.SEA_STATE)

    def start():
        sea_pub.publish(pk.string(json.dumps(sea, default=str)))
    return streams, start


if __name__ == '__main__':
    sys.exit(main())
