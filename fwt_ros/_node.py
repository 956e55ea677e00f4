"""What every fwt node shares: rclpy start-up with our own signal handling, typed parameters
with range checks, a blocking multi-subscription receive loop, the standard ROS 2 node
services, and a clean shutdown.

Design notes (see ../shared/docs/ros2-wheels.md):

* signals: rclpy is initialised with SignalHandlerOptions.NO and SIGINT/SIGTERM only set a
  flag, so every node leaves through its ``finally`` (bag closed, DDS entities destroyed, no
  /dev/shm leftovers) and exits 0;
* the lockstep data path has no executor: the nodes wait on a low-level rcl wait set over
  their data subscriptions and take messages themselves (twice as fast as the
  SingleThreadedExecutor, and the order of processing is ours, buffered by stamp). Those
  subscriptions sit in a callback group that no executor may run;
* everything else a ROS 2 node has is served by a SingleThreadedExecutor that the loop spins
  without blocking every ``HOUSEKEEPING_PERIOD`` of wall time (and while it waits): the
  parameter services (``ros2 param get/set``, SetParameters), QoS events, /rosout logging;
* parameters: only the ones a node declares writable (the controller gains) can be set at run time;
  every other one (``use_sim_time``, ``scenario``, ...) is read-only, and a SetParameters call or
  ``ros2 param set`` on it is refused with a reason that names it and the writable ones (a
  ``use_sim_time`` switched to false mid-run would stamp /parameter_events with the wall clock);
* sim time: every node has ``use_sim_time:=true`` and its clock follows the simulated time.
  The nodes learn that time from the messages they already take (the plant from its own
  step counter, the others from the stamps of /fwt/measurement or /clock) instead of a
  second /clock subscription per node (rclpy's TimeSource would add one /clock delivery per
  node and step);
* waits are sliced (<= 0.1 s) so that a signal is seen promptly.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import signal
import sys
import time

from fwt_config.schema import ConfigError

#: wall-time periods of the non-blocking executor pass (parameter services, QoS events) and of the
#: node-clock update, s
HOUSEKEEPING_PERIOD = 0.1
CLOCK_PERIOD = 0.02
#: s a node keeps its publishers after it is done: Fast DDS drops the samples of a writer that leaves
#: from a reader's queue, and the recorder takes its queue every 20 ms (fwt_ros/recorder_node.py)
LINGER = 0.5
# Closing the DDS entities normally takes milliseconds; about once in 20 short runs on an oversubscribed
# 2-core machine it has not returned at all, with the GIL held (SIGTERM is held during close, so the
# launcher had to SIGKILL a node that had finished its work). Every file and publisher is flushed before
# close, so past this the node leaves (exit code 1, tracebacks in its log for the diagnosis).
CLOSE_TIMEOUT = 5.0


class NodeError(RuntimeError):
    """A run-time fault of a node (missing topic, bad message): one line, no traceback."""


class Stop(Exception):
    """SIGINT/SIGTERM arrived."""


_SIG = {'name': None}


def _on_signal(signum, _frame):
    _SIG['name'] = signal.Signals(signum).name


def stop_requested() -> str | None:
    return _SIG['name']


def _io_group():
    """A callback group that no executor runs: the lockstep subscriptions are taken by hand."""
    from rclpy.callback_groups import CallbackGroup

    class _TakenByHand(CallbackGroup):
        def can_execute(self, entity) -> bool:
            return False

        def beginning_execution(self, entity) -> bool:
            return False

        def ending_execution(self, entity) -> None:
            pass
    return _TakenByHand()


class Runtime:
    """rclpy context + one node, parameters, a receive loop over subscriptions and the node's
    standard services."""

    def __init__(self, name: str, argv=None):
        import rclpy
        from rclpy.callback_groups import ReentrantCallbackGroup
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node
        from rclpy.parameter import Parameter
        from rclpy.signals import SignalHandlerOptions
        signal.signal(signal.SIGINT, _on_signal)
        signal.signal(signal.SIGTERM, _on_signal)
        argv = list(sys.argv if argv is None else argv)
        # Fast DDS publishes in the calling thread: measured 1.4-1.6x more lockstep steps/s than the
        # asynchronous mode rmw_fastrtps uses otherwise (bench/bench_graph.py)
        os.environ.setdefault('RMW_FASTRTPS_PUBLICATION_MODE', 'SYNCHRONOUS')
        self.rclpy = rclpy
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
        #: parameters that may be set at run time (declared with read_only=False)
        self.writable: list[str] = []
        from . import topics as T
        # default namespace /fwt (the contract's /fwt/<x>); fwt run --namespace gives -r __ns:=/NS, which wins
        self.node = _guarded_node_class(Node)(
            name, namespace=T.DEFAULT_NS, automatically_declare_parameters_from_overrides=False,
            parameter_overrides=[Parameter('use_sim_time', value=True)])
        #: the graph's namespace without slashes ('fwt' unless remapped)
        self.namespace = self.node.get_namespace().strip('/') or T.DEFAULT_NS
        self.node.fwt_writable = self.writable
        self.name = name
        from rcl_interfaces.msg import ParameterDescriptor, ParameterType
        self.node.set_descriptor('use_sim_time', ParameterDescriptor(
            type=ParameterType.PARAMETER_BOOL, read_only=True, description='always true: every fwt node runs on the simulated time'))
        self.logger = self.node.get_logger()
        ts = self.node._time_source                     # rclpy internals (pinned 7.1.6), see above
        if ts._clock_sub is not None:
            self.node.destroy_subscription(ts._clock_sub)
            ts._clock_sub = None
        self._time_source = ts
        self._sim_ns = 0
        self._sim_applied = -1
        self._io = _io_group()
        self._events = ReentrantCallbackGroup()
        self._subs = []
        self._pubs = []
        from rclpy.impl.implementation_singleton import rclpy_implementation as _r
        self._r = _r
        self._ws = None
        self._ex = SingleThreadedExecutor()
        self._ex.add_node(self.node)
        signal.signal(signal.SIGINT, _on_signal)       # whatever rclpy set up underneath, ours win
        signal.signal(signal.SIGTERM, _on_signal)
        self._hk_next = 0.0
        self._clock_next = 0.0
        #: incompatible QoS seen: topic -> (side, policy name)
        self.qos_incompatible: dict[str, tuple[str, str]] = {}

    # --- parameters ---------------------------------------------------------------------------------
    def param(self, name: str, default, lo=None, hi=None, unit: str = '', choices=None, doc: str = '',
              read_only: bool = True):
        """Declare and return a parameter; ConfigError naming it and the accepted range/choices."""
        from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
        from rclpy.exceptions import InvalidParameterTypeException, InvalidParameterValueException
        desc = ParameterDescriptor(description=(doc + (f' [{unit}]' if unit else '')).strip(),
                                   read_only=read_only)
        if choices is not None:
            desc.additional_constraints = 'one of ' + ', '.join(map(str, choices))
        # the range in the descriptor: `ros2 param describe` shows it (issue 20.10). rclpy checks it at the
        # declaration, so an override out of range is checked here first (our message names the range and unit)
        if lo is not None and hi is not None and not isinstance(default, bool) and isinstance(default, (int, float)):
            given = getattr(self.node, '_parameter_overrides', {}).get(name)     # rclpy internals (7.1.6)
            gv = getattr(given, 'value', None)
            if isinstance(gv, (int, float)) and not isinstance(gv, bool) and isinstance(gv, type(default)):
                if not math.isfinite(gv) or gv < lo or gv > hi:
                    raise ConfigError(f"parameter '{name}': {gv!r} is out of range; expected "
                                      f'{_range_text(lo, hi, unit, None)}')
            if isinstance(default, float) and (given is None or isinstance(gv, float)):
                desc.floating_point_range = [FloatingPointRange(from_value=float(lo), to_value=float(hi), step=0.0)]
            elif isinstance(default, int) and (given is None or isinstance(gv, int)):
                desc.integer_range = [IntegerRange(from_value=int(lo), to_value=int(hi), step=1)]
        try:
            p = self.node.declare_parameter(name, default, desc)
        except InvalidParameterTypeException:
            raise ConfigError(f"parameter '{name}': wrong type; expected "
                              f'{type(default).__name__} {_range_text(lo, hi, unit, choices)}'.rstrip()) from None
        except InvalidParameterValueException as exc:
            raise ConfigError(f"parameter '{name}': {exc}") from None
        if not read_only:
            self.writable.append(name)
        v = p.value
        if isinstance(default, float) and isinstance(v, int):
            v = float(v)
        if choices is not None and v not in choices:
            raise ConfigError(f"parameter '{name}': {v!r} is not accepted; expected one of "
                              f'{", ".join(map(str, choices))}')
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            if not math.isfinite(v) or (lo is not None and v < lo) or (hi is not None and v > hi):
                raise ConfigError(f"parameter '{name}': {v!r} is out of range; expected "
                                  f'{_range_text(lo, hi, unit, None)}')
        return v

    # --- entities -------------------------------------------------------------------------------------
    def _qos_events(self, topic: str, side: str):
        from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
        from rclpy.qos import qos_policy_name_from_kind

        def cb(event):
            policy = qos_policy_name_from_kind(event.last_policy_kind)
            self.qos_incompatible[topic] = (side, policy)
            other = 'publisher' if side == 'subscription' else 'subscription'
            self.logger.error(f'{topic}: a {other} with incompatible QoS (policy {policy}) was discovered; '
                              f'no messages flow between us (docs/interfaces.md gives the QoS of each topic)')
        if side == 'subscription':
            return SubscriptionEventCallbacks(incompatible_qos=cb)
        return PublisherEventCallbacks(incompatible_qos=cb)

    def publisher(self, topic: str, msg_type=None, qos=None):
        from . import topics as T
        cls = msg_type or T.msg_class(T.TYPES[topic])
        pub = self.node.create_publisher(cls, T.ros_name(topic), qos or T.qos(topic),
                                         event_callbacks=self._qos_events(topic, 'publisher'))
        self._pubs.append(pub)
        return pub

    def subscription(self, topic: str, raw: bool = False, msg_type=None, qos=None):
        """A subscription taken by hand (:meth:`take`, :meth:`wait`); its QoS events are served."""
        from . import topics as T
        cls = msg_type or T.msg_class(T.TYPES[topic])
        sub = self.node.create_subscription(cls, T.ros_name(topic), lambda _m: None, qos or T.qos(topic), raw=raw,
                                            callback_group=self._io,
                                            event_callbacks=self._qos_events(topic, 'subscription'))
        for h in sub.event_handlers:       # QoS events run in the housekeeping executor
            h.callback_group = self._events
            self._events.add_entity(h)
        self._subs.append(sub)
        self._ws = None
        return sub

    def drop_subscription(self, sub) -> None:
        self.node.destroy_subscription(sub)
        self._subs.remove(sub)
        self._ws = None

    def take(self, sub):
        """Next message of ``sub`` (message object, or bytes for raw subscriptions) or None."""
        with sub.handle:
            r = sub.handle.take_message(sub.msg_type, sub.raw)
        return None if r is None else r[0]

    def take_all(self, sub):
        out = []
        h = sub.handle
        t, raw = sub.msg_type, sub.raw
        with h:
            while True:
                r = h.take_message(t, raw)
                if r is None:
                    return out
                out.append(r[0])

    # --- time and housekeeping ---------------------------------------------------------------------------
    def set_sim_time(self, t_ns: int) -> None:
        """The simulated time this node has reached (ns); the node clock follows it."""
        if t_ns > self._sim_ns:
            self._sim_ns = t_ns

    def housekeeping(self, force: bool = False) -> None:
        """Move the node clock to the sim time reached (every CLOCK_PERIOD) and serve the node's
        services and events (non-blocking, every HOUSEKEEPING_PERIOD). An executor pass costs about
        0.3 ms (rclpy rebuilds its wait set): rare enough to stay off the lockstep's time budget."""
        now = time.monotonic()
        if not force and now < self._clock_next:
            return
        self._clock_next = now + CLOCK_PERIOD
        if self._sim_ns != self._sim_applied:
            from rosgraph_msgs.msg import Clock
            m = Clock()
            m.clock.sec, m.clock.nanosec = divmod(self._sim_ns, 1_000_000_000)
            self._time_source.clock_callback(m)
            self._sim_applied = self._sim_ns
        if not force and now < self._hk_next:
            return
        self._hk_next = now + HOUSEKEEPING_PERIOD
        self._ex.spin_once(timeout_sec=0.0)   # one ready callback per pass; the next pass takes the next

    def wait(self, timeout: float) -> bool:
        """Block until one of the subscriptions has data (True) or ``timeout`` s pass (False).
        Raises Stop on SIGINT/SIGTERM. The wait is sliced so that signals are seen within 0.1 s
        and the node's services are served while it waits."""
        if self._ws is None:
            self._ws = self._r.WaitSet(len(self._subs), 0, 0, 0, 0, 0, self.node.context.handle)
        end = time.monotonic() + max(timeout, 0.0)
        while True:
            if _SIG['name']:
                raise Stop(_SIG['name'])
            self.housekeeping()
            left = end - time.monotonic()
            slice_ = min(max(left, 0.0), 0.1)
            ws = self._ws
            ws.clear_entities()
            for s in self._subs:
                ws.add_subscription(s.handle)
            ws.wait(int(slice_ * 1e9))
            if ws.get_ready_entities('subscription'):
                return True
            if left <= 0.0:
                return False

    def sleep(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while True:
            if _SIG['name']:
                raise Stop(_SIG['name'])
            self.housekeeping()
            left = end - time.monotonic()
            if left <= 0:
                return
            time.sleep(min(left, 0.02))

    def wait_until(self, cond, timeout: float, what, poll: float = 0.02):
        """Poll ``cond()`` until true; NodeError(what) after ``timeout`` s of wall time (``what`` may
        be a callable giving the message)."""
        end = time.monotonic() + timeout
        while not cond():
            if time.monotonic() > end:
                raise NodeError(what() if callable(what) else what)
            self.sleep(poll)

    def flush_publishers(self, timeout: float = 5.0) -> None:
        """Wait until every reliable subscriber acknowledged what we published."""
        from rclpy.duration import Duration
        end = time.monotonic() + timeout
        for p in self._pubs:
            left = max(end - time.monotonic(), 0.01)
            try:
                p.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))
            except Exception:  # noqa: BLE001 - best effort at shutdown
                pass

    def log(self, text: str, level: str = 'info') -> None:
        """Log through the rclpy logger: console (stderr), the log file and /rosout."""
        # one call site per severity: rclpy refuses a call site whose severity changes
        if level == 'error':
            self.logger.error(text)
        elif level == 'warning':
            self.logger.warning(text)
        else:
            self.logger.info(text)

    def close(self) -> None:
        try:
            self._ex.shutdown(timeout_sec=0.5)
            self.node.destroy_node()
        finally:
            self.rclpy.try_shutdown()


