"""Test-wide settings.

Every ROS process a test starts inherits ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST (DDS
stays on loopback) and a ROS_DOMAIN_ID private to this pytest process; log files go
to a temporary directory instead of ~/.ros/log.
"""
import os
import sys
import tempfile

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if ROOT not in sys.path:
    sys.path.insert(0, ROOT)

os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
# pytest-xdist (the README's test command runs the suite on every core): each worker process takes a
# disjoint slice of the test domain range, so two workers' graphs never share a ROS domain.
_worker = os.environ.get('PYTEST_XDIST_WORKER', '')
if _worker.startswith('gw') and _worker[2:].isdigit():
    _n = max(1, int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1')))
    _base = int(os.environ.get('FWT_TEST_DOMAIN_BASE', '50'))
    _span = int(os.environ.get('FWT_TEST_DOMAIN_SPAN', '50'))
    _slice = max(1, _span // _n)
    os.environ['FWT_TEST_DOMAIN_BASE'] = str(_base + int(_worker[2:]) % _n * _slice)
    os.environ['FWT_TEST_DOMAIN_SPAN'] = str(_slice)
    os.environ.pop('ROS_DOMAIN_ID', None)
os.environ.setdefault('ROS_DOMAIN_ID', str(int(os.environ.get('FWT_TEST_DOMAIN_BASE', '50'))
                                            + os.getpid() % int(os.environ.get('FWT_TEST_DOMAIN_SPAN', '40'))))
os.environ.setdefault('ROS_LOG_DIR', tempfile.mkdtemp(prefix='fwt-roslog-'))
os.environ.setdefault('MPLBACKEND', 'Agg')

# A shell that starts pytest in the background (`cmd &` without job control) sets SIGINT to "ignore",
# and an ignored signal stays ignored across exec: the Ctrl-C tests of `fwt simulate` and `fwt run`
# would then see their SIGINT dropped. A handled signal is reset to the default by exec, so each child
# starts as from a terminal.
import signal  # noqa: E402

signal.signal(signal.SIGINT, signal.default_int_handler)


def pytest_configure(config):
    # Once, in the controlling process, before any worker or node starts: compile (cold cache) or load every
    # kernel (test/warm_kernels.py says why). A worker of pytest-xdist has PYTEST_XDIST_WORKER set.
    if os.environ.get('PYTEST_XDIST_WORKER') or os.environ.get('FWT_TEST_NO_WARMUP'):
        return
    import subprocess
    r = subprocess.run([sys.executable, os.path.join(ROOT, 'test', 'warm_kernels.py')],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise pytest.UsageError('test/warm_kernels.py failed:\n' + r.stderr[-2000:])


def _starts_ros_graphs(path: str) -> bool:
    """Whether a test file starts ROS 2 node processes (the graph, single nodes, `fwt run`)."""
    name = os.path.basename(path)
    if name.startswith('test_ros_') or name in ('test_discon_faults.py', 'test_fuzz_files.py', 'test_bad_cli.py',
                                                'test_graph_spec.py'):
        return True
    with open(path, encoding='utf-8') as fh:
        src = fh.read()
    return any(k in src for k in ('run_graph(', 'start_node(', 'launch_nodes('))


_ROS_FILES: dict = {}


def _is_ros_file(path: str) -> bool:
    if path not in _ROS_FILES:
        _ROS_FILES[path] = _starts_ros_graphs(path)
    return _ROS_FILES[path]


@pytest.hookimpl(tryfirst=True)
def pytest_xdist_make_scheduler(config, log):
    """pytest-xdist (the README's `-n auto`): whole test files go to the workers, and every file that
    starts ROS 2 nodes goes to ONE worker, one graph at a time, as in a serial run: the graphs' start-up
    and vanished-node time-outs (3 s) are product figures, and two graphs starting at once on two cores
    would test the machine's load instead. The other files (numerics, CLI, studies) share the cores.
    (xdist's own --dist loadgroup does not work with pytest 9: it renames item._nodeid, which pytest 9
    no longer reads.)"""
    from xdist.scheduler import LoadScopeScheduling

    class RosOnOneWorker(LoadScopeScheduling):
        def _split_scope(self, nodeid: str) -> str:
            path = nodeid.split('::', 1)[0]
            return 'ROS 2 graphs' if _is_ros_file(os.path.join(str(config.rootpath), path)) else path

    return RosOnOneWorker(config, log)


@pytest.fixture(scope='session')
def turbine():
    from fwt_sim.turbine import load_turbine
    return load_turbine('nrel5mw')


@pytest.fixture(scope='session')
def models(turbine):
    """Models of the four shipped platforms, built once."""
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    return {n: build_model(turbine, load_platform(n, turbine))
            for n in ('spar1', 'spar2', 'spar3', 'oc3_hywind')}


@pytest.fixture(scope='session')
def oc3_controller():
    from fwt_controller.baseline import BaselineController, load_controller_params
    from fwt_config.schema import config_path
    return BaselineController(load_controller_params(config_path('controller', 'nrel5mw_oc3.yaml')))
