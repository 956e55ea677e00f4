"""ROS 2 node ``controller_discon``: any Bladed-style DISCON library (ROSCO by default) as the controller.

Thin adapter around fwt_controller.discon.DisconController: /fwt/measurement (and the hub-height
wind of /fwt/wind, which the library reads as its anemometer) -> avrSWAP -> DISCON -> /fwt/command.
One command per measurement stamp, as the contract requires. The library's error (aviFAIL < 0)
ends the node with that message (exit 1), and the plant then stops the run naming /fwt/command.

Parameters: discon_lib (default: ROSCO's libdiscon.so of the rosco wheel), discon_in (default:
ROSCO's NREL-5MW DISCON.IN; config/discon/DISCON_spar*.IN are tuned for the spars), work_dir (where
the library writes its files: ROSCO's LoggingLevel files are <work_dir>/<stem of discon_in>.RO.dbg,
.RO.dbg2, .RO.dbg3; fwt run gives <run log folder>/discon), scenario, duration, min_command_subscribers, startup_timeout,
plant_timeout, exit_on_plant_end.
"""
from __future__ import annotations

import sys
import tempfile

from . import topics as T
from ._node import NodeError, PlantWatch, ScenarioCheck, answer_measurements, run_node, scenario_param


def main(argv=None) -> int:
    return run_node('controller_discon', _discon, argv)


def _discon(rt) -> None:
    from fwt_controller.discon import DisconController, DisconError
    from fwt_compose.scenario import build_model_for

    lib = rt.param('discon_lib', '', doc='DISCON shared library ("" = ROSCO from the rosco wheel)')
    infile = rt.param('discon_in', '', doc='its parameter file ("" = ROSCO NREL-5MW DISCON.IN)')
    work = rt.param('work_dir', '', doc='directory for the files the library writes ("" = a temporary one)')
    duration = rt.param('duration', 0.0, 0.0, 1e6, 's', doc="override of the scenario's duration (0: keep)")
    scn = scenario_param(rt, {'duration': duration} if duration > 0 else None)
    min_subs = rt.param('min_command_subscribers', 1, 1, 100)
    startup_timeout = rt.param('startup_timeout', 30.0, 0.1, 3600.0, 's')
    exit_on_end = rt.param('exit_on_plant_end', True)
    watch = PlantWatch(rt.param('plant_timeout', 3.0, 0.0, 3600.0, 's', doc='0: never give up on the plant'))
    model = build_model_for(scn)
    eff = float(model.turbine.rotor['generator_efficiency'])
    ctl = DisconController(lib or None, infile or None, scn.dt, model.gearbox_ratio,
                           work or tempfile.mkdtemp(prefix='fwt-discon-'), generator_efficiency=eff)
    rt.log(f'DISCON library {ctl.lib} with {ctl.infile}')
    pk = T.Packer()
    pub = rt.publisher(T.COMMAND)
    sub = rt.subscription(T.MEASUREMENT, raw=True)
    sub_wind = rt.subscription(T.WIND, raw=True)
    sub_status = rt.subscription(T.STATUS, raw=True)
    # the library has its own parameter file: the controller block of the scenario is not compared
    check = ScenarioCheck(rt, scn, ignore=('controller.file', 'controller.gains', 'controller.k_nv'))
    rt.wait_until(lambda: check.poll() and pub.get_subscription_count() >= min_subs, startup_timeout,
                  lambda: f'{T.COMMAND}: fewer than {min_subs} subscriber(s) after {startup_timeout:g} s '
                  f'(is the plant running on this ROS_DOMAIN_ID?)')
    winds: dict[int, float] = {}

    def take_winds() -> bool:
        for r in rt.take_all(sub_wind):
            try:
                t, v = pk.read_wind(r)
            except T.ContractError as exc:
                raise NodeError(str(exc)) from None
            if t > answered[0]:
                winds[t] = v
        return False
    answered = [-1]                         # stamp of the last answer, ns

    def answer(t_ns, fields, raw):
        _t, w, pitch, _nv, torque, acc = fields
        if t_ns not in winds:                   # inputs are published ahead; wait briefly for this one
            rt.wait_until(lambda: take_winds() or t_ns in winds, 5.0,
                          f'no {T.WIND} sample stamped t = {t_ns / T.NS:.3f} s within 5 s', poll=0.001)
        v = winds.pop(t_ns, 0.0)
        for old in [s for s in winds if s < t_ns]:
            del winds[old]
        try:
            p_cmd, q_cmd = ctl.step(t_ns / T.NS, w, pitch, torque, acc or 0.0, _azimuth(raw, pk), v)
        except DisconError as exc:
            raise NodeError(f'DISCON library {ctl.lib}: {exc}') from None
        for msg in ctl.warnings:
            rt.log(f'DISCON: {msg}', 'warning')
        ctl.warnings.clear()
        answered[0] = t_ns
        return p_cmd, q_cmd

    try:
        answer_measurements(rt, answer, sub=sub, sub_status=sub_status, pub=pub, pk=pk, watch=watch,
                            exit_on_end=exit_on_end, before=take_winds)
    finally:
        ctl.finish(max(answered[0], 0) / T.NS)
        files = ctl.output_files()
        if files:       # ROSCO's LoggingLevel > 0 files (.RO.dbg, .dbg2, .dbg3)
            rt.log(f'DISCON library files: {", ".join(files)}')
        rt.flush_publishers(2.0)


def _azimuth(raw, pk) -> float:
    """Generator azimuth (rad) of a measurement, position[generator]."""
    r = pk._meas.read(raw)
    return r[1][0] if r is not None else 0.0


if __name__ == '__main__':
    sys.exit(main())
