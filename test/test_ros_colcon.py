"""`ros2 run` compatibility: colcon builds the package into a temporary install space, each
executable is resolved exactly as `ros2 run fwt <exe>` does (ament_index get_package_prefix +
lib/fwt/<exe>) and run in two short graphs that use all six of them."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from fwt_ros.bag import read_bag
from ros_helpers import domain_id, read, stop_all, write_scenario

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VENV = os.path.dirname(os.path.dirname(sys.executable))
EXES = ('environment', 'plant', 'controller', 'controller_nacelle_feedback', 'controller_discon', 'recorder',
        'player')


@pytest.fixture(scope='module')
def install(tmp_path_factory):
    colcon = os.path.join(VENV, 'bin', 'colcon')
    if not os.path.exists(colcon):
        pytest.skip('colcon is not installed in the venv (bash setup.sh installs it)')
    ws = tmp_path_factory.mktemp('ws')
    shutil.copytree(ROOT, ws / 'src' / 'fwt', ignore=shutil.ignore_patterns(
        '.venv', '.git', 'out', 'build', 'install', 'log', '__pycache__', '*.egg-info', '.pytest_cache', 'bench'))
    env = dict(os.environ, PATH=os.path.join(VENV, 'bin') + os.pathsep + os.environ.get('PATH', ''))
    r = subprocess.run([colcon, 'build', '--base-paths', 'src'], cwd=ws, env=env, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    # colcon-bash: the usual install/setup.bash, which puts the package on AMENT_PREFIX_PATH
    setup_bash = ws / 'install' / 'setup.bash'
    assert setup_bash.exists()
    r = subprocess.run(['bash', '-c', f'source {setup_bash} && echo "$AMENT_PREFIX_PATH"'], capture_output=True,
                       text=True, timeout=60)
    assert str(ws / 'install' / 'fwt') in r.stdout, r.stdout + r.stderr
    assert (ws / 'install' / 'fwt' / 'share' / 'fwt' / 'launch' / 'fwt.launch.py').exists()
    prefix = ws / 'install' / 'fwt'
    site = prefix / 'lib' / f'python{sys.version_info.major}.{sys.version_info.minor}' / 'site-packages'
    run_env = dict(os.environ, AMENT_PREFIX_PATH=f'{prefix}{os.pathsep}{VENV}', PYTHONPATH=str(site))
    return ws, prefix, run_env


def _resolve(run_env):
    """What `ros2 run fwt <exe>` executes, looked up through ament_index_python."""
    code = ('import os, sys\nfrom ament_index_python.packages import get_package_prefix\n'
            f'for exe in {list(EXES)!r}:\n'
            "    p = os.path.join(get_package_prefix('fwt'), 'lib', 'fwt', exe)\n"
            '    assert os.path.isfile(p) and os.access(p, os.X_OK), p\n'
            '    print(p)\n')
    r = subprocess.run([sys.executable, '-c', code], env=run_env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    return dict(zip(EXES, r.stdout.split()))


def test_ros2_run_resolution_and_graph(install, tmp_path):
    """Every executable resolves under the temporary install and has the venv's python as its
    interpreter; graph 1 (environment, controller, plant, recorder) and graph 2 (player replaying
    graph 1's wind, controller_nacelle_feedback, plant, recorder) run to the end: 41 steps each,
    the replayed wind bit-identical, the two controllers' pitch different, and graph 1's wave
    elevation (the scenario has JONSWAP waves) recorded bit-identical to fwt_env.waves."""
    from fwt_studies.graph_spec import ros_env, write_params
    ws, prefix, run_env = install
    exes = _resolve(run_env)
    for exe, path in exes.items():
        assert path.startswith(str(prefix)), path
        with open(path, encoding='utf-8') as fh:
            first = fh.readline()
        assert first.startswith('#!') and VENV in first, first
    scn = write_scenario(tmp_path, duration=2.0, wind='{type: step, speed: 16.0, step: 1.5, time: 0.5}',
                         extra='waves: {type: jonswap, Hs: 4.0, Tp: 10.0, depth: 320.0, seed: 3}')

    def graph(name, nodes, bag):
        env = ros_env(domain_id(), str(tmp_path / f'log_{name}'), base=run_env)
        common = {'scenario': scn, 'startup_timeout': 60.0}
        per = {'recorder': {'bag': str(bag)},
               'plant': {**common, 'wait_for_recorder': True},
               'environment': common, 'player': {'bag': str(tmp_path / 'bag1'), 'duration': 2.0},
               'controller': {**common, 'min_command_subscribers': 2},
               'controller_nacelle_feedback': {**common, 'min_command_subscribers': 2}}
        pf = write_params(str(tmp_path / f'{name}.yaml'), {n: per[n] for n in nodes})
        procs, logs = [], []
        try:
            for n in nodes:
                logs.append(str(tmp_path / f'{name}_{n}.log'))
                with open(logs[-1], 'w', encoding='utf-8') as fh:
                    procs.append(subprocess.Popen([exes[n], '--ros-args', '--params-file', pf], env=env, stdout=fh,
                                                  stderr=subprocess.STDOUT, start_new_session=True))
            for p, log in zip(procs, logs):
                assert p.wait(90) == 0, read(log)
        finally:
            stop_all(procs)
        return read_bag(bag)

    b1 = graph('g1', ['recorder', 'environment', 'controller', 'plant'], tmp_path / 'bag1')
    b2 = graph('g2', ['recorder', 'player', 'controller_nacelle_feedback', 'plant'], tmp_path / 'bag2')
    for b in (b1, b2):
        assert b.final_status['state'] == 'done' and b.counts['/fwt/outputs'] == 41
    assert np.array_equal(b1.wind[1], b2.wind[1])
    # the environment also published the sea state's elevation, sample for sample
    from fwt_compose.scenario import build_waves, load_scenario
    eta = build_waves(load_scenario(scn)).elevation(np.arange(41) * 0.05)
    assert b1.counts['/fwt/wave_elevation'] == 41 and np.array_equal(b1.wave_elevation[1], eta)
    assert np.ptp(eta) > 0.1          # a real sea state (Hs = 4 m), not still water
    assert b1.sea_state['type'] == 'jonswap' and b1.sea_state['Hs'] == 4.0 and b1.sea_state['Tp'] == 10.0
    assert np.max(np.abs(b1['blade_pitch'] - b2['blade_pitch'])) > 0.0
