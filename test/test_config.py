"""Loading validates everything: errors name the file, the key and the accepted range."""
import os
import subprocess
import sys

import pytest

from fwt_sim.aero import read_rotor_table
from fwt_sim.platform import load_platform
from fwt_compose.scenario import load_scenario
from fwt_config.schema import ConfigError, config_path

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
    ({'K11: 41180.0': 'K11: -1.0'}, 'mooring.stiffness.K11', '[0, 1e+13] N/m'),
    ({'K11: 41180.0': 'K51: 1.0'}, 'mooring.stiffness.K51', 'unknown entry; expected Kij with 1 <= i <= j <= 6'),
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
    with pytest.raises(ConfigError, match='shipped platforms: oc3_hywind, oc3_hywind_catenary, spar1, spar2, spar3'):
        load_platform('spar9', turbine)


def test_scenario_duration_must_be_whole_steps(tmp_path):
    path = _write(tmp_path, 's.yaml', 'platform: spar1\nwind: {type: constant, speed: 16}\n'
                                      'duration: 10.01\n')
    with pytest.raises(ConfigError, match="key 'duration'.*whole number"):
        load_scenario(path)


def test_cli_user_error_has_no_traceback(tmp_path):
    path = _write(tmp_path, 'bad.yaml', _platform_text(**{'draft: 138.5': 'draft: 9000'}))
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'oppoint', '--platform', path,
                        '--wind', '16'], capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2
    assert 'Traceback' not in r.stderr
    assert "key 'hull.draft'" in r.stderr and 'bad.yaml' in r.stderr
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'oppoint', '--wind', '40'],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 2 and 'expected [3, 25] m/s' in r.stderr and 'Traceback' not in r.stderr


def test_every_shipped_scenario_loads_and_builds():
    """Each file in config/scenarios is a valid scenario whose inputs build."""
    import os
    from fwt_compose.scenario import build_controller, build_waves, build_wind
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


# --- model variants (issue 8 §1: one added-mass model for all spars) -------------------------------

def test_spars_share_one_added_mass_model(turbine):
    """By default all three spars use strip theory (C_M = 1) about MSL, the design space's model."""
    from fwt_sim.hydrostatics import cylinder_added_inertia
    for name in ('spar1', 'spar2', 'spar3'):
        p = load_platform(name, turbine)
        assert p.added_mass_model == 'strip_theory', name
        # strip theory of a straight cylinder about MSL: A55 = rho*pi*R^2*C_M*draft^3/3 (exact per strip;
        # the strips integrate z^2 exactly, so 1e-9 relative is floating-point round-off only)
        R = p.sections[0][2] / 2
        a55 = cylinder_added_inertia(R, p.draft, 0.0, 1.0, turbine.env['water_density'])
        assert abs(p.added_mass[2] - a55) <= 1e-9 * a55, name


def test_table1_variant_applies_to_every_spar(turbine):
    """variant table1: A11 = 7.1e6 kg, A55 = 2.1e10 kg m^2, A15 = 0 about each platform's CM, moved to
    MSL by the rigid-body transformation (exact: 1e-12 relative)."""
    for name in ('spar1', 'spar2', 'spar3'):
        p = load_platform(name, turbine, 'table1')
        assert p.added_mass_model == 'table1'
        a11, a15, a55 = p.added_mass
        d = p.cm_z
        assert a11 == 7.1e6
        assert abs(a15 - d * 7.1e6) <= 1e-12 * abs(d * 7.1e6)
        assert abs(a55 - (2.1e10 + d * d * 7.1e6)) <= 1e-12 * a55


def test_scenario_variant_block(tmp_path):
    from fwt_compose.scenario import build_model_for
    path = tmp_path / 's.yaml'
    path.write_text('platform: spar2\nwind: {type: constant, speed: 16.0}\nduration: 1.0\n'
                    'variant: {added_mass: table1}\n')
    m = build_model_for(load_scenario(str(path)))
    assert m.variant == {'model': '4dof', 'added_mass': 'table1'}
    path.write_text('platform: spar2\nwind: {type: constant, speed: 16.0}\nduration: 1.0\n'
                    'variant: {added_mass: table7}\n')
    with pytest.raises(ConfigError, match=r"key 'variant.added_mass': 'table7' is not accepted; expected one of "
                                          r"'platform', 'strip_theory', 'table1'"):
        load_scenario(str(path))


def test_a_mix_of_variants_is_refused():
    from fwt_sim.variant import require_one_variant
    same = {'model': '4dof', 'added_mass': 'strip_theory'}
    assert require_one_variant({'spar1': same, 'spar2': dict(same)}, 'x') == same
    with pytest.raises(ConfigError, match=r"added_mass: spar1 has 'table1', spar2 has 'strip_theory'"):
        require_one_variant({'spar1': {**same, 'added_mass': 'table1'}, 'spar2': same}, 'fwt compare-spars')


