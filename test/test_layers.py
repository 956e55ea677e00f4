"""The layering of fwt's packages (layers.txt at the repository root, docs/architecture.md): a module imports
only from its own package or from a lower layer; the plant (fwt_sim), the inputs (fwt_env) and the
controllers (fwt_controller) stand side by side and import none of each other; only the nodes (fwt_ros) import
ROS.  Checked on the source text (AST), every import, top-level or inside a function, absolute or relative."""
import ast
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROS_PACKAGES = ('rclpy', 'rosgraph_msgs', 'sensor_msgs', 'std_msgs', 'geometry_msgs', 'builtin_interfaces',
                'rcl_interfaces', 'diagnostic_msgs', 'visualization_msgs', 'tf2_msgs', 'rosidl_runtime_py')
ROS_LAYER = 'fwt_ros'


def read_layers(path=os.path.join(ROOT, 'layers.txt')):
    """{package: rank} from layers.txt, 0 for the bottom line; every line 'name: pkg pkg ...'."""
    lines = [ln.split('#', 1)[0].strip() for ln in open(path, encoding='utf-8')]
    rows = [ln.split(':', 1)[1].split() for ln in lines if ln]
    rank = {}
    for r, pkgs in enumerate(reversed(rows)):
        for pkg in pkgs:
            assert pkg not in rank, f'layers.txt: {pkg} stands on two lines'
            rank[pkg] = r
    return rank


RANK = read_layers()


def _modules():
    for pkg in sorted(RANK):
        for dirpath, _dirs, names in os.walk(os.path.join(ROOT, pkg)):
            for name in sorted(names):
                if name.endswith('.py'):
                    yield pkg, os.path.join(dirpath, name)


def _imports(path, pkg):
    """(top-level package, line) of every import in the file; relative imports resolve to ``pkg``."""
    tree = ast.parse(open(path, encoding='utf-8').read(), path)
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield a.name.split('.')[0], node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                yield pkg, node.lineno
            elif node.module:
                yield node.module.split('.')[0], node.lineno


def test_every_package_has_a_layer():
    """Every fwt package of the repository (a folder with an __init__.py named fwt_*) stands in layers.txt."""
    found = {n for n in os.listdir(ROOT) if n.startswith('fwt_') and os.path.isfile(os.path.join(ROOT, n, '__init__.py'))}
    assert found == set(RANK), f'layers.txt and the packages differ: {sorted(found ^ set(RANK))}'


def test_core_packages_side_by_side():
    assert RANK['fwt_sim'] == RANK['fwt_env'] == RANK['fwt_controller']
    assert RANK['fwt_config'] < RANK['fwt_sim'] < RANK['fwt_compose'] < RANK['fwt_ros'] < RANK['fwt_studies'] \
        < RANK['fwt_cli']


@pytest.mark.parametrize('pkg,path', list(_modules()), ids=lambda v: os.path.relpath(v, ROOT) if '/' in str(v) else v)
def test_imports_point_down(pkg, path):
    where = os.path.relpath(path, ROOT)
    for top, line in _imports(path, pkg):
        if top in RANK and top != pkg:
            assert RANK[top] < RANK[pkg], (f'{where}:{line} imports {top}, which is '
                                           f'{"beside" if RANK[top] == RANK[pkg] else "above"} {pkg} (layers.txt)')
        if pkg != ROS_LAYER:
            assert top not in ROS_PACKAGES, f'{where}:{line} imports {top}: only the nodes ({ROS_LAYER}) may use ROS'


def test_the_check_sees_lazy_and_sideways_imports(tmp_path):
    """The checker itself: an import inside a function, and one between two packages of the same layer, are found."""
    f = tmp_path / 'm.py'
    f.write_text('def f():\n    from fwt_env.waves import depth_factors\n    import fwt_controller.baseline\n')
    found = [top for top, _ in _imports(str(f), 'fwt_sim')]
    assert found == ['fwt_env', 'fwt_controller']
    assert all(RANK[t] == RANK['fwt_sim'] for t in found)
