"""ROS 2 nodes ``controller`` (baseline gain-scheduled PI, fwt_controller.baseline) and
``controller_nacelle_feedback`` (PI plus nacelle-velocity feedback,
fwt_controller.floating_feedback).

Only the topic contract (docs/interfaces.md): for every /fwt/measurement stamped t_k,
publish one /fwt/command stamped t_k. The controller state is reset from the first
measurement (generator speed, applied pitch, applied generator torque), exactly as
fwt_sim.simulate resets it from the initial state.
"""
from __future__ import annotations

import json
import sys

from . import topics as T
from ._node import NodeError, run_node, scenario_param


def main(argv=None) -> int:
    return run_node('controller', lambda rt: _controller(rt, None), argv)


def main_nacelle_feedback(argv=None) -> int:
    return run_node('controller_nacelle_feedback', lambda rt: _controller(rt, 'nacelle_feedback'), argv)


def _controller(rt, force_kind) -> None:
    from fwt_controller.baseline import Measurement
    from fwt_sim.scenario import build_controller

    kind = force_kind or rt.param('kind', 'baseline', choices=('baseline', 'nacelle_feedback'))
    scn = scenario_param(rt, {'controller': {'kind': kind}})
    min_subs = rt.param('min_command_subscribers', 1, 1, 100)
    startup_timeout = rt.param('startup_timeout', 30.0, 0.1, 3600.0, 's')
    exit_on_end = rt.param('exit_on_plant_end', True)
    ctl = build_controller(scn)
    pk = T.Packer()
    pub = rt.publisher(T.COMMAND)
    sub = rt.subscription(T.MEASUREMENT)
    sub_status = rt.subscription(T.STATUS)
    rt.wait_until(lambda: pub.get_subscription_count() >= min_subs, startup_timeout,
                  f'{T.COMMAND}: fewer than {min_subs} subscriber(s) after {startup_timeout:g} s '
                  f'(is the plant running on this ROS_DOMAIN_ID?)')
    last = -1
    cache = None
    started = False
    try:
        while True:
            for s in rt.take_all(sub_status):
                st = json.loads(s.data).get('state')
                if exit_on_end and st in ('done', 'error', 'stopped'):
                    return
            msgs = rt.take_all(sub)
            for m in msgs:
                try:
                    t_ns, w, pitch, nv, torque = T.unpack_measurement(m)
                except T.ContractError as exc:
                    raise NodeError(str(exc)) from None
                if t_ns <= last:
                    if t_ns == last and cache is not None:
                        pub.publish(cache)  # repeated measurement (start-up re-send): same answer
                    continue
                if not started:
                    ctl.reset(gen_speed=w, pitch=pitch, gen_torque=torque)
                    started = True
                c = ctl.step(Measurement(t_ns / T.NS, w, pitch, nv))
                cache = pk.command(t_ns, c.pitch, c.gen_torque)
                pub.publish(cache)
                last = t_ns
            if not msgs:
                rt.wait(1.0)
    finally:
        rt.flush_publishers(2.0)


if __name__ == '__main__':
    sys.exit(main())
