"""launch/fwt.launch.py cannot run here (launch and launch_ros are not on PyPI): it compiles, and every
executable and parameter file it names exists (setup.py entry points, config/ros/)."""
import ast
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def test_launch_file_compiles_and_names_what_exists():
    path = os.path.join(ROOT, 'launch', 'fwt.launch.py')
    src = open(path, encoding='utf-8').read()
    tree = ast.parse(src, path)
    compile(tree, path, 'exec')
    names = set(re.findall(r"executable='(\w+)'", src))
    mapping = next(n for n in ast.walk(tree) if isinstance(n, ast.Assign) and
                   getattr(n.targets[0], 'id', '') == 'CONTROLLERS')
    names |= {v.value for v in mapping.value.values if isinstance(v, ast.Constant) and v.value}
    setup = open(os.path.join(ROOT, 'setup.py'), encoding='utf-8').read()
    entry = set(re.findall(r"'(\w+) = fwt_ros\.", setup))
    assert names and names <= entry, names - entry
    for exe in names:
        assert os.path.exists(os.path.join(ROOT, 'config', 'ros', f'{exe}.yaml')), exe
    assert 'launch/' in setup or "tree('launch'" in setup