# --- bad input (issue 11): duplicate keys, numbers in messages, winds without a steady state ---------

def test_duplicate_yaml_key_is_refused(tmp_path):
    p = tmp_path / 'dup.yaml'
    p.write_text('platform: spar1\nwind: {type: constant, speed: 16.0}\nduration: 1.0\nplatform: spar2\n')
    with pytest.raises(ConfigError, match=r"dup.yaml: not valid YAML \(line 4, column 1\): key 'platform' "
                                          r"appears twice in one mapping \(first on line 1\)"):
        load_scenario(str(p))


def test_numbers_print_as_numbers():
    import numpy as np
    from fwt_config.schema import Field, check_value
    with pytest.raises(ConfigError) as e:
        check_value('f.yaml', 'wind.speed', np.float64(150.2), Field('float', 0.0, 70.0, 'm/s'))
    assert str(e.value) == "f.yaml: key 'wind.speed': 150.2 is out of range; expected a number in [0, 70] m/s"


@pytest.mark.parametrize('wind', ['{type: constant, speed: 0.3}', '{type: step, speed: 0.2, step: 5, time: 1}',
                                  '{type: constant, speed: 45.0}'])
def test_wind_without_steady_state_is_a_config_error(tmp_path, wind):
    """0-0.5 m/s (and winds where the rotor overspeeds at 45 deg) have no steady initial state: a
    one-line ConfigError naming the scenario key, not a bare ValueError."""
    from fwt_compose.simulate import run
    p = tmp_path / 'w.yaml'
    p.write_text(f'platform: spar1\nwind: {wind}\nduration: 1.0\n')
    with pytest.raises(ConfigError, match=r"w.yaml: key 'wind': no steady initial state at"):
        run(load_scenario(str(p)))


def test_turbsim_wind_out_of_range(tmp_path):
    """A TurbSim field whose rotor average exceeds 70 m/s is refused when the scenario's wind is built
    (the environment node's per-sample check used to be the only one)."""
    import numpy as np
    from fwt_env import turbsim as TS
    from fwt_compose.scenario import build_wind
    u = np.full((20, 5, 5), 150.0)
    z = np.zeros_like(u)
    TS.write_bts(str(tmp_path / 'w.bts'), u, z, z, 40.0, 40.0, 0.5, 10.0, 90.0, 150.0)
    p = tmp_path / 's.yaml'
    p.write_text('platform: spar1\nwind: {type: turbsim, file: w.bts}\nduration: 1.0\n')
    with pytest.raises(ConfigError, match=r'w.bts: the rotor-averaged wind spans 150 .. 150 m/s; expected '
                                          r'values in \[0, 70\] m/s'):
        build_wind(load_scenario(str(p)))


@pytest.mark.parametrize('block,old,new,needle', [
    ('Power coefficient', None, '-1e30', r'Power coefficient value -1e\+30 at index \[0, 3\]'),
    ('Thrust coefficient', None, '1e30', r'Thrust coefficient value 1e\+30 at index \[0, 3\]'),
])
def test_rotor_table_out_of_physical_bounds(tmp_path, block, old, new, needle):
    """A corrupted entry (1e30) in a rotor table is refused with its block and index, not simulated."""
    src = open(config_path('rotor', 'Cp_Ct_Cq.NREL5MW.txt')).read().splitlines()
    i = next(n for n, line in enumerate(src) if block.lower() in line.lower())
    j = next(n for n in range(i + 1, len(src)) if src[n].strip())
    row = src[j].split()
    row[3] = new
    src[j] = '   '.join(row)
    p = tmp_path / 'table.txt'
    p.write_text('\n'.join(src) + '\n')
    with pytest.raises(ConfigError, match=needle):
        read_rotor_table(str(p))


def test_controller_override_errors_name_the_scenario(tmp_path):
    """A bad gain in a scenario's controller block blames the scenario's key, not the controller file it
    overrides; a bad controller file (dt: 0) is refused even when the scenario overrides dt."""
    from fwt_compose.scenario import build_controller
    p = tmp_path / 's.yaml'
    p.write_text('platform: spar1\nwind: {type: constant, speed: 16.0}\nduration: 1.0\n'
                 'controller: {gains: {kp: 50.0, Ti: 7.0}}\n')
    with pytest.raises(ConfigError, match=r"s.yaml: key 'controller.gains.kp': 50 is out of range"):
        build_controller(load_scenario(str(p)))
    ctl = open(config_path('controller', 'nrel5mw_oc3.yaml')).read().replace('dt: 0.05 ', 'dt: 0.0  ')
    (tmp_path / 'c.yaml').write_text(ctl)
    p.write_text('platform: spar1\nwind: {type: constant, speed: 16.0}\nduration: 1.0\n'
                 'controller: {file: c.yaml, dt: 0.05}\n')
    with pytest.raises(ConfigError, match=r"c.yaml: key 'dt': 0 is out of range"):
        build_controller(load_scenario(str(p)))


