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
