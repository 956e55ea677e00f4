"""ROS 2 node ``plant``: steps fwt_sim.plant.Plant and owns the simulated clock.

Thin adapter: receive (wind, command), call Plant.measure/record/step, publish. The step
order is exactly the one of fwt_compose.simulate.run, so the node graph reproduces the
in-process trajectories:

    measure(t_k) -> /fwt/measurement(t_k) -> controller -> /fwt/command(t_k)
    record(v_k, u_k) -> /fwt/outputs, loads;  step(v_k, v_k+1, u_k) -> t_k+1

Lockstep (real_time_factor = 0, default): step k runs only once the plant holds the
wind samples k and k+1 and the command stamped t_k (buffered by stamp; /clock is not
part of the handshake). Real time (real_time_factor > 0): step k runs at the wall time
(k+1)·dt/rtf after the start with the latest command received (zero-order hold).

Speed: messages are published as pre-serialized bytes (fwt_ros/cdr.py) and the
measurement goes out first, so the controller computes while the plant publishes the
rest of the step. Heartbeat: whenever the plant waits longer than 0.5 s it re-sends the
current /clock (and /fwt/measurement once stepping has begun), so the other nodes can tell
a waiting plant from a vanished one.

Parameters: see config/ros/plant.yaml and docs/interfaces.md.
"""
from __future__ import annotations

import json
import math
import os
import sys
import time

from . import topics as T
from ._node import NodeError, Stop, emit, run_node, scenario_param, scenario_record, status_text

HEARTBEAT = 0.5   # s of wall time
FINAL_STATUS_DELAY = 0.1   # s of wall time between the last step and the final /fwt/status


class _Const:
    """Wind stand-in for make_plant: only its value at t0 is used (initial steady state)."""

    def __init__(self, v):
        import numpy as np
        self._v = float(v)
        self._np = np

    def speed(self, t):
        return self._np.full(self._np.shape(t), self._v)


class _Diagnostics:
    """/diagnostics (diagnostic_msgs/DiagnosticArray) beside /fwt/status: one DiagnosticStatus named
    '/NS/plant: simulation', hardware_id the namespace, level OK (starting, running, done), WARN (stopped) or
    ERROR (error), stamped with the simulated time; the status's JSON fields as key-value pairs."""

    LEVEL = {'error': 2, 'stopped': 1}

    def __init__(self, rt, pub):
        from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
        self.rt, self.pub = rt, pub
        self._types = (DiagnosticArray, DiagnosticStatus, KeyValue)
        self.name = rt.node.get_fully_qualified_name() + ': simulation'

    def publish(self, state: str, t: float, fields: dict) -> None:
        DiagnosticArray, DiagnosticStatus, KeyValue = self._types
        arr = DiagnosticArray()
        T.set_stamp(arr.header.stamp, T.stamp_ns(t))
        st = DiagnosticStatus(level=bytes([self.LEVEL.get(state, 0)]), name=self.name,
                              message=(fields.get('message') or state)[:1000], hardware_id=self.rt.namespace)
        st.values = [KeyValue(key=str(k), value=str(v)) for k, v in fields.items() if k != 'message']
        arr.status = [st]
        self.pub.publish(arr)

    def wrap(self, pub_status, pk):
        def publish_status(state, t, k, message='', **extra):
            text = status_text(state, t, k, message, **extra)
            pub_status.publish(pk.string(text))
            self.publish(state, t, json.loads(text))
        return publish_status


def _stop_reason(path: str) -> str:
    """The launcher's reason for stopping the plant (first line of ``path``), or ''."""
    if not path:
        return ''
    try:
        with open(path, encoding='utf-8') as fh:
            return fh.readline().strip()
    except OSError:
        return ''


def main(argv=None) -> int:
    return run_node('plant', _plant, argv)