def refusal(node: str, names, writable) -> str | None:
    """The reason a run-time set of the parameters ``names`` on ``node`` is refused, or None if every one
    is writable."""
    for n in names:
        if n in writable:
            continue
        can = (f'writable at run time: {", ".join(writable)}' if writable
               else 'this node has no parameter writable at run time')
        if n == 'use_sim_time':
            why = 'is read-only (always true: every fwt node runs on the simulated time)'
        else:
            why = 'is read-only (given at start-up: --ros-args -p or --params-file)'
        return f"/{node}: parameter '{n}' {why}; {can} (docs/interfaces.md)"
    return None


def _guarded_node_class(Node):
    """rclpy's Node whose parameter writes (the SetParameters services and in-process calls) are refused
    with :func:`refusal`'s reason unless every parameter is writable. rclpy's own reasons for a read-only or
    undeclared parameter name neither the node nor the parameters that can be set."""
    from rcl_interfaces.msg import SetParametersResult

    class FwtNode(Node):
        fwt_writable: list = []

        fwt_validate = None      # params -> reason or None: the node's own check, ahead of rclpy's range check

        def _fwt_refusal(self, params):
            return refusal(self.get_fully_qualified_name().lstrip('/'), [p.name for p in params], self.fwt_writable)

        def set_parameters_atomically(self, parameter_list):
            reason = self._fwt_refusal(parameter_list)
            if reason:
                self.get_logger().warning(f'refused: {reason}')
                return SetParametersResult(successful=False, reason=reason)
            parameter_list = [self._as_double(p) for p in parameter_list]
            if self.fwt_validate is not None:
                reason = self.fwt_validate(parameter_list)
                if reason:
                    return SetParametersResult(successful=False, reason=reason)
            return super().set_parameters_atomically(parameter_list)

        def _as_double(self, p):
            """An integer for a float parameter is taken as that float (`ros2 param set /fwt/controller Ti 8`);
            rclpy would refuse the type."""
            from rclpy.parameter import Parameter
            if p.type_ == Parameter.Type.INTEGER and self.has_parameter(p.name) and \
                    self.get_parameter(p.name).type_ == Parameter.Type.DOUBLE:
                return Parameter(p.name, Parameter.Type.DOUBLE, float(p.value))
            return p

        def set_parameters(self, parameter_list):
            out = []
            for p in parameter_list:        # one at a time, as rclpy does
                out.append(self.set_parameters_atomically([p]))
            return out
    return FwtNode


