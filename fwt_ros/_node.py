"""What every fwt node shares: rclpy start-up with our own signal handling, typed parameters
with range checks, a blocking multi-subscription receive loop, and a clean shutdown.

Design notes (see ../shared/docs/ros2-wheels.md):

* signals: rclpy is initialised with SignalHandlerOptions.NO and SIGINT/SIGTERM only set a
  flag, so every node leaves through its ``finally`` (bag closed, DDS entities destroyed, no
  /dev/shm leftovers) and exits 0;
* receiving: no executor; the nodes wait on a low-level rcl wait set and take messages
  themselves (twice as fast as the SingleThreadedExecutor, and the order of processing
  is ours, buffered by stamp);
* waits are sliced (<= 0.1 s) so that a signal is seen promptly.
"""
from __future__ import annotations

import json
import math
import signal
import sys
import time

from fwt_sim.schema import ConfigError


class NodeError(RuntimeError):
    """A run-time fault of a node (missing topic, bad message): one line, no traceback."""


class Stop(Exception):
    """SIGINT/SIGTERM arrived."""


_SIG = {'name': None}


def _on_signal(signum, _frame):
    _SIG['name'] = signal.Signals(signum).name


def stop_requested() -> str | None:
    return _SIG['name']


class Runtime:
    """rclpy context + one node, parameters, and a receive loop over subscriptions."""

    def __init__(self, name: str, argv=None):
        import rclpy
        from rclpy.node import Node
        from rclpy.parameter import Parameter
        from rclpy.signals import SignalHandlerOptions
        signal.signal(signal.SIGINT, _on_signal)
        signal.signal(signal.SIGTERM, _on_signal)
        argv = list(sys.argv if argv is None else argv)
        self.rclpy = rclpy
        rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
        self.node = Node(name, start_parameter_services=False, enable_rosout=False,
                         automatically_declare_parameters_from_overrides=False,
                         parameter_overrides=[Parameter('use_sim_time', value=True)])
        self.name = name
        self._subs = []
        self._pubs = []
        from rclpy.impl.implementation_singleton import rclpy_implementation as _r
        self._r = _r
        self._ws = None

    # --- parameters ---------------------------------------------------------------------------------
    def param(self, name: str, default, lo=None, hi=None, unit: str = '', choices=None, doc: str = ''):
        """Declare and return a parameter; ConfigError naming it and the accepted range/choices."""
        from rclpy.exceptions import InvalidParameterTypeException
        try:
            p = self.node.declare_parameter(name, default)
        except InvalidParameterTypeException:
            raise ConfigError(f"parameter '{name}': wrong type; expected "
                              f'{type(default).__name__} {_range_text(lo, hi, unit, choices)}'.rstrip()) from None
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
    def publisher(self, topic: str):
        from . import topics as T
        pub = self.node.create_publisher(T.msg_class(T.TYPES[topic]), topic, T.qos(topic))
        self._pubs.append(pub)
        return pub

    def subscription(self, topic: str, raw: bool = False, msg_type=None, qos=None):
        from . import topics as T
        cls = msg_type or T.msg_class(T.TYPES[topic])
        sub = self.node.create_subscription(cls, topic, lambda _m: None, qos or T.qos(topic), raw=raw)
        self._subs.append(sub)
        self._ws = None
        return sub

    def take(self, sub):
        """Next message of ``sub`` (message object, or bytes for raw subscriptions) or None."""
        with sub.handle:
            r = sub.handle.take_message(sub.msg_type, sub.raw)
        return None if r is None else r[0]

    def take_all(self, sub):
        out = []
        while True:
            m = self.take(sub)
            if m is None:
                return out
            out.append(m)

    def wait(self, timeout: float) -> bool:
        """Block until one of the subscriptions has data (True) or ``timeout`` s pass (False).
        Raises Stop on SIGINT/SIGTERM. The wait is sliced so that signals are seen within 0.1 s."""
        if self._ws is None:
            self._ws = self._r.WaitSet(len(self._subs), 0, 0, 0, 0, 0, self.node.context.handle)
        end = time.monotonic() + max(timeout, 0.0)
        while True:
            if _SIG['name']:
                raise Stop(_SIG['name'])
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
            left = end - time.monotonic()
            if left <= 0:
                return
            time.sleep(min(left, 0.05))

    def wait_until(self, cond, timeout: float, what: str, poll: float = 0.02):
        """Poll ``cond()`` until true; NodeError(what) after ``timeout`` s of wall time."""
        end = time.monotonic() + timeout
        while not cond():
            if time.monotonic() > end:
                raise NodeError(what)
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

    def log(self, text: str) -> None:
        print(f'[{self.name}] {text}', file=sys.stderr, flush=True)

    def close(self) -> None:
        try:
            self.node.destroy_node()
        finally:
            self.rclpy.try_shutdown()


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
    from fwt_sim.scenario import load_scenario
    name = rt.param('scenario', 'default', doc='scenario YAML path or shipped name')
    return load_scenario(name, overrides)


def run_node(name: str, body, argv=None) -> int:
    """Start a Runtime, run ``body(rt)``, map errors to one line on stderr and an exit code.

    0: finished or stopped by SIGINT/SIGTERM; 1: run-time fault (NodeError); 2: bad parameter.
    """
    rt = None
    code = 0
    try:
        rt = Runtime(name, argv)
        body(rt)
    except Stop:
        code = 0
    except ConfigError as exc:
        print(f'{name}: error: {exc}', file=sys.stderr, flush=True)
        code = 2
    except NodeError as exc:
        print(f'{name}: error: {exc}', file=sys.stderr, flush=True)
        code = 1
    except KeyboardInterrupt:
        code = 0
    except Exception as exc:  # a bug: keep the traceback
        import traceback
        traceback.print_exc()
        print(f'{name}: internal error: {exc}', file=sys.stderr, flush=True)
        code = 3
    finally:
        if rt is not None:
            try:
                rt.close()
            except Exception:  # noqa: BLE001
                pass
    return code


def status_text(state: str, t: float, k: int, message: str = '', **extra) -> str:
    return json.dumps({'state': state, 't': t, 'k': k, 'message': message, **extra})


def emit(kind: str, **data) -> None:
    """Machine-readable line on stdout for the launcher (PROGRESS / RESULT)."""
    sys.stdout.write(f'{kind} {json.dumps(data)}\n')
    sys.stdout.flush()

