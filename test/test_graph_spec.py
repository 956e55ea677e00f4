"""The graph of `fwt run` as data (fwt_studies.graph_spec), built from the command line without ROS: which
nodes start in which order, with which command, parameters, domain, bag, mode and environment; the launch
file's node list is the same."""
from __future__ import annotations

import ast
import os
import subprocess
import sys

import pytest

from fwt_cli.main import build_parser
from fwt_cli.run import run_options
from fwt_studies.graph_spec import CONTROLLERS, launch_nodes, node_command, plan
from ros_helpers import write_scenario

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _spec(tmp_path, *argv):
    args = build_parser().parse_args(['run', *argv])
    return plan(run_options(args), str(tmp_path / 'logs'))


def _names(spec):
    return [(n.name, n.executable) for n in spec.nodes]


def test_default_graph_from_the_command_line(tmp_path):
    """`fwt run SCN --bag B --domain-id 7 --duration 1`: recorder, environment, baseline controller, plant
    (the plant last: it waits for the others), each `python -c` of its fwt_ros module with the one params file;
    the scenario's absolute path and the overridden duration for every node; lockstep; the bag absolute and
    recorded; loopback discovery on domain 7 with the log folder's ROS_LOG_DIR and discovery profile."""
    scn = write_scenario(tmp_path, duration=20.0)
    spec = _spec(tmp_path, scn, '--bag', 'rel/bag', '--domain-id', '7', '--duration', '1')
    logs = str(tmp_path / 'logs')
    assert _names(spec) == [('recorder', 'recorder'), ('environment', 'environment'), ('controller', 'controller'),
                            ('plant', 'plant')]
    pf = os.path.join(logs, 'params.yaml')
    assert spec.params_file == pf
    for n in spec.nodes:
        assert n.command == node_command(n.executable, pf) and n.command[0] == sys.executable
        assert n.log == os.path.join(logs, f'{n.name}.log') and n.reads_stdout == (n.name == 'plant')
    p = spec.parameters
    assert p['/**'] == {'scenario': scn, 'duration': 1.0, 'use_sim_time': True}
    assert p['plant'] == {'scenario': scn, 'duration': 1.0, 'startup_timeout': 30.0, 'real_time_factor': 0.0,
                          'command_timeout': 10.0, 'wait_for_recorder': True, 'progress_period': 0.5,
                          'stop_reason_file': os.path.join(logs, 'stop_reason')}
    assert p['controller'] == {'scenario': scn, 'duration': 1.0, 'startup_timeout': 30.0,
                               'min_command_subscribers': 2, 'kind': 'baseline'}   # the plant and the recorder
    assert p['environment'] == {'scenario': scn, 'duration': 1.0, 'startup_timeout': 30.0}
    bag = os.path.abspath('rel/bag')
    assert p['recorder'] == {'bag': bag, 'bag_reserved': True, 'storage': 'mcap', 'plant_timeout': 3.0}
    assert set(p) == {'/**', 'plant', 'controller', 'environment', 'recorder'}
    assert (spec.bag, spec.storage, spec.mode, spec.domain_id, spec.domain_how) == (bag, 'mcap', 'lockstep', 7, 'given')
    assert (spec.duration, spec.dt, spec.scenario_path) == (1.0, 0.05, scn)
    e = spec.env
    assert e['ROS_DOMAIN_ID'] == '7' and e['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert e['ROS_LOG_DIR'] == os.path.join(logs, 'ros') and 'ROS_LOCALHOST_ONLY' not in e
    assert e['FASTRTPS_DEFAULT_PROFILES_FILE'] == os.path.join(logs, 'fast_discovery.xml')
    assert (e['FWT_SCENARIO'], float(e['FWT_DURATION']), float(e['FWT_DT'])) == (scn, 1.0, 0.05)
    assert not os.path.exists(logs) and not os.path.exists(bag)     # building a spec writes nothing


def test_real_time_without_bag(tmp_path):
    """--no-bag --real-time-factor 2 --controller nacelle_feedback --storage sqlite3: no recorder, the plant
    does not wait for one, the controller needs one command subscriber (the plant), real-time mode."""
    scn = write_scenario(tmp_path, duration=5.0)
    spec = _spec(tmp_path, scn, '--no-bag', '--real-time-factor', '2', '--controller', 'nacelle_feedback',
                 '--domain-id', '0')
    assert _names(spec) == [('environment', 'environment'), ('controller', 'controller_nacelle_feedback'),
                            ('plant', 'plant')]
    assert spec.bag is None and 'recorder' not in spec.parameters
    assert spec.parameters['plant']['wait_for_recorder'] is False
    assert spec.parameters['plant']['real_time_factor'] == 2.0
    assert spec.parameters['controller_nacelle_feedback']['min_command_subscribers'] == 1
    assert 'kind' not in spec.parameters['controller_nacelle_feedback']   # the executable is the kind
    assert (spec.mode, spec.real_time_factor, spec.env['ROS_DOMAIN_ID']) == ('real_time', 2.0, '0')


def test_external_controller(tmp_path):
    """--controller external: every node but a controller; the user's controller reads the '/**' section."""
    scn = write_scenario(tmp_path, duration=5.0)
    spec = _spec(tmp_path, scn, '--bag', str(tmp_path / 'b'), '--controller', 'external', '--domain-id', '9')
    assert spec.external and _names(spec) == [('recorder', 'recorder'), ('environment', 'environment'),
                                              ('plant', 'plant')]
    assert set(spec.parameters) == {'/**', 'plant', 'environment', 'recorder'}


def test_controller_command(tmp_path):
    """--controller-cmd "CMD ARGS": the command split as a shell would, with `--ros-args --params-file PARAMS`
    appended, as the controller role; no fwt controller section in the params file."""
    scn = write_scenario(tmp_path, duration=5.0)
    spec = _spec(tmp_path, scn, '--no-bag', '--domain-id', '3', '--controller-cmd', "python 'my ctl.py' --gain 2")
    assert not spec.external and _names(spec) == [('environment', 'environment'), ('controller', None),
                                                  ('plant', 'plant')]
    ctl = spec.node('controller')
    assert ctl.command == ['python', 'my ctl.py', '--gain', '2', '--ros-args', '--params-file', spec.params_file]
    assert spec.controller_cmd == ['python', 'my ctl.py', '--gain', '2']
    assert set(spec.parameters) == {'/**', 'plant', 'environment'}


def test_discon_controller(tmp_path, monkeypatch):
    """--controller discon --discon-lib L --discon-in F: the controller_discon node with both files absolute and
    a work folder in the run's log folder; Python's fault handler on in that process (a crash in the library
    leaves the Python stack in its log)."""
    scn = write_scenario(tmp_path, duration=5.0)
    (tmp_path / 'lib.so').write_bytes(b'\x7fELF' + bytes(60))     # resolve_files checks the ELF header only
    (tmp_path / 'D.IN').write_text('! parameters\n')
    monkeypatch.chdir(tmp_path)
    spec = _spec(tmp_path, scn, '--no-bag', '--domain-id', '4', '--controller', 'discon', '--discon-lib', 'lib.so',
                 '--discon-in', 'D.IN')
    assert _names(spec) == [('environment', 'environment'), ('controller', 'controller_discon'), ('plant', 'plant')]
    p = spec.parameters['controller_discon']
    assert p['discon_lib'] == str(tmp_path / 'lib.so') and p['discon_in'] == str(tmp_path / 'D.IN')
    assert p['work_dir'] == os.path.join(spec.log_dir, 'discon') and 'kind' not in p
    assert spec.discon == (str(tmp_path / 'lib.so'), str(tmp_path / 'D.IN'))
    assert spec.node('controller').env == {'PYTHONFAULTHANDLER': '1'}
    assert all(n.env == {} for n in spec.nodes if n.name != 'controller')


@pytest.mark.parametrize('controller', list(CONTROLLERS))
def test_launch_file_has_the_same_nodes_and_parameters(tmp_path, controller):
    """launch/fwt.launch.py starts launch_nodes(...): the spec's executables in the spec's order, and each
    parameter it sets has the value `fwt run` gives that node; its CONTROLLERS mapping is the spec's."""
    scn = write_scenario(tmp_path, duration=5.0)
    bag = str(tmp_path / 'b')
    argv = [scn, '--bag', bag, '--domain-id', '5', '--real-time-factor', '3']
    argv += ['--controller', controller] if controller != 'discon' else []
    spec = _spec(tmp_path, *argv)
    nodes = launch_nodes(controller, scn, bag, 'mcap', 3.0)
    if controller != 'discon':
        assert [exe for exe, _p in nodes] == [n.executable for n in spec.nodes]
        for exe, params in nodes:
            assert {k: v for k, v in spec.parameters[exe].items() if k in params} == params, exe
    else:
        assert [exe for exe, _p in nodes] == ['recorder', 'environment', 'controller_discon', 'plant']
    src = open(os.path.join(ROOT, 'launch', 'fwt.launch.py'), encoding='utf-8').read()
    tree = ast.parse(src)
    mapping = next(n for n in ast.walk(tree) if isinstance(n, ast.Assign) and getattr(n.targets[0], 'id', '') ==
                   'CONTROLLERS')
    assert ast.literal_eval(mapping.value) == CONTROLLERS
    assert 'launch_nodes(' in src


def test_spec_needs_no_ros(tmp_path):
    """Building the spec imports neither rclpy nor any ROS message package."""
    scn = write_scenario(tmp_path, duration=5.0)
    code = ('import sys; sys.path.insert(0, %r)\n'
            'from fwt_cli.main import build_parser; from fwt_cli.run import run_options\n'
            'from fwt_studies.graph_spec import plan\n'
            's = plan(run_options(build_parser().parse_args(["run", %r, "--bag", "b", "--domain-id", "1"])), "l")\n'
            'assert [n.name for n in s.nodes] == ["recorder", "environment", "controller", "plant"]\n'
            'print(sorted(m for m in sys.modules if m.startswith(("rclpy", "sensor_msgs", "rosgraph"))))\n'
            % (ROOT, scn))
    r = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == '[]'