def _range_text(lo, hi, unit, choices):
    if choices:
        return f' (one of {", ".join(map(str, choices))})'
    if lo is None and hi is None:
        return ''
    lo_s = '-inf' if lo is None else f'{lo:g}'
    hi_s = 'inf' if hi is None else f'{hi:g}'
    return f'[{lo_s}, {hi_s}] {unit}'.rstrip()


def scenario_param(rt: Runtime, overrides: dict | None = None):
    """The scenario named by the ``scenario`` parameter (path or shipped name), with overrides."""
    from fwt_compose.scenario import load_scenario
    from fwt_sim.variant import MODELS
    name = rt.param('scenario', 'default', doc='scenario YAML path or shipped name')
    model = rt.param('model', '', choices=('', *MODELS), doc="degrees of freedom ('': the scenario's; fwt run "
                     '--model)')
    if model:
        overrides = dict(overrides or {})
        overrides['variant'] = {**overrides.get('variant', {}), 'model': model}
    return load_scenario(name, overrides)


def scenario_record(scn) -> dict:
    """What /fwt/scenario carries: the effective scenario (overrides applied) as plain data, and a
    digest of it that every node compares with its own (controller.kind excluded: the plant's
    initial state does not depend on it, and each controller node chooses its own)."""
    def plain(v):
        if isinstance(v, dict):
            if '_raw' in v:
                return plain(v['_raw'])
            return {k: plain(x) for k, x in sorted(v.items()) if not k.startswith('_')}
        if isinstance(v, (list, tuple)):
            return [plain(x) for x in v]
        return v
    data = plain(scn.data)
    data.get('controller', {}).pop('kind', None)
    data.pop('output', None)
    text = json.dumps(data, sort_keys=True, default=str)
    return {'name': scn.name, 'source': os.path.abspath(scn.source),
            'digest': hashlib.sha256(text.encode()).hexdigest()[:16],
            'duration': scn.duration, 'dt': scn.dt, 'scenario': data}


