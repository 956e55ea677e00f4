"""Comparison of the spars under wind and waves (paper Fig. 10)."""
import json
import subprocess
import sys

from fwt_studies.comparison import load_comparison, run_case


def test_waves_raise_the_tower_base_del():
    """Same turbulent wind with and without the Table 3 sea at 16 m/s: the waves add load
    cycles, so the tower-base DEL grows (the wave-frequency moment is several MN m)."""
    cfg = load_comparison('fig10')
    cfg['duration'], cfg['transient'] = 300.0, 30.0
    calm = run_case('spar1', {'wind': 16.0, 'Hs': 0.0, 'Tp': 13.5}, 1, cfg)
    sea = run_case('spar1', {'wind': 16.0, 'Hs': 4.3, 'Tp': 13.5}, 1, cfg)
    assert sea.tower_base_del > 1.2 * calm.tower_base_del
    assert abs(sea.mean_power - 5e6) < 0.05 * 5e6 and abs(calm.mean_power - 5e6) < 0.05 * 5e6


def test_cli_compare_spars_json(tmp_path):
    cfg = tmp_path / 'c.yaml'
    cfg.write_text('spars: [spar1, spar3]\nturbulence_class: B\nsea_states: [{wind: 18.0, Hs: 4.7, '
                   'Tp: 15.1}]\nduration: 120.0\ntransient: 20.0\nseeds: [2]\nwohler_exponent: 4.0\n'
                   'gains: {spar3: {kp: 0.008, Ti: 20.0}}\n')
    r = subprocess.run([sys.executable, '-m', 'fwt_studies.cli', 'compare-spars', '--config', str(cfg),
                        '--plot', str(tmp_path / 'f.png'), '--json'], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert set(out['summary']) == {'spar1', 'spar3'} and (tmp_path / 'f.png').exists()
    assert all(run['tower_base_del'] > 1e6 for run in out['runs'])


def test_bad_comparison_config(tmp_path):
    cfg = tmp_path / 'bad.yaml'
    cfg.write_text('spars: [spar1]\nturbulence_class: Z\nsea_states: [{wind: 16, Hs: 4, Tp: 13}]\n'
                   'duration: 100\ntransient: 10\nseeds: [1]\nwohler_exponent: 4\ngains: {}\n')
    r = subprocess.run([sys.executable, '-m', 'fwt_studies.cli', 'compare-spars', '--config', str(cfg)],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "key 'turbulence_class'" in r.stderr and 'Traceback' not in r.stderr
