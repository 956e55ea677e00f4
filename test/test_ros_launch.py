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


#: import name -> how package.xml names it, where it is not python3-<name> or the ROS package itself
ROSDEP = {'yaml': 'python3-yaml', 'jinja2': 'python3-jinja2', 'rosbags': 'rosbags==', 'control': 'control==',
          'rainflow': 'rainflow==', 'distributed': 'distributed==', 'dask': 'dask', 'weio': 'weio==',
          'foxglove': 'foxglove-sdk==', 'orjson': 'orjson==', 'pymoo': 'pymoo==', 'moorpy': 'moorpy==',
          'gymnasium': 'gymnasium==', 'capytaine': 'capytaine=='}


def test_package_xml_declares_every_run_time_dependency():
    """Issue 20.3: every third-party module that fwt's code imports (anywhere in fwt_*, also inside functions)
    is declared in package.xml: an exec_depend (the ROS package, or the rosdep key python3-<name>) or, for a
    pip-only package, named with its pinned version in the comment; the DISCON library (rosco) too."""
    import sys
    xml = open(os.path.join(ROOT, 'package.xml'), encoding='utf-8').read()
    deps = set(re.findall(r'<exec_depend>([\w-]+)</exec_depend>', xml))
    own = {d for d in os.listdir(ROOT) if d.startswith('fwt_')}
    mods = set()
    for pkg in own:
        for f in os.listdir(os.path.join(ROOT, pkg)):
            if f.endswith('.py'):
                tree = ast.parse(open(os.path.join(ROOT, pkg, f), encoding='utf-8').read())
                for n in ast.walk(tree):
                    if isinstance(n, ast.Import):
                        mods |= {a.name.split('.')[0] for a in n.names}
                    elif isinstance(n, ast.ImportFrom) and n.level == 0 and n.module:
                        mods.add(n.module.split('.')[0])
    third = sorted(m for m in mods - own if m not in sys.stdlib_module_names and m != '__future__')
    assert {'numba', 'matplotlib', 'rclpy', 'rosbags'} <= set(third), third
    missing = [m for m in third if m not in deps and f'python3-{m}' not in deps and ROSDEP.get(m, '\0') not in xml]
    assert not missing, f'package.xml does not declare {missing}'
    assert 'rosco==' in xml