def _flat(d, prefix=''):
    out = {}
    for k, v in (d or {}).items():
        key = f'{prefix}{k}'
        if isinstance(v, dict):
            out.update(_flat(v, key + '.'))
        else:
            out[key] = v
    return out


class ScenarioCheck:
    """Compares this node's effective scenario with the plant's (/fwt/scenario, latched).

    ``poll()`` takes what has arrived and raises ConfigError naming the keys that differ;
    ``ok`` becomes True once the plant's scenario matched. ``ignore``: key prefixes left out
    (e.g. the controller block for a DISCON node, which has its own parameter file).
    """

    def __init__(self, rt, scn, ignore=()):
        from . import topics as T
        self.rt, self.mine, self.ignore = rt, scenario_record(scn), tuple(ignore)
        self.sub = rt.subscription(T.SCENARIO, raw=True)
        self.ok = False

    def _keep(self, key):
        return not any(key == p or key.startswith(p + '.') for p in self.ignore)

    def poll(self) -> bool:
        if self.ok:
            return True
        from . import cdr
        for raw in self.rt.take_all(self.sub):
            theirs = json.loads(cdr.read_string(raw))
            a = {k: v for k, v in _flat(self.mine['scenario']).items() if self._keep(k)}
            b = {k: v for k, v in _flat(theirs.get('scenario')).items() if self._keep(k)}
            diff = sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))
            if diff:
                k = diff[0]
                raise ConfigError(
                    f"scenario differs from the plant's ({theirs.get('source')}, on /fwt/scenario): key '{k}' is "
                    f"{a.get(k)!r} here and {b.get(k)!r} in the plant's"
                    + (f' ({len(diff) - 1} more differences)' if len(diff) > 1 else '')
                    + '; give every node of a run the same scenario and overrides')
            self.ok = True
            self.rt.drop_subscription(self.sub)
            break
        return self.ok