@pytest.mark.parametrize('body,needle', [
    # a turbulence record shorter than the run repeated itself silently
    ("wind: {type: turbulent, mean: 16, seed: 1, duration: 2, dt: 0.05}\nduration: 60\n",
     r"key 'wind.duration': the turbulence record of 2 s is shorter than the 60 s run"),
    # a rotor reaching below the sea surface (rotor-averaging geometry of the turbulent wind)
    ("wind: {type: turbulent, mean: 16, seed: 1, hub_height: 10, rotor_radius: 63}\nduration: 60\n",
     r"key 'wind.rotor_radius': 63 m reaches below the sea surface"),
    # a sea steeper than the breaking limit: Hs 20 m at Tp 3 s
    ("wind: {type: constant, speed: 16}\nwaves: {type: jonswap, Hs: 20, Tp: 3, seed: 1}\nduration: 60\n",
     r"key 'waves.Hs': 20 m with Tp = 3 s is a steepness 2 pi Hs/\(g Tp\^2\) = 1.4"),
    # a name with a path separator wrote outside the output folder
    ("name: ../esc\nwind: {type: constant, speed: 16}\nduration: 60\n", r"key 'name': '../esc' is not a plain name"),
])
def test_cross_key_nonsense_is_refused(tmp_path, body, needle):
    """Values each in range but impossible together (found by a black-box fuzzer: all ran, exit 0)."""
    from fwt_compose.scenario import build_waves, build_wind, load_scenario
    f = tmp_path / 's.yaml'
    f.write_text('platform: spar1\n' + body)
    with pytest.raises(ConfigError, match=needle):
        scn = load_scenario(str(f))
        build_wind(scn)
        build_waves(scn)


@pytest.mark.parametrize('grid,needle', [
    ({'grid': {'Ti_min': 100.0, 'Ti_max': 100.0, 'n_Ti': 2}}, r"key 'grid.n_Ti': 2 values between equal bounds"),
    ({'grid': {'kp_min_fraction': 0.5, 'kp_max_fraction': 0.5, 'n_kp': 3}}, r"key 'grid.n_kp': 3 values"),
    ({'cost': {'k_phi': 0.0, 'k_xt': 0.0}}, r"key 'cost': k_phi = k_xt = 0 makes the cost J = 0"),
])
def test_degenerate_sweeps_are_refused(grid, needle):
    """Identical grid points (the sweep could not tell them apart: it never finished nor wrote its results)
    and a cost that is zero for every gain pair (arbitrary 'optimal' gains)."""
    from fwt_studies.sweep_config import load_config
    with pytest.raises(ConfigError, match=needle):
        load_config('optimize', grid)


def test_input_files_must_be_regular_and_bounded(tmp_path):
    """A wind CSV of /dev/zero was read until the kernel killed the process (24 GB); a directory or a device is
    refused before reading."""
    from fwt_compose.scenario import build_wind, load_scenario
    for path, needle in (('/dev/zero', 'not a regular file'), (str(tmp_path), 'is a directory')):
        f = tmp_path / 's.yaml'
        f.write_text(f"platform: spar1\nwind: {{type: csv, file: '{path}'}}\nduration: 60\n")
        with pytest.raises(ConfigError, match=needle):
            build_wind(load_scenario(str(f)))


def test_libyaml_parses_as_pyyaml():
    """parse_yaml reads with libyaml's parser when PyYAML has it (fwt_config.schema._FastUniqueKeyLoader, ten
    times faster) and reports errors with PyYAML's own parser: every shipped YAML file gives the same data
    through both, and the errors are PyYAML's (the duplicate-key and syntax tests above check their text)."""
    import glob

    import yaml

    from fwt_config import schema
    assert schema._FastUniqueKeyLoader.__mro__[1] is getattr(yaml, 'CSafeLoader', yaml.SafeLoader)
    files = glob.glob(os.path.join(ROOT, 'config', '**', '*.yaml'), recursive=True)
    files += glob.glob(os.path.join(ROOT, 'examples', '**', '*.yaml'), recursive=True)
    assert len(files) > 15
    for f in files:
        text = open(f, encoding='utf-8').read()
        assert schema.parse_yaml(text, f) == yaml.load(text, Loader=schema._UniqueKeyLoader), f  # noqa: S506
