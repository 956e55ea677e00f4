"""ROS 2 node ``plant``: steps fwt_sim.plant.Plant and owns the simulated clock.

Thin adapter: receive (wind, command), call Plant.measure/record/step, publish. The step
order is exactly the one of fwt_sim.simulate.run, so the node graph reproduces the
in-process trajectories:

    measure(t_k) -> /fwt/measurement(t_k) -> controller -> /fwt/command(t_k)
    record(v_k, u_k) -> /fwt/outputs, loads;  step(v_k, v_k+1, u_k) -> t_k+1

Lockstep (real_time_factor = 0, default): step k runs only once the plant holds the
wind samples k and k+1 and the command stamped t_k (buffered by stamp; /clock is not
part of the handshake). Real time (real_time_factor > 0): step k runs at the wall time
(k+1)·dt/rtf after the start with the latest command received (zero-order hold).

Parameters: see config/ros/plant.yaml and docs/interfaces.md.
"""
from __future__ import annotations

import math
import sys
import time

from . import topics as T
from ._node import NodeError, Stop, emit, run_node, scenario_param, status_text


class _Const:
    """Wind stand-in for make_plant: only its value at t0 is used (initial steady state)."""

    def __init__(self, v):
        import numpy as np
        self._v = float(v)
        self._np = np

    def speed(self, t):
        return self._np.full(self._np.shape(t), self._v)


def main(argv=None) -> int:
    return run_node('plant', _plant, argv)