class PlantWatch:
    """Notices a vanished plant: no message from it for ``timeout`` s of wall time once it has been
    seen (the plant sends at least one message every 0.5 s while it runs, also while it waits)."""

    def __init__(self, timeout: float):
        self.timeout = float(timeout)
        self.last = None
        self.t_sim = 0.0
        self.armed = False

    def arm(self) -> None:
        """Start watching: the plant is stepping (its start-up, e.g. a first numba compilation, is
        covered by the start-up timeouts instead)."""
        if not self.armed:
            self.armed = True
            self.last = time.monotonic()

    def seen(self, t_sim: float | None = None) -> None:
        if self.armed:
            self.last = time.monotonic()
        if t_sim is not None:
            self.t_sim = t_sim

    def check(self) -> None:
        if self.armed and self.timeout > 0 and time.monotonic() - self.last > self.timeout:
            raise NodeError(f'no message from the plant for {self.timeout:g} s (last at t = {self.t_sim:.3f} s): '
                            f'the plant is gone (killed or crashed); stopping')


def answer_measurements(rt: Runtime, answer, *, sub, sub_status, pub, pk, watch: PlantWatch,
                        exit_on_end: bool = True, before=None) -> None:
    """The controller side of the lockstep (docs/interfaces.md), for every controller node: take the new
    /fwt/measurement messages in stamp order and publish ``answer(t_ns, fields, raw) -> (pitch, torque)`` as
    /fwt/command with the same stamp; a repeated stamp (heartbeat, start-up re-send) gets the same command
    again, without stepping the controller; sim time follows the stamps. Returns on the plant's final
    /fwt/status (if ``exit_on_end``); a plant that falls silent is a NodeError (``watch``).

    fields: (t_ns, generator speed rad/s, pitch rad, nacelle velocity m/s, generator torque N m, nacelle
    acceleration m/s^2 or None) as topics.Packer.read_measurement gives them; before(): called once per
    pass, ahead of the measurements (the DISCON node takes its wind samples there)."""
    from . import cdr
    from . import topics as T
    last, cache = -1, None
    while True:
        for raw in rt.take_all(sub_status):
            watch.seen()
            if exit_on_end and json.loads(cdr.read_string(raw)).get('state') in ('done', 'error', 'stopped'):
                return
        if before is not None:
            before()
        msgs = rt.take_all(sub)
        for raw in msgs:
            try:
                fields = pk.read_measurement(raw)
            except T.ContractError as exc:
                raise NodeError(str(exc)) from None
            t_ns = fields[0]
            watch.arm()
            watch.seen(t_ns / T.NS)
            if t_ns <= last:
                if t_ns == last and cache is not None:
                    pub.publish(cache)          # repeated measurement: the same answer
                continue
            pitch, torque = answer(t_ns, fields, raw)
            cache = pk.command(t_ns, pitch, torque)
            pub.publish(cache)
            last = t_ns
            rt.set_sim_time(t_ns)
        if not msgs:
            watch.check()
            rt.wait(0.5)
        else:
            rt.housekeeping()


