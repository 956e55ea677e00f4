"""ament_python package `fwt` (also installable with pip)."""
import glob
import os

from setuptools import find_packages, setup

PACKAGE = 'fwt'


def tree(src: str, dst_root: str):
    """data_files entries mirroring the directory ``src`` under ``share/fwt/dst_root``."""
    out = {}
    for path in glob.glob(os.path.join(src, '**', '*'), recursive=True):
        if os.path.isfile(path):
            rel_dir = os.path.relpath(os.path.dirname(path), src)
            dst = os.path.normpath(os.path.join('share', PACKAGE, dst_root, rel_dir))
            out.setdefault(dst, []).append(path)
    return sorted(out.items())


setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=['fwt_config', 'fwt_config.*', 'fwt_sim', 'fwt_sim.*',
                                    'fwt_controller', 'fwt_controller.*', 'fwt_env', 'fwt_env.*',
                                    'fwt_compose', 'fwt_compose.*', 'fwt_ros', 'fwt_ros.*',
                                    'fwt_learn', 'fwt_learn.*', 'fwt_studies', 'fwt_studies.*', 'fwt_cli',
                                    'fwt_cli.*']),
    # the templates of the paper report (fwt_studies/paper_report.py), installed beside the module
    package_data={'fwt_studies': ['templates/*.j2']},
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + PACKAGE]),
        ('share/' + PACKAGE, ['package.xml']),
        *tree('config', 'config'),
        *tree('launch', 'launch'),
    ],
    install_requires=['numpy', 'scipy', 'pyyaml', 'numba', 'matplotlib', 'jinja2'],
    zip_safe=True,
    maintainer='fwt developers',
    maintainer_email='fwt@example.org',
    description='Floating wind turbine simulator (Sandner et al. OMAE 2014) with ROS 2 nodes',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'fwt = fwt_cli.__main__:run',    # fwt_cli.main.main, start-up's garbage collector paused, fast exit
            # ROS 2 nodes (thin adapters, fwt_ros/): `ros2 run fwt <name>`
            'environment = fwt_ros.environment_node:main',
            'plant = fwt_ros.plant_node:main',
            'controller = fwt_ros.controller_node:main',
            'controller_nacelle_feedback = fwt_ros.controller_node:main_nacelle_feedback',
            'controller_discon = fwt_ros.discon_node:main',
            'recorder = fwt_ros.recorder_node:main',
            'player = fwt_ros.player_node:main',
        ],
        # fwt/FloatingTurbine-v0 (fwt_learn): the group Gymnasium's plugin loader read before 1.0 (the entry
        # point's name is the namespace); Gymnasium 1.x registers it on `import fwt_learn` (docs/learning.md)
        'gymnasium.envs': ['fwt = fwt_learn:register_envs'],
    },
)
