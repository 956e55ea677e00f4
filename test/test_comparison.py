"""Comparison of the spars under wind and waves (paper Fig. 10): each spar with its own gains from the
results file of `fwt optimize`, both DELs, the run log that resumes, the variant checks."""
import json
import os
import subprocess
import sys

import pytest

from fwt_studies.comparison import load_comparison, run_case

STUDY = ('spars: [spar1, spar3]\nturbulence_class: B\nsea_states: [{wind: 18.0, Hs: 4.7, Tp: 15.1}]\n'
         'duration: 120.0\ntransient: 20.0\nseeds: [2]\nwohler_exponent: 4.0\n')


def _cli(*args, cwd=None):
    return subprocess.run([sys.executable, '-m', 'fwt_cli.main', *args], capture_output=True, text=True,
                          cwd=cwd)


def test_waves_raise_the_tower_base_del():
    """Same turbulent wind with and without the Table 3 sea at 16 m/s: the waves add load
    cycles, so the tower-base DEL grows (the wave-frequency moment is several MN m)."""
    cfg = load_comparison('fig10')
    cfg['duration'], cfg['transient'] = 300.0, 30.0
    calm = run_case('spar1', {'wind': 16.0, 'Hs': 0.0, 'Tp': 13.5}, 1, cfg)
    sea = run_case('spar1', {'wind': 16.0, 'Hs': 4.3, 'Tp': 13.5}, 1, cfg)
    assert sea['tower_base_del'] > 1.2 * calm['tower_base_del']
    assert abs(sea['mean_power'] - 5e6) < 0.05 * 5e6 and abs(calm['mean_power'] - 5e6) < 0.05 * 5e6
    # the unnormalized sum is the 1 Hz DEL times N_eq^(1/m), N_eq = 1 Hz x the analysed 270 s
    assert sea['n_eq'] == pytest.approx(270.0, abs=0.051)           # samples at 20 Hz: 269.95 s
    assert sea['tower_base_del_unnormalized'] == pytest.approx(sea['tower_base_del'] * sea['n_eq'] ** 0.25,
                                                               rel=1e-12)


def test_cli_given_and_reference_gains_json_and_resume(tmp_path):
    cfg = tmp_path / 'c.yaml'
    cfg.write_text(STUDY + 'gains: {source: reference, given: {spar3: {kp: 0.008, Ti: 20.0}}}\n')
    log = tmp_path / 'runs.jsonl'
    r = _cli('compare-spars', '--config', str(cfg), '--out', str(log), '--plot', str(tmp_path / 'f.png'),
             '--json')
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    s = out['summary']['4dof']
    assert set(s) == {'spar1', 'spar3'} and (tmp_path / 'f.png').exists()
    assert (s['spar3']['kp'], s['spar3']['Ti']) == (0.008, 20.0)              # the given gains
    assert (s['spar1']['kp'], s['spar1']['Ti']) == pytest.approx((0.006275604, 7.0), rel=1e-9)  # OC3
    assert all(run['tower_base_del'] > 1e6 for run in out['runs'])
    assert out['computed'] == 2 and out['reused'] == 0
    # a rerun reuses every run from the log, bit for bit
    r2 = _cli('compare-spars', '--config', str(cfg), '--out', str(log), '--no-plot', '--json')
    out2 = json.loads(r2.stdout)
    assert out2['computed'] == 0 and out2['reused'] == 2 and out2['summary'] == out['summary']
    # other settings on the same log are refused, naming them
    r3 = _cli('compare-spars', '--config', str(cfg), '--out', str(log), '--duration', '100', '--no-plot')
    assert r3.returncode == 2 and 'other settings (duration' in r3.stderr and 'Traceback' not in r3.stderr