def _plant(rt) -> None:
    from fwt_sim.plant import PlantError
    from fwt_compose.scenario import build_controller, build_model_for
    from fwt_config.schema import ConfigError
    from fwt_compose.simulate import make_plant, warm_up

    duration = rt.param('duration', 0.0, 0.0, 1e6, 's', doc="override of the scenario's duration (0: keep)")
    scn = scenario_param(rt, {'duration': duration} if duration > 0 else None)
    rtf = rt.param('real_time_factor', 0.0, 0.0, 1000.0, '-')
    cmd_timeout = rt.param('command_timeout', 10.0, 0.01, 3600.0, 's')
    startup_timeout = rt.param('startup_timeout', 30.0, 0.1, 3600.0, 's')
    wait_rec = rt.param('wait_for_recorder', False)
    pmin = rt.param('pitch_min', T.PITCH_RANGE[0], -math.pi, math.pi, 'rad')
    pmax = rt.param('pitch_max', T.PITCH_RANGE[1], -math.pi, math.pi, 'rad')
    qmin = rt.param('torque_min', T.TORQUE_RANGE[0], -1e9, 1e9, 'N m')
    qmax = rt.param('torque_max', T.TORQUE_RANGE[1], -1e9, 1e9, 'N m')
    if pmin >= pmax or qmin >= qmax:
        raise ConfigError('parameters pitch_min < pitch_max and torque_min < torque_max are required')
    progress_period = rt.param('progress_period', 0.0, 0.0, 3600.0, 's')
    publish_loads = rt.param('publish_loads', True)
    reason_file = rt.param('stop_reason_file', '', doc="file where the launcher writes why it stops the plant "
                           "(a node of the graph died): the final status is then 'error' with that reason")
    domain = os.environ.get('ROS_DOMAIN_ID', '0')

    dt = scn.dt
    n = int(round(scn.duration / dt))
    model = build_model_for(scn)
    warm_up(scn, model)    # compile before the handshake: a long silence later looks like a dead plant
    pk = T.Packer(model.dof_names)
    # the measurement publisher first: the controller matches it early
    pub_meas = rt.publisher(T.MEASUREMENT)
    pub_clock = rt.publisher(T.CLOCK)
    pub_state = rt.publisher(T.STATE)
    pub_out = rt.publisher(T.OUTPUTS)
    pub_names = rt.publisher(T.OUTPUT_NAMES)
    pub_status = rt.publisher(T.STATUS)
    pub_scn = rt.publisher(T.SCENARIO)
    pub_rotor = rt.publisher(T.ROTOR_LOADS) if publish_loads else None
    pub_tower = rt.publisher(T.TOWER_BASE_LOADS) if publish_loads else None
    sub_wind = rt.subscription(T.WIND, raw=True)
    sub_cmd = rt.subscription(T.COMMAND, raw=True)
    sub_ready = rt.subscription(T.RECORDER_READY) if wait_rec else None
    pub_names.publish(pk.string(','.join(f'{c}[{u}]' for c, u, _ in model.channels)))
    # 'scene': the drawing of the 3-D view (fwt_compose/scene.py), so that the recorder needs no turbine files
    from fwt_compose.scene import as_dict, geometry
    pub_scn.publish(pk.string(json.dumps({**scenario_record(scn), 'scene': as_dict(geometry(model.turbine,
                                                                                          model.platform))},
                                         default=str)))
    pub_diag = rt.publisher(T.DIAGNOSTICS)
    diag = _Diagnostics(rt, pub_diag)
    publish_status = diag.wrap(pub_status, pk)
    publish_status('starting', 0.0, 0)

    controller = build_controller(scn)
    t0_ns = 0
    winds: dict[int, float] = {}
    cmds: dict[int, tuple] = {}
    warned_twice = [False]
    state = {'k': 0}

    def index(t_ns: int, topic: str) -> int:
        kk = int(round((t_ns - t0_ns) / (dt * T.NS)))
        if abs(t_ns - T.stamp_ns(kk * dt)) > 1000 or kk < 0:
            raise NodeError(f'{topic}: stamp {t_ns / T.NS:.9f} s is not on the control grid t_k = k * {dt:g} s')
        return kk

    def take_inputs():
        k = state['k']
        for raw in rt.take_all(sub_wind):
            try:
                t, v = pk.read_wind(raw)
            except T.ContractError as exc:
                raise NodeError(str(exc)) from None
            kk = index(t, T.WIND)
            if kk >= k:
                winds[kk] = v
        for raw in rt.take_all(sub_cmd):
            try:
                t, p, q = pk.read_command(raw, (pmin, pmax), (qmin, qmax))
            except T.ContractError as exc:
                raise NodeError(str(exc)) from None
            kk = index(t, T.COMMAND)
            if kk == k or (rtf > 0 and kk <= k):
                if kk not in cmds:
                    cmds[kk] = (p, q, time.monotonic())
                elif cmds[kk][:2] != (p, q) and not warned_twice[0]:
                    # the first answer is applied (and is the one the recorder keeps): deterministic
                    warned_twice[0] = True
                    rt.log(f'{T.COMMAND}: a second, different command stamped t = {t / T.NS:.9f} s; the first '
                           f'one is applied (answer each stamp once; warned once per run)', 'warning')

    def qos_problem(topic):
        if topic in rt.qos_incompatible:
            side, policy = rt.qos_incompatible[topic]
            who = 'publisher' if side == 'subscription' else 'subscriber'
            return (f'a {who} on {topic} has incompatible QoS (policy {policy}): the contract needs '
                    f'{T.qos_text(topic)} (docs/interfaces.md)')
        return None

    def other_graph():
        """Another fwt plant on this domain (a second publisher of /fwt/measurement or /clock)."""
        for topic in (T.MEASUREMENT, T.CLOCK):
            name = T.resolved(topic, rt.namespace)
            if rt.node.count_publishers(name) > 1:
                return (f'another fwt graph is running on ROS_DOMAIN_ID {domain} in namespace /{rt.namespace} (a '
                        f'second publisher on {name}); give each run its own domain or namespace (fwt run '
                        f'--domain-id or --namespace, or export ROS_DOMAIN_ID)')
        return None

    # --- start-up barrier: inputs, controller, recorder -------------------------------------------
    t_start = time.monotonic()
    beat = [t_start]

    def left():
        return startup_timeout - (time.monotonic() - t_start)

    def heartbeat():
        now = time.monotonic()
        if now - beat[0] >= HEARTBEAT:
            beat[0] = now
            pub_clock.publish(pk.clock(0))

    def check_startup():
        heartbeat()
        bad = other_graph()
        if bad:
            raise ConfigError(bad)

    try:
        while 0 not in winds or (n > 0 and 1 not in winds):
            if left() <= 0:
                raise NodeError(qos_problem(T.WIND) or
                                f'no message on {T.WIND} within {startup_timeout:g} s: start the environment '
                                f'(or player) node on ROS_DOMAIN_ID {domain}')
            check_startup()
            rt.wait(min(left(), 0.1))
            take_inputs()
        model, controller, _w, plant = make_plant(scn, model=model, controller=controller, wind=_Const(winds[0]))
        plant.wind = winds[0]
        # v0 = initial_wind or wind sample 0, as fwt_compose.simulate.make_plant does with the scenario's wind

        def controller_ready():
            check_startup()
            for topic in (T.COMMAND, T.MEASUREMENT):
                p = qos_problem(topic)
                if p:
                    raise NodeError(p)
            return sub_cmd.get_publisher_count() >= 1 and pub_meas.get_subscription_count() >= 1
        rt.wait_until(controller_ready, max(left(), 0.0),
                      lambda: f'no publisher on {T.COMMAND} (and no subscriber on {T.MEASUREMENT}) within '
                      f'{startup_timeout:g} s: start a controller node on ROS_DOMAIN_ID {domain}')
        if sub_cmd.get_publisher_count() > 1:
            raise ConfigError(f'{sub_cmd.get_publisher_count()} publishers on {T.COMMAND}: run exactly one '
                              f'controller per graph (ROS_DOMAIN_ID {domain})')
        if wait_rec:
            got = []

            def ready():
                check_startup()
                got.extend(rt.take_all(sub_ready))
                return bool(got) and pub_meas.get_subscription_count() >= 2 and all(
                    p.get_subscription_count() >= 1 for p in (pub_out, pub_state, pub_status, pub_clock))
            rt.wait_until(ready, max(left(), 0.0), f'no message on {T.RECORDER_READY} within {startup_timeout:g} s: '
                          f'the recorder is not running (or wait_for_recorder should be false)')
            rt.drop_subscription(sub_ready)
            # let the writer side of the last matches settle: the recorder sees the controller's /fwt/command
            # writer before that writer has matched the recorder's reader (volatile: what it sends before is
            # lost to the bag); 0.2 s was short once the nodes loaded their kernels faster (2 of 61 commands)
            rt.sleep(0.5)
    except (NodeError, Stop, ConfigError) as exc:
        # the run never started: still tell the other nodes (and the bag) why
        st, msg = (('stopped', f'stopped by {exc} at start-up') if isinstance(exc, Stop) else ('error', str(exc)))
        if isinstance(exc, Stop) and _stop_reason(reason_file):
            st, msg = 'error', f'{_stop_reason(reason_file)} (at start-up)'
        info = {'steps': 0, 'n': n, 'wall': 0.0, 't_outputs': None, 'rtf': 0.0,
                'mode': 'real_time' if rtf > 0 else 'lockstep'}     # the fields of every final status
        publish_status(st, 0.0, 0, msg, **info)
        rt.flush_publishers(1.0)
        emit('RESULT', state=st, message=msg, t=0.0, **info)
        raise

    ix_thrust = model.channel_index['thrust']
    ix_aero = model.channel_index['aero_torque']
    ix_tbm = model.channel_index['tower_base_moment']
    N = model.gearbox_ratio
    i_az = model.dof('rotor_azimuth')
    # Publishes off the critical path (clock, state, outputs, loads): queued, and sent one at a time
    # while the plant waits for the command, so that the measurement of the next step never waits
    # behind them. Per topic the order is kept (one FIFO); the queue is bounded to about two steps.
    from collections import deque
    pending = deque()
    max_pending = 12

    def publish_measure():
        t_ns = T.stamp_ns(plant.time)
        m = plant.measure(acceleration=True)
        x = plant.x
        last_meas[0] = pk.measurement(t_ns, x[i_az] * N, m['pitch'], m['nacelle_position'], m['gen_speed'],
                                      m['nacelle_velocity'], plant.gen_torque, m['nacelle_acceleration'])
        pub_clock.publish(pk.clock(t_ns))     # /clock(t_k) first: a use_sim_time controller reads now() = t_k
        pub_meas.publish(last_meas[0])
        pending.append((pub_state, pk.state(t_ns, x)))
        rt.set_sim_time(t_ns)
        return t_ns

    last_meas = [None]     # bytes of the current step's measurement (re-sent as the heartbeat)

    def flush_pending(keep: int = 0):
        while len(pending) > keep:
            pub, data = pending.popleft()
            pub.publish(data)

    publish_status('running', 0.0, 0, mode='real_time' if rtf > 0 else 'lockstep')
    emit('RUNNING', n=n)      # start-up over (for the launcher): the first measurement comes next
    wall0 = time.monotonic()
    last_progress = wall0
    lateness = []
    k = 0
    held = (plant.pitch, plant.gen_torque)
    last_cmd_wall = wall0
    final = 'done'
    message = ''
    last_out = [None]      # time of the last /fwt/outputs row (s), None before the first
    guard_next = [time.monotonic() + 1.0]
    try:
        publish_measure()
        flush_pending()
        while True:
            state['k'] = k
            t_ns = T.stamp_ns(plant.time)
            if rtf > 0:
                deadline = wall0 + (k + 1) * dt / rtf
                beat[0] = time.monotonic()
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
                    if now - beat[0] > HEARTBEAT:
                        beat[0] = now
                        pub_clock.publish(pk.clock(t_ns))
                        pub_meas.publish(last_meas[0])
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
                    if now - nudge > HEARTBEAT:
                        # start-up: the controller may have matched after measurement(t0) went out;
                        # later: a heartbeat for the other nodes, and the input nodes may have missed
                        # /clock. Re-send (receivers de-duplicate by stamp).
                        nudge = now
                        pub_clock.publish(pk.clock(t_ns))
                        pub_meas.publish(last_meas[0])
                        rt.housekeeping()
                    if pending:
                        pub, data = pending.popleft()   # one at a time, while the controller computes
                        pub.publish(data)
                        continue
                    rt.wait(0.1)
                pitch, torque, _w = cmds.pop(k)
                flush_pending(max_pending)
            v0 = winds.pop(k)
            out = plant.record(v0, pitch, torque)
            last_out[0] = plant.time
            pending.append((pub_out, pk.outputs(out)))
            if publish_loads:
                pending.append((pub_rotor, pk.rotor_loads(t_ns, out[ix_thrust], out[ix_aero])))
                pending.append((pub_tower, pk.tower_base_loads(t_ns, out[ix_tbm])))
            if k == n:
                flush_pending()
                break
            try:
                plant.step(v0, winds[k + 1], pitch, torque)
            except PlantError as exc:
                flush_pending()
                raise NodeError(f'plant: {exc}') from None
            k += 1
            state['k'] = k
            publish_measure()
            now = time.monotonic()
            if now >= guard_next[0]:
                # a graph started on this domain during the run would mix its inputs into ours
                guard_next[0] = now + 1.0
                bad = other_graph()
                if bad or sub_wind.get_publisher_count() > 1 or sub_cmd.get_publisher_count() > 1:
                    raise NodeError(bad or f'a second publisher on {T.WIND} or {T.COMMAND} joined ROS_DOMAIN_ID '
                                    f'{domain} during the run (another fwt graph?); stopping')
            if rtf > 0:
                flush_pending()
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
        why = _stop_reason(reason_file)
        if why:                 # the launcher stopped the plant because another node died: an error
            final, message = 'error', f'{why} (plant stopped at t = {plant.time:.3f} s)'
        raise
    except Exception as exc:  # a bug: the bag and the other nodes still learn that the run failed
        final, message = 'error', f'internal error at t = {plant.time:.3f} s: {exc!r}'
        raise
    finally:
        flush_pending()
        wall = time.monotonic() - wall0
        info = {'steps': k, 'n': n, 'wall': wall, 't_outputs': last_out[0],
                'rtf': plant.time / wall if wall > 0 else 0.0,
                'mode': 'real_time' if rtf > 0 else 'lockstep'}
        if lateness:
            import numpy as np
            a = np.abs(np.array(lateness))
            info['pacing'] = {'target_rtf': rtf, 'mean_abs_s': float(a.mean()), 'max_abs_s': float(a.max()),
                              'rms_s': float(np.sqrt(np.mean(a * a)))}
        # the other nodes leave on the final status, and Fast DDS drops a leaving writer's samples from
        # the recorder's queue, which it takes every 20 ms: give it the last commands first
        time.sleep(FINAL_STATUS_DELAY)
        publish_status(final, plant.time, k, message, **info)
        rt.flush_publishers(3.0)
        emit('RESULT', state=final, message=message, t=plant.time, **info)
        if final == 'done':
            rt.log(f'done: {n} steps, t = {plant.time:g} s in {wall:.2f} s ({info["rtf"]:.1f}x real time)')


if __name__ == '__main__':
    sys.exit(main())
