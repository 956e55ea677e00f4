"""Loading validates everything: errors name the file, the key and the accepted range."""
import os
import subprocess
import sys

import pytest

from fwt_sim.aero import read_rotor_table
from fwt_sim.platform import load_platform
from fwt_sim.scenario import load_scenario
from fwt_sim.schema import ConfigError, config_path

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def _platform_text(**repl):
    text = open(config_path('platforms', 'spar1.yaml')).read()
    for old, new in repl.items():
        text = text.replace(old, new)
    return text


def test_shipped_files_load(turbine):
    for name in ('spar1', 'spar2', 'spar3', 'oc3_hywind'):
        p = load_platform(name, turbine)
        assert p.mass > 0 and p.volume > 0
    load_scenario('default')


@pytest.mark.parametrize('repl, key, expect', [
    ({'draft: 138.5': 'draft: 400.0'}, 'hull.draft', 'sea bed'),
    ({'draft: 138.5': 'draft: -5.0'}, 'hull.draft', 'expected a number in [1, 3000] m'),
    ({'drag_coefficient: 0.6': 'drag_coefficient: fast'}, 'hydrodynamics.drag_coefficient',
     'not a number'),
    ({'surge_stiffness: 41180.0': 'surge_stiffness: -1.0'}, 'mooring.surge_stiffness',
     '[0, 1e+09] N/m'),
    ({'  strips: 40': '  strips: 40\n  colour: red'}, 'hydrodynamics.colour', 'unknown key'),
    ({'  drag_coefficient: 0.6     # Morison C_D, Table 1\n': ''}, 'hydrodynamics.drag_coefficient',
     'missing'),
])
def test_bad_platform_values_name_file_key_and_range(tmp_path, turbine, repl, key, expect):
    path = _write(tmp_path, 'bad.yaml', _platform_text(**repl))
    with pytest.raises(ConfigError) as err:
        load_platform(path, turbine)
    msg = str(err.value)
    assert path in msg and f"'{key}'" in msg and expect in msg


def test_negative_mass_rejected(tmp_path, turbine):
    text = open(config_path('platforms', 'oc3_hywind.yaml')).read().replace(
        'mass: 7466330.0', 'mass: -7466330.0')
    path = _write(tmp_path, 'neg.yaml', text)
    with pytest.raises(ConfigError, match=r"mass_model.mass'.*out of range.*\[1, 1e\+10\] kg"):
        load_platform(path, turbine)


def test_ragged_rotor_table(tmp_path):
    lines = open(config_path('rotor', 'Cp_Ct_Cq.NREL5MW.txt')).read().splitlines()
    i = next(k for k, line in enumerate(lines) if 'Power coefficient' in line) + 3
    lines[i] = ' '.join(lines[i].split()[:-1])
    path = _write(tmp_path, 'ragged.txt', '\n'.join(lines))
    with pytest.raises(ConfigError, match=r'ragged.txt: line \d+: Power coefficient row has 35 '
                                          r'values, expected 36'):
        read_rotor_table(path)


def test_yaml_syntax_error_names_line(tmp_path, turbine):
    path = _write(tmp_path, 'broken.yaml', 'name: x\nhull: [\n')
    with pytest.raises(ConfigError, match='broken.yaml: not valid YAML'):
        load_platform(path, turbine)


def test_unknown_shipped_name_lists_alternatives(turbine):
    with pytest.raises(ConfigError, match='shipped platforms: oc3_hywind, spar1, spar2, spar3'):
        load_platform('spar9', turbine)


def test_scenario_duration_must_be_whole_steps(tmp_path):
    path = _write(tmp_path, 's.yaml', 'platform: spar1\nwind: {type: constant, speed: 16}\n'
                                      'duration: 10.01\n')
    with pytest.raises(ConfigError, match="key 'duration'.*whole number"):
        load_scenario(path)


def test_cli_user_error_has_no_traceback(tmp_path):
    path = _write(tmp_path, 'bad.yaml', _platform_text(**{'draft: 138.5': 'draft: 9000'}))
    r = subprocess.run([sys.executable, '-m', 'fwt_studies.cli', 'oppoint', '--platform', path,
                        '--wind', '16'], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2
    assert 'Traceback' not in r.stderr
    assert "key 'hull.draft'" in r.stderr and 'bad.yaml' in r.stderr
    r = subprocess.run([sys.executable, '-m', 'fwt_studies.cli', 'oppoint', '--wind', '40'],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and 'expected [3, 25] m/s' in r.stderr and 'Traceback' not in r.stderr


def test_every_shipped_scenario_loads_and_builds():
    """Each file in config/scenarios is a valid scenario whose inputs build."""
    import os
    from fwt_sim.scenario import build_controller, build_waves, build_wind
    folder = config_path('scenarios')
    names = sorted(f[:-5] for f in os.listdir(folder) if f.endswith('.yaml'))
    assert 'default' in names
    for name in names:
        scn = load_scenario(name)
        build_controller(scn)
        build_waves(scn)
        assert build_wind(scn).mean > 0


def test_override_of_another_wind_type_replaces_the_block():
    """`fwt simulate turbulent --wind 14` replaces the turbulent block by a constant one; an
    override of the same type merges key by key."""
    scn = load_scenario('turbulent', {'wind': {'type': 'constant', 'speed': 14.0}})
    assert scn.data['wind']['_raw'] == {'type': 'constant', 'speed': 14.0}
    scn = load_scenario('turbulent', {'wind': {'seed': 9}})
    assert scn.data['wind']['_raw']['seed'] == 9 and scn.data['wind']['_raw']['class'] == 'A'