def test_optimal_gains_by_default_and_variant_check(tmp_path):
    """Without a gains source the study reads the optimize results file; a file of another added-mass
    variant is refused; a missing file names `fwt optimize`."""
    cfg = tmp_path / 'c.yaml'
    cfg.write_text(STUDY.replace('spar1, spar3', 'spar1').replace('120.0', '60.0'))
    r = _cli('compare-spars', '--config', str(cfg), '--no-plot', cwd=str(tmp_path))
    assert r.returncode == 2 and 'no optimal-gains results file' in r.stderr and '`fwt optimize`' in r.stderr
    r = _cli('optimize', '--spars', 'spar1', '--grid', '1x1', '--seeds', '1', '--duration', '20',
             '--transient', '5', '--workers', '1', '--quiet', '--no-plot', cwd=str(tmp_path))
    assert r.returncode == 0, r.stderr
    with open(tmp_path / 'out' / 'optimal_gains.json') as fh:
        doc = json.load(fh)
    want = doc['optimal']['spar1'][doc['use']]
    r = _cli('compare-spars', '--config', str(cfg), '--no-plot', '--json', cwd=str(tmp_path))
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert (out['runs'][0]['kp'], out['runs'][0]['Ti']) == (want['kp'], want['Ti'])
    assert os.path.exists(tmp_path / 'out' / 'compare_spars.jsonl')
    r = _cli('compare-spars', '--config', str(cfg), '--no-plot', '--added-mass', 'table1', cwd=str(tmp_path))
    assert r.returncode == 2 and "variant.added_mass: the file has 'strip_theory'" in r.stderr


def test_bad_comparison_config(tmp_path):
    cfg = tmp_path / 'bad.yaml'
    cfg.write_text('spars: [spar1]\nturbulence_class: Z\nsea_states: [{wind: 16, Hs: 4, Tp: 13}]\n'
                   'duration: 100\ntransient: 10\nseeds: [1]\nwohler_exponent: 4\n')
    r = _cli('compare-spars', '--config', str(cfg))
    assert r.returncode == 2 and "key 'turbulence_class'" in r.stderr and 'Traceback' not in r.stderr
    # a model fwt does not have is refused with the accepted ones
    cfg.write_text(STUDY + 'models: [4dof, 12dof]\n')
    r = _cli('compare-spars', '--config', str(cfg))
    assert r.returncode == 2 and "key 'models'" in r.stderr and '9dof' in r.stderr


def test_9dof_beside_4dof_in_one_study(tmp_path):
    """`models: [9dof, 4dof]` runs both on the same cases and gains (Fig. 10 side by side); the 9-DOF runs
    carry the side-side tower-base DEL, the 4-DOF runs, which have no such channel, do not.  With waves
    along the wind the planar response dominates: the fore-aft DELs of the two models agree within 10 %
    (the 9-DOF model adds heave, the keel's vertical Froude-Krylov force, roll and the side-side tower)."""
    cfg = tmp_path / 'c.yaml'
    cfg.write_text(STUDY.replace('spar1, spar3', 'spar1').replace('120.0', '80.0')
                   + 'models: [9dof, 4dof]\ndel_channels: [tower_base_moment, tower_base_moment_ss]\n'
                   'gains: {source: reference}\n')
    r = _cli('compare-spars', '--config', str(cfg), '--out', str(tmp_path / 'r.jsonl'), '--plot',
             str(tmp_path / 'f.png'), '--json')
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    s9, s4 = out['summary']['9dof']['spar1'], out['summary']['4dof']['spar1']
    assert 'tower_base_del_ss' in s9 and s9['tower_base_del_ss'] > 1e5 and 'tower_base_del_ss' not in s4
    assert abs(s9['tower_base_del'] / s4['tower_base_del'] - 1.0) < 0.1
    assert (tmp_path / 'f.png').stat().st_size > 10_000


def test_run_log_records_integration_and_code_and_refuses_others(tmp_path):
    """The run log's first line holds the step sizes (controller dt, RK4 substeps) and the hash of the code that
    computes a record: a log written with another step or another code version is refused on resume, naming
    what differs (a resume never mixes records of two integrations or code versions). No simulation runs."""
    from fwt_config.schema import ConfigError
    from fwt_studies.comparison import RunLog, load_comparison, settings_signature
    from fwt_studies.provenance import records_code_hash
    cfg = load_comparison('fig10')
    sig = settings_signature(cfg)
    assert sig['integration'] == {'dt': 0.05, 'substeps': 2}       # the shipped scenario defaults
    assert sig['code_sha256'] == records_code_hash(('fwt_studies/comparison.py', 'fwt_studies/fatigue.py'))
    for key, other in (('integration', {'dt': 0.05, 'substeps': 1}), ('code_sha256', '0' * 64)):
        path = str(tmp_path / f'{key}.jsonl')
        RunLog(path, {**sig, key: other}).close()
        with pytest.raises(ConfigError, match=f'other settings \\({key}\\)'):
            RunLog(path, sig)
