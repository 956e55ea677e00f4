"""ROS 2 nodes ``controller`` (baseline gain-scheduled PI, fwt_controller.baseline) and
``controller_nacelle_feedback`` (PI plus nacelle-velocity feedback,
fwt_controller.floating_feedback).

Only the topic contract (docs/interfaces.md): for every /fwt/measurement stamped t_k,
publish one /fwt/command stamped t_k. The controller state is reset from the first
measurement (generator speed, applied pitch, applied generator torque), exactly as
fwt_compose.simulate resets it from the initial state.

The gains are ROS parameters that can be changed during a run (``ros2 param set
/controller kp 0.008`` or the SetParameters service): ``kp`` (s) and ``Ti`` (s), the
paper's notation (DISCON's PC_KP = kp, PC_KI = kp/Ti), and ``k_nv`` (rad/(m/s)) for the
nacelle-feedback controller. A value out of range is rejected with the accepted range as
the reason. An accepted change applies from the next measurement on, bumplessly: the integrator is
rescaled so that the PI output is continuous (BaselineController.retuned), so the pitch does
not jump (a 0.4 % gain change moves it by about 1e-6 rad in the next step).
"""
from __future__ import annotations

import sys
from dataclasses import replace

from . import topics as T
from ._node import PlantWatch, ScenarioCheck, answer_measurements, run_node, scenario_param


def main(argv=None) -> int:
    return run_node('controller', lambda rt: _controller(rt, None), argv)


def main_nacelle_feedback(argv=None) -> int:
    return run_node('controller_nacelle_feedback', lambda rt: _controller(rt, 'nacelle_feedback'), argv)


class Gains:
    """The settable gains of a running controller (ROS parameters kp, Ti and k_nv)."""

    def __init__(self, rt, holder):
        from fwt_controller.baseline import GAIN_SPEC
        from fwt_controller.floating_feedback import NacelleFeedbackController
        self.rt, self.holder = rt, holder
        ctl = holder[0]
        p = ctl.params
        self.spec = dict(GAIN_SPEC)
        self.names = ['kp', 'Ti']
        values = {'kp': p.KP, 'Ti': p.KP / p.KI}
        if isinstance(ctl, NacelleFeedbackController):
            from fwt_controller.baseline import CONTROLLER_SPEC
            self.spec['k_nv'] = CONTROLLER_SPEC['k_nv']
            self.names.append('k_nv')
            values['k_nv'] = ctl.k_nv
        for name in self.names:
            f = self.spec[name]     # the range goes into the descriptor (ros2 param describe shows it)
            rt.param(name, float(values[name]), f.lo, f.hi, f.unit, read_only=False,
                     doc={'kp': 'proportional gain on the generator-speed error (PC_KP)',
                          'Ti': 'integral time constant, PC_KI = kp/Ti',
                          'k_nv': 'nacelle-velocity feedback gain'}[name])
        self.values = values
        self._new = None
        rt.node.fwt_validate = self._validate     # ours first: the reason names the node and the range
        rt.node.add_on_set_parameters_callback(self._on_set)

    def _validate(self, params):
        """None if every gain in ``params`` is a number in its range (integers count: the node takes them as
        floats), else the reason; keeps the accepted set for _on_set."""
        from fwt_config.schema import ConfigError, check_value
        new = dict(self.values)
        for prm in params:
            if prm.name not in self.names:
                continue
            v = prm.value
            if isinstance(v, int) and not isinstance(v, bool):
                v = float(v)
            if not isinstance(v, float):
                return f"/{self.rt.node.get_fully_qualified_name().lstrip('/')}: parameter '{prm.name}': expected a number"
            try:
                new[prm.name] = check_value(self.rt.node.get_fully_qualified_name(), prm.name, v, self.spec[prm.name])
            except ConfigError as exc:
                return str(exc)
        self._new = new
        return None

    def _on_set(self, params):
        from rcl_interfaces.msg import SetParametersResult
        reason = self._validate(params)
        if reason:
            return SetParametersResult(successful=False, reason=reason)
        if self._new != self.values:
            self._apply(self._new)
        return SetParametersResult(successful=True)

    def _apply(self, new):
        ctl = self.holder[0]
        p = replace(ctl.params, KP=new['kp'], KI=new['kp'] / new['Ti'],
                    **({'k_nv': new['k_nv']} if 'k_nv' in new else {}))
        self.holder[0] = ctl.retuned(p)     # bumpless: the PI output is continuous (fwt_controller.baseline)
        self.values = new
        self.rt.log('gains now ' + ', '.join(f'{k} = {v:g}' for k, v in new.items()))


def _controller(rt, force_kind) -> None:
    from fwt_controller.baseline import Measurement
    from fwt_compose.scenario import build_controller

    kind = force_kind or rt.param('kind', 'baseline', choices=('baseline', 'nacelle_feedback'))
    duration = rt.param('duration', 0.0, 0.0, 1e6, 's', doc="override of the scenario's duration (0: keep)")
    scn = scenario_param(rt, {'controller': {'kind': kind}, **({'duration': duration} if duration > 0 else {})})
    min_subs = rt.param('min_command_subscribers', 1, 1, 100)
    startup_timeout = rt.param('startup_timeout', 30.0, 0.1, 3600.0, 's')
    exit_on_end = rt.param('exit_on_plant_end', True)
    watch = PlantWatch(rt.param('plant_timeout', 3.0, 0.0, 3600.0, 's', doc='0: never give up on the plant'))
    holder = [build_controller(scn), False]      # [controller, started]
    gains = Gains(rt, holder)
    pk = T.Packer()
    pub = rt.publisher(T.COMMAND)
    sub = rt.subscription(T.MEASUREMENT, raw=True)
    sub_status = rt.subscription(T.STATUS, raw=True)
    check = ScenarioCheck(rt, scn)
    rt.wait_until(lambda: check.poll() and pub.get_subscription_count() >= min_subs, startup_timeout,
                  lambda: (f'{T.COMMAND}: fewer than {min_subs} subscriber(s) after {startup_timeout:g} s '
                           f'(is the plant running on this ROS_DOMAIN_ID?)') if check.ok else
                  f'no message on {T.SCENARIO} within {startup_timeout:g} s (is the plant running on this '
                  f'ROS_DOMAIN_ID?)')
    def answer(t_ns, fields, _raw):
        _t, w, pitch, nv, torque, _acc = fields
        ctl = holder[0]
        if not holder[1]:
            ctl.reset(gen_speed=w, pitch=pitch, gen_torque=torque)
            holder[1] = True
        c = ctl.step(Measurement(t_ns / T.NS, w, pitch, nv))
        return c.pitch, c.gen_torque

    try:
        answer_measurements(rt, answer, sub=sub, sub_status=sub_status, pub=pub, pk=pk, watch=watch,
                            exit_on_end=exit_on_end)
    finally:
        del gains
        rt.flush_publishers(2.0)


if __name__ == '__main__':
    sys.exit(main())
