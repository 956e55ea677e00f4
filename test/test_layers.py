"""The layering of fwt's packages (DEVELOPERS.md, issue 9): command line and studies
(fwt_studies) -> nodes (fwt_ros) -> plant, controller, inputs (fwt_sim, fwt_controller,
fwt_env) -> config (fwt_sim.schema).  A module imports only from its own layer or below, and
physics and control never import rclpy.  Checked on the source text (AST), every import,
including the ones inside functions."""
import ast
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RANK = {'fwt_sim': 0, 'fwt_controller': 0, 'fwt_env': 0, 'fwt_ros': 1, 'fwt_studies': 2}
ROS_PACKAGES = ('rclpy', 'rosgraph_msgs', 'sensor_msgs', 'std_msgs', 'geometry_msgs', 'builtin_interfaces',
                'rcl_interfaces')


def _modules():
    for pkg in RANK:
        for name in sorted(os.listdir(os.path.join(ROOT, pkg))):
            if name.endswith('.py'):
                yield pkg, os.path.join(ROOT, pkg, name)


def _imports(path):
    tree = ast.parse(open(path, encoding='utf-8').read(), path)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name.split('.')[0], node.lineno
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.module.split('.')[0], node.lineno


@pytest.mark.parametrize('pkg,path', list(_modules()), ids=lambda v: os.path.relpath(v, ROOT) if '/' in str(v) else v)
def test_no_upward_import(pkg, path):
    for top, line in _imports(path):
        if top in RANK:
            assert RANK[top] <= RANK[pkg], f'{os.path.relpath(path, ROOT)}:{line} imports {top}, a higher layer'
        if pkg != 'fwt_ros':
            assert top not in ROS_PACKAGES, (f'{os.path.relpath(path, ROOT)}:{line} imports {top}: only the '
                                             f'nodes (fwt_ros) may use ROS')