def _plant(rt) -> None:
    from fwt_sim.plant import PlantError
    from fwt_sim.scenario import build_controller, build_model_for
    from fwt_sim.simulate import make_plant

    kind = rt.param('controller_kind', '', choices=('', 'baseline', 'nacelle_feedback'))
    overrides = {'controller': {'kind': kind}} if kind else {}
    duration = rt.param('duration', 0.0, 0.0, 1e6, 's')
    if duration > 0:
        overrides['duration'] = duration
    scn = scenario_param(rt, overrides)
    rtf = rt.param('real_time_factor', 0.0, 0.0, 1000.0, '-')
    cmd_timeout = rt.param('command_timeout', 10.0, 0.01, 3600.0, 's')
    startup_timeout = rt.param('startup_timeout', 30.0, 0.1, 3600.0, 's')
    wait_rec = rt.param('wait_for_recorder', False)
    pmin = rt.param('pitch_min', T.PITCH_RANGE[0], -math.pi, math.pi, 'rad')
    pmax = rt.param('pitch_max', T.PITCH_RANGE[1], -math.pi, math.pi, 'rad')
    qmin = rt.param('torque_min', T.TORQUE_RANGE[0], -1e9, 1e9, 'N m')
    qmax = rt.param('torque_max', T.TORQUE_RANGE[1], -1e9, 1e9, 'N m')
    if pmin >= pmax or qmin >= qmax:
        from fwt_sim.schema import ConfigError
        raise ConfigError('parameters pitch_min < pitch_max and torque_min < torque_max are required')
    progress_period = rt.param('progress_period', 0.0, 0.0, 3600.0, 's')
    publish_loads = rt.param('publish_loads', True)

    dt = scn.dt
    n = int(round(scn.duration / dt))
    model = build_model_for(scn)
    pk = T.Packer(model.dof_names)
    pub_clock = rt.publisher(T.CLOCK)
    pub_meas = rt.publisher(T.MEASUREMENT)
    pub_state = rt.publisher(T.STATE)
    pub_out = rt.publisher(T.OUTPUTS)
    pub_names = rt.publisher(T.OUTPUT_NAMES)
    pub_status = rt.publisher(T.STATUS)
    pub_rotor = rt.publisher(T.ROTOR_LOADS) if publish_loads else None
    pub_tower = rt.publisher(T.TOWER_BASE_LOADS) if publish_loads else None
    sub_wind = rt.subscription(T.WIND)
    sub_cmd = rt.subscription(T.COMMAND)
    sub_ready = rt.subscription(T.RECORDER_READY) if wait_rec else None
    pub_names.publish(pk.string(','.join(f'{c}[{u}]' for c, u, _ in model.channels)))
    pub_status.publish(pk.string(status_text('starting', 0.0, 0)))

    controller = build_controller(scn)
    t0_ns = 0
    winds: dict[int, float] = {}
    cmds: dict[int, tuple] = {}
    state = {'k': 0}

    def index(t_ns: int, topic: str) -> int:
        kk = int(round((t_ns - t0_ns) / (dt * T.NS)))
        if abs(t_ns - T.stamp_ns(kk * dt)) > 1000 or kk < 0:
            raise NodeError(f'{topic}: stamp {t_ns / T.NS:.9f} s is not on the control grid t_k = k * {dt:g} s')
        return kk

    def take_inputs():
        k = state['k']
        for m in rt.take_all(sub_wind):
            try:
                t, v = T.unpack_wind(m)
            except T.ContractError as exc:
                raise NodeError(str(exc)) from None
            kk = index(t, T.WIND)
            if kk >= k:
                winds[kk] = v
        for m in rt.take_all(sub_cmd):
            try:
                t, p, q = T.unpack_command(m, (pmin, pmax), (qmin, qmax))
            except T.ContractError as exc:
                raise NodeError(str(exc)) from None
            kk = index(t, T.COMMAND)
            if kk == k or (rtf > 0 and kk <= k):
                cmds[kk] = (p, q, time.monotonic())

    # --- start-up barrier: inputs, controller, recorder -------------------------------------------
    t_start = time.monotonic()

    def left():
        return startup_timeout - (time.monotonic() - t_start)

    try:
        while 0 not in winds or (n > 0 and 1 not in winds):
            if left() <= 0:
                raise NodeError(f'no message on {T.WIND} within {startup_timeout:g} s: start the environment '
                                f'(or player) node on this ROS_DOMAIN_ID')
            rt.wait(min(left(), 0.1))
            take_inputs()
        model, controller, _w, plant = make_plant(scn, model=model, controller=controller, wind=_Const(winds[0]))
        # v0 = initial_wind or wind sample 0, as fwt_sim.simulate.make_plant does with the scenario's wind
        rt.wait_until(lambda: sub_cmd.get_publisher_count() >= 1 and pub_meas.get_subscription_count() >= 1,
                      max(left(), 0.0), f'no publisher on {T.COMMAND} (and no subscriber on {T.MEASUREMENT}) '
                      f'within {startup_timeout:g} s: start a controller node on this ROS_DOMAIN_ID')
        if wait_rec:
            got = []

            def ready():
                got.extend(rt.take_all(sub_ready))
                return bool(got) and pub_meas.get_subscription_count() >= 2 and all(
                    p.get_subscription_count() >= 1 for p in (pub_out, pub_state, pub_status, pub_clock))
            rt.wait_until(ready, max(left(), 0.0), f'no message on {T.RECORDER_READY} within {startup_timeout:g} s: '
                          f'the recorder is not running (or wait_for_recorder should be false)')
            rt.node.destroy_subscription(sub_ready)
            rt._subs.remove(sub_ready)
            rt._ws = None
            rt.sleep(0.2)  # let the writer side of the last matches settle
    except (NodeError, Stop) as exc:
        # the run never started: still tell the other nodes (and the bag) why
        st, msg = ('error', str(exc)) if isinstance(exc, NodeError) else ('stopped', f'stopped by {exc} at start-up')
        pub_status.publish(pk.string(status_text(st, 0.0, 0, msg)))
        rt.flush_publishers(1.0)
        emit('RESULT', state=st, message=msg, t=0.0, steps=0, n=n, wall=0.0, rtf=0.0,
             mode='real_time' if rtf > 0 else 'lockstep')
        raise

    ix_thrust = model.channel_index['thrust']
    ix_aero = model.channel_index['aero_torque']
    ix_tbm = model.channel_index['tower_base_moment']
    N = model.gearbox_ratio
    i_az = model.dof('rotor_azimuth')

    def publish_measure(k):
        t_ns = T.stamp_ns(plant.time)
        m = plant.measure()
        x = plant.x
        pub_meas.publish(pk.measurement(t_ns, x[i_az] * N, m['pitch'], m['nacelle_position'], m['gen_speed'],
                                        m['nacelle_velocity'], plant.gen_torque))
        pub_clock.publish(pk.clock(t_ns))
        pub_state.publish(pk.state(t_ns, x))
        return t_ns

    pub_status.publish(pk.string(status_text('running', 0.0, 0, mode='real_time' if rtf > 0 else 'lockstep')))
    wall0 = time.monotonic()
    last_progress = wall0
    lateness = []
    k = 0
    held = (plant.pitch, plant.gen_torque)
    last_cmd_wall = wall0
    final = 'done'
    message = ''
    try:
        publish_measure(0)
        while True:
            state['k'] = k
            t_ns = T.stamp_ns(plant.time)
            if rtf > 0:
                deadline = wall0 + (k + 1) * dt / rtf
                while True:
                    take_inputs()
                    now = time.monotonic()
                    if now >= deadline and k in winds and (k == n or k + 1 in winds):
                        break
                    if now - last_cmd_wall > cmd_timeout:
                        raise NodeError(f'no message on {T.COMMAND} for {cmd_timeout:g} s (real-time mode, '
                                        f'at t = {plant.time:.3f} s): the controller is not answering')
                    if now - deadline > cmd_timeout:
                        raise NodeError(f'no message on {T.WIND} stamped t = {plant.time:.3f} s within '
                                        f'{cmd_timeout:g} s: the environment (or player) is not publishing')
                    if now >= deadline:
                        rt.wait(0.05)                      # late: an input is missing
                    elif deadline - now > 0.002:
                        rt.wait(min(deadline - now - 0.001, 0.1))
                    # else: the last millisecond is spun for an accurate release time
                if cmds:
                    kk = max(cmds)
                    p, q, w = cmds[kk]
                    held = (p, q)
                    last_cmd_wall = w
                    cmds.clear()
                pitch, torque = held
            else:
                waited = time.monotonic()
                nudge = waited
                while True:
                    take_inputs()
                    if k in cmds and k in winds and (k == n or k + 1 in winds):
                        break
                    now = time.monotonic()
                    if now - waited > cmd_timeout:
                        miss = T.COMMAND if k not in cmds else T.WIND
                        who = ('the controller is not answering (dead or not running)' if miss == T.COMMAND
                               else 'the environment (or player) is not publishing')
                        raise NodeError(f'no message on {miss} stamped t = {plant.time:.3f} s within '
                                        f'{cmd_timeout:g} s: {who}')
                    if now - nudge > 0.5:
                        # start-up: the controller may have matched after measurement(t0) went out;
                        # later: the input node may have missed /clock. Re-send (receivers de-duplicate).
                        nudge = now
                        if k == 0 and 0 not in cmds:
                            publish_measure(0)
                        else:
                            pub_clock.publish(pk.clock(t_ns))
                    rt.wait(0.1)
                pitch, torque, _w = cmds.pop(k)
            v0 = winds.pop(k)
            out = plant.record(v0, pitch, torque)
            pub_out.publish(pk.outputs(out))
            if publish_loads:
                pub_rotor.publish(pk.rotor_loads(t_ns, out[ix_thrust], out[ix_aero]))
                pub_tower.publish(pk.tower_base_loads(t_ns, out[ix_tbm]))
            if k == n:
                break
            try:
                plant.step(v0, winds[k + 1], pitch, torque)
            except PlantError as exc:
                raise NodeError(f'plant: {exc}') from None
            k += 1
            state['k'] = k
            publish_measure(k)
            if rtf > 0:
                lateness.append(time.monotonic() - (wall0 + k * dt / rtf))
            if progress_period > 0:
                now = time.monotonic()
                if now - last_progress >= progress_period:
                    last_progress = now
                    emit('PROGRESS', t=plant.time, k=k, n=n, wall=now - wall0)
    except NodeError as exc:
        final, message = 'error', str(exc)
        raise
    except Stop as exc:
        final, message = 'stopped', f'stopped by {exc} at t = {plant.time:.3f} s'
        raise
    except Exception as exc:  # a bug: the bag and the other nodes still learn that the run failed
        final, message = 'error', f'internal error at t = {plant.time:.3f} s: {exc!r}'
        raise
    finally:
        wall = time.monotonic() - wall0
        info = {'steps': k, 'n': n, 'wall': wall,
                'rtf': plant.time / wall if wall > 0 else 0.0,
                'mode': 'real_time' if rtf > 0 else 'lockstep'}
        if lateness:
            import numpy as np
            a = np.abs(np.array(lateness))
            info['pacing'] = {'target_rtf': rtf, 'mean_abs_s': float(a.mean()), 'max_abs_s': float(a.max()),
                              'rms_s': float(np.sqrt(np.mean(a * a)))}
        pub_status.publish(pk.string(status_text(final, plant.time, k, message, **info)))
        rt.flush_publishers(3.0)
        emit('RESULT', state=final, message=message, t=plant.time, **info)
        if final == 'done':
            rt.log(f'done: {n} steps, t = {plant.time:g} s in {wall:.2f} s ({info["rtf"]:.1f}x real time)')


if __name__ == '__main__':
    sys.exit(main())