def run_node(name: str, body, argv=None) -> int:
    """Start a Runtime, run ``body(rt)``, map errors to one line on stderr and an exit code.

    0: finished or stopped by SIGINT/SIGTERM; 1: run-time fault (NodeError); 2: bad parameter.
    The process ends here (os._exit, after every file and DDS entity is closed): call it only as the
    body of a node executable.
    """
    rt = None
    code = 0

    def say(text):
        if rt is not None:
            rt.log(text, 'error')
        else:
            print(f'[ERROR] [{name}]: {text}', file=sys.stderr, flush=True)
    try:
        rt = Runtime(name, argv)
        try:
            body(rt)
        finally:
            if rt._pubs and name != 'recorder':
                _linger(LINGER)
    except Stop:
        code = 0
    except ConfigError as exc:
        say(str(exc))
        code = 2
    except NodeError as exc:
        say(str(exc))
        code = 1
    except KeyboardInterrupt:
        code = 0
    except Exception as exc:  # a bug: keep the traceback
        import traceback
        traceback.print_exc()
        say(f'internal error: {exc}')
        code = 3
    finally:
        if rt is not None:
            # rclpy's shutdown (executor guard conditions, context) touches the OS signal handlers:
            # hold SIGINT/SIGTERM until ours are back, so a signal during shutdown cannot kill the node
            sigs = {signal.SIGINT, signal.SIGTERM}
            signal.pthread_sigmask(signal.SIG_BLOCK, sigs)
            _exit_if_close_hangs(CLOSE_TIMEOUT)     # after the mask: its thread inherits the mask
            try:
                rt.close()
            except (Exception, KeyboardInterrupt):  # noqa: BLE001
                pass
            finally:
                signal.signal(signal.SIGINT, _on_signal)
                signal.signal(signal.SIGTERM, _on_signal)
                signal.pthread_sigmask(signal.SIG_UNBLOCK, sigs)
    # Leave now: Python's finalisation restores the default signal handlers while Fast DDS threads are
    # still alive, so a SIGINT/SIGTERM in that window (a launcher stopping the graph) would kill the node
    # with -2/-15 after it had finished cleanly. Everything is closed and flushed at this point.
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    finally:
        os._exit(code)


def _exit_if_close_hangs(seconds: float) -> None:
    """Leave with exit code 1 and every thread's traceback on stderr if closing rclpy and DDS has not
    finished after ``seconds``. faulthandler's watchdog is a C thread: it fires even when the hang holds
    the GIL (a Python timer thread could not run then)."""
    import faulthandler
    faulthandler.dump_traceback_later(seconds, exit=True)


def _linger(seconds: float) -> None:
    end = time.monotonic() + seconds
    while time.monotonic() < end and not _SIG['name']:
        time.sleep(0.02)


def status_text(state: str, t: float, k: int, message: str = '', **extra) -> str:
    return json.dumps({'state': state, 't': t, 'k': k, 'message': message, **extra})


def emit(kind: str, **data) -> None:
    """Machine-readable line on stdout for the launcher (PROGRESS / RESULT)."""
    sys.stdout.write(f'{kind} {json.dumps(data)}\n')
    sys.stdout.flush()
