"""Nonlinear gain optimization (issue 5): cost function, grid, resumable sweep, local pool and Dask
equal bit for bit, EOG overshoot, CLI.  Tiny sweeps (30 s runs) keep the whole file well under a
minute."""
import json
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from fwt_studies import gust
from fwt_studies import optimum, sweep_config, sweep_cost, sweep_file, sweep_grid, sweep_plots, sweep_run
from fwt_sim.model import CHANNEL_INDEX, CHANNELS
from fwt_config.schema import ConfigError
from fwt_compose.simulate import Result

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

TINY = {'spars': ['spar1'], 'seeds': 2, 'duration': 30.0, 'transient': 5.0, 'optimum': 'grid',
        'grid': {'n_kp': 2, 'n_Ti': 2, 'boundary_points': []}}


@pytest.fixture(scope='module')
def tiny_cfg():
    return sweep_config.load_config('optimize', TINY)


@pytest.fixture(scope='module')
def serial_rows(tiny_cfg, tmp_path_factory):
    path = str(tmp_path_factory.mktemp('serial') / 'sweep.csv')
    res = sweep_run.sweep(tiny_cfg, path, workers=1)
    assert res.computed == res.total == 10       # (2 x 2 grid + OC3 gains) x 2 seeds
    return sorted(res.rows, key=sweep_file.task_key)


def _sorted(rows):
    return sorted(rows, key=sweep_file.task_key)


def test_cost_by_hand():
    n = 201
    t = np.arange(n) * 0.5                        # 0 .. 100 s
    data = np.zeros((n, len(CHANNELS)))
    data[:, CHANNEL_INDEX['time']] = t
    w = 1.2671 + 0.01 * np.sin(0.3 * t) + 0.002 * (t > 50)
    w[:20] = 5.0                                  # a wild transient (t < 10 s) that must be discarded
    xt = 0.4 + 0.05 * np.cos(0.7 * t)
    data[:, CHANNEL_INDEX['rotor_speed']] = w
    data[:, CHANNEL_INDEX['tower_top']] = xt
    data[:, CHANNEL_INDEX['tower_base_moment']] = 1e6 * (t % 3)
    data[:, CHANNEL_INDEX['gen_power']] = 5e6 + 1e3 * t
    res = Result(data=data)
    rated = 1.2671
    st = sweep_cost.run_stats(res, transient=10.0, rated=rated, k_phi=10.0, k_xt=1.0)
    sel = t >= 10.0
    ws, xs = w[sel], xt[sel]
    m = len(ws)
    var = lambda x: sum((xi - sum(x) / m) ** 2 for xi in x) / m     # noqa: E731  population variance
    J = var([10 * v for v in ws]) + var(list(xs))
    assert st['J'] == pytest.approx(J, rel=1e-12)
    assert st['sigma_rotor_speed'] == pytest.approx(math.sqrt(var(list(ws))), rel=1e-12)
    assert st['sigma_tower_top'] == pytest.approx(math.sqrt(var(list(xs))), rel=1e-12)
    assert st['sigma_tower_base_moment'] == pytest.approx(np.std(1e6 * (t[sel] % 3)), rel=1e-12)
    assert st['overshoot'] == pytest.approx(max(ws) / rated - 1.0, rel=1e-12)
    assert 0.0 < st['overshoot'] < 0.02            # the 5 rad/s transient is not in it
    assert st['mean_power'] == pytest.approx(np.mean(5e6 + 1e3 * t[sel]), rel=1e-12)
    assert st['status'] == 'ok'
    # eq. 15 weights
    assert sweep_cost.cost(ws, xs, 1.0, 0.0) == pytest.approx(var(list(ws)), rel=1e-12)
    # a run that left its physical range is infinitely bad
    res.stopped_early = 'the system left its physical range after t = 80.000 s (rotor speed 50 rpm)'
    st2 = sweep_cost.run_stats(res, 10.0, rated)
    assert st2['J'] == math.inf and st2['status'].startswith('stopped:') and ',' not in st2['status']


def test_grid_covers_linear_boundary_plus_margin():
    cfg = sweep_config.load_config('optimize')
    assert cfg['spars'] == ['spar1', 'spar2', 'spar3']
    for spar in cfg['spars']:
        g = sweep_grid.build_grid(cfg, spar)
        assert len(g.kp) == 10 and len(g.Ti) == 10
        kmax = max(k for _, k in g.boundary)
        assert g.kp_boundary_max == kmax
        assert max(g.kp) >= 1.3 * kmax * (1 - 1e-3)               # margin beyond the boundary
        for sched in ('paper', 'discon'):
            b = sweep_grid.boundary_curve(cfg, spar, g.Ti, sched)
            ks = [k for _, k in b]
            assert all(math.isfinite(k) for k in ks)
            assert min(g.kp) < min(ks) and max(g.kp) > 1.25 * max(ks)   # stable and unstable side
            assert len(g.boundary_points[sched]) == len(g.Ti)
        # the Ti axis spans the paper's Fig. 8 range
        assert min(g.Ti) <= 5.0 and max(g.Ti) >= 100.0
        tasks = sweep_grid.make_tasks(cfg, {spar: g for spar in cfg['spars']})
        keys = {sweep_file.task_key(t) for t in tasks}
        assert len(keys) == len(tasks)                             # no duplicate runs
        per = len(tasks) // (3 * cfg['seeds'])
        assert per == 100 + 2 * 10 + 1                             # grid + 2 boundaries + OC3


def test_resume_after_torn_line(tiny_cfg, serial_rows, tmp_path):
    path = str(tmp_path / 'sweep.csv')
    r1 = sweep_run.sweep(tiny_cfg, path, workers=1, limit=4)
    assert r1.computed == 4 and len(r1.rows) == 4
    # a kill in the middle of a write: the last line is cut half-way
    with open(path, 'rb') as fh:
        data = fh.read()
    with open(path, 'wb') as fh:
        fh.write(data[:-25])
    assert len(sweep_file.read_rows(path)) == 3
    r2 = sweep_run.sweep(tiny_cfg, path, workers=1)
    assert r2.skipped == 3 and r2.computed == 7
    with open(path) as fh:
        lines = fh.read().splitlines()
    assert len(lines) == 2 + 10                                    # settings, header, one row per run
    assert _sorted(r2.rows) == serial_rows
    # a third run computes nothing
    r3 = sweep_run.sweep(tiny_cfg, path, workers=1)
    assert r3.computed == 0 and _sorted(r3.rows) == serial_rows
    # other settings on the same file are refused
    other = sweep_config.load_config('optimize', {**TINY, 'duration': 40.0})
    with pytest.raises(ConfigError, match='other settings'):
        sweep_run.sweep(other, path, workers=1)
    # a file that is not a sweep file is left alone
    foreign = tmp_path / 'foreign.csv'
    foreign.write_text('a,b\n1,2')
    with pytest.raises(ConfigError, match='not an fwt optimize sweep file'):
        sweep_run.sweep(tiny_cfg, str(foreign), workers=1)
    assert foreign.read_text() == 'a,b\n1,2'


def test_resume_after_sigkill(tiny_cfg, serial_rows, tmp_path):
    """Kill a real `fwt optimize` process with SIGKILL mid-sweep, then resume it."""
    path = str(tmp_path / 'killed.csv')
    cfg_path = str(tmp_path / 'tiny.yaml')
    import yaml
    with open(sweep_config.load_config('optimize')['_source']) as fh:
        raw = yaml.safe_load(fh)
    raw.update({k: v for k, v in TINY.items() if k != 'grid'})
    raw['grid'].update(TINY['grid'])
    with open(cfg_path, 'w') as fh:
        yaml.safe_dump(raw, fh)
    env = dict(os.environ, PYTHONPATH=ROOT)
    p = subprocess.Popen([sys.executable, '-c',
                          'import sys, time; import fwt_studies.sweep_run as o\n'
                          'orig = o.evaluate\n'
                          'def slow(*a):\n    time.sleep(0.4); return orig(*a)\n'
                          'o.evaluate = slow\n'
                          'from fwt_cli.main import main; sys.exit(main(sys.argv[1:]))',
                          'optimize', '--config', cfg_path, '--workers', '1', '--out', path,
                          '--quiet', '--no-plot'], env=env, cwd=str(tmp_path),
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        t0 = time.time()
        while time.time() - t0 < 30 and p.poll() is None:
            if os.path.exists(path) and len(sweep_file.read_rows(path)) >= 3:
                break
            time.sleep(0.05)
        os.kill(p.pid, signal.SIGKILL)
    finally:
        p.wait()
    n_before = len(sweep_file.read_rows(path))
    assert 3 <= n_before < 10
    cfg = sweep_config.load_config(cfg_path)
    res = sweep_run.sweep(cfg, path, workers=1)
    assert res.skipped == n_before and res.computed == 10 - n_before
    assert _sorted(res.rows) == serial_rows


def test_parallel_pool_equals_serial(tiny_cfg, serial_rows, tmp_path):
    res = sweep_run.sweep(tiny_cfg, str(tmp_path / 'pool.csv'), workers=2)
    assert res.computed == 10
    assert _sorted(res.rows) == serial_rows                        # every float identical


def test_dask_local_cluster_equals_local(tiny_cfg, serial_rows, tmp_path):
    distributed = pytest.importorskip('distributed')
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host='127.0.0.1', dashboard_address=None) as cluster:
        res = sweep_run.sweep(tiny_cfg, str(tmp_path / 'dask.csv'), scheduler=cluster.scheduler_address)
    assert res.computed == 10
    assert _sorted(res.rows) == serial_rows


def test_optimal_gains_and_plot(tiny_cfg, serial_rows, tmp_path):
    best = optimum.optimal_gains(serial_rows)
    pts = optimum.summarize(serial_rows)['spar1']
    assert len(pts) == 5 and all(p['n_seeds'] == 2 for p in pts)
    assert best['spar1']['J'] == min(p['J'] for p in pts)
    for p in pts:
        js = [r['J'] for r in serial_rows if (r['kp'], r['Ti']) == (p['kp'], p['Ti'])]
        assert p['J'] == pytest.approx(np.mean(js), rel=1e-12)
    png = sweep_plots.plot_cost_surface(serial_rows, str(tmp_path / 'cost.png'), tiny_cfg)
    assert os.path.getsize(png) > 10_000


def test_three_optima_on_a_tiny_grid(tiny_cfg, serial_rows):
    """The three optima of fwt optimize on the tiny sweep's rows: the unconstrained one is the least J of all;
    the motion-limited one the least J among the points within the limit, so never below the unconstrained one;
    a limit between the points' pitch std keeps the calmer ones only; a limit below every point leaves none
    (and no seed in a limit cycle is required by default)."""
    pts = optimum.summarize(serial_rows)['spar1']
    assert all(p['limit_cycles'] in (0, 1, 2) and p['platform_pitch_std'] > 0 for p in pts)
    stds = sorted(p['platform_pitch_std'] for p in pts)
    for limit in (stds[-1] * 2, 0.5 * (stds[1] + stds[2])):
        cfg = {**tiny_cfg, 'motion_limit': {'platform_pitch_std': limit, 'no_limit_cycle': False}}
        o = optimum.three_optima(serial_rows, {}, cfg)
        best, lim = o['all']['spar1'], o['motion-limit']['spar1']
        calm = [p for p in pts if p['platform_pitch_std'] <= limit]
        assert best['J'] == min(p['J'] for p in pts) and lim['J'] == min(p['J'] for p in calm)
        assert best['J'] <= lim['J'] and lim['platform_pitch_std'] <= limit
    cfg = {**tiny_cfg, 'motion_limit': {'platform_pitch_std': 0.5 * stds[0], 'no_limit_cycle': True}}
    assert 'spar1' not in optimum.three_optima(serial_rows, {}, cfg)['motion-limit']
    # the rows carry the figures of fwt_compose.motion_metrics, within their ranges
    for r in serial_rows:
        assert 0 < r['platform_pitch_std'] <= r['platform_pitch_max'] and r['limit_cycle'] in (0, 1)
        assert r['pitch_travel_per_hour'] > 0 and 0 <= r['pitch_rate_limit_fraction'] <= 1
        assert 0 <= r['fine_pitch_fraction'] <= 1


def test_gust_overshoot(tmp_path):
    cfg = sweep_config.load_config('optimize', {'spars': ['spar1'],
                                        'gust': {'start_time': 10.0, 'duration': 40.0}})
    kp, Ti = sweep_config.reference_gains(cfg)
    assert (kp, Ti) == pytest.approx((0.006275604, 7.0), rel=1e-6)
    res, over = gust.run_gust(cfg, 'spar1', kp, Ti)
    assert not res.stopped_early
    assert 0.02 < over < 0.5                     # the paper: about 15 % of rated
    w = res['wind']
    assert w.max() > 16.0 + 4.0 and w.min() < 16.0 - 1.0           # the EOG is in the input
    png = gust.plot_gust([('spar1', 'OC3', res, over, True)], str(tmp_path / 'gust.png'), cfg)
    assert os.path.getsize(png) > 10_000


def test_cli_results_file_feeds_gust(tmp_path, capsys, monkeypatch):
    """`fwt optimize` writes the results file (docs/results.md); `fwt gust` reads it by default, refuses
    one from another variant or other platform files, and says which command makes a missing one."""
    from fwt_cli.main import main
    from fwt_studies.provenance import sha256_file
    monkeypatch.chdir(tmp_path)
    rc = main(['optimize', '--spars', 'spar1', '--grid', '2x2', '--seeds', '1', '--duration', '30',
               '--transient', '5', '--workers', '1', '--json', '--quiet'])
    assert rc == 0
    d = json.loads(capsys.readouterr().out)
    assert d['runs_computed'] == d['runs_total'] == 2 * 2 + 2 * 2 + 1
    assert set(d['optimal']) == {'spar1'} and os.path.exists(d['plot'])
    res = str(tmp_path / 'out' / 'optimal_gains.json')
    assert d['results'] == res
    with open(res) as fh:
        doc = json.load(fh)
    assert doc['format'] == 'fwt optimal gains' and doc['format_version'] == 1
    assert doc['variant'] == {'model': '4dof', 'added_mass': 'strip_theory'}   # resolved, not 'platform'
    assert doc['files']['platforms']['spar1']['sha256'] == sha256_file(
        os.path.join(ROOT, 'config', 'platforms', 'spar1.yaml'))
    assert doc['seeds'] == [1] and doc['settings']['duration'] == 30.0 and doc['use'] == 'boundary-discon'
    # each candidate set's optimum is the lowest seed-mean J of its points (exact: same floats)
    rows = sweep_file.read_rows(str(tmp_path / 'out' / 'optimize.csv'))
    summ = {(p['kp'], p['Ti']): p['J'] for p in optimum.summarize(rows)['spar1']}
    per = doc['grid']['per_spar']['spar1']
    members = {'grid': [(k, t) for t in per['Ti'] for k in per['kp']],
               'boundary-paper': [(k, t) for t, k in per['boundary']['paper']],
               'boundary-discon': [(k, t) for t, k in per['boundary']['discon']], 'all': list(summ)}
    for name, pts in members.items():
        best = doc['optimal']['spar1'][name]
        assert best['J'] == min(summ[p] for p in pts) and (best['kp'], best['Ti']) in pts
    # the three optima (issue 19): unconstrained <= on the boundary and <= under the motion limit, which meets it
    three = d['three_optima']['spar1']
    assert three['unconstrained'] == doc['optimal']['spar1']['all']
    assert three['boundary'] == doc['optimal']['spar1']['boundary-discon']
    lim = doc['motion_limit']
    assert lim == {'platform_pitch_std': pytest.approx(math.radians(2.0), rel=1e-6), 'no_limit_cycle': True}
    ok = [p for p in optimum.summarize(rows)['spar1'] if optimum.within_motion_limit(p, lim)]
    if ok:
        m = three['motion_limited']
        assert m == doc['optimal']['spar1']['motion-limit'] and m['J'] == min(p['J'] for p in ok)
        assert m['platform_pitch_std'] <= lim['platform_pitch_std'] and m['limit_cycles'] == 0
        assert three['unconstrained']['J'] <= min(m['J'], three['boundary']['J'])
    else:
        assert three['motion_limited'] is None and 'motion-limit' not in doc['optimal']['spar1']
    # fwt gust takes the file's optimum by default
    rc = main(['gust', '--spars', 'spar1', '--duration', '30', '--start-time', '5', '--no-plot', '--json'])
    assert rc == 0
    g = json.loads(capsys.readouterr().out)
    opt_run = [r for r in g['runs'] if r['gains'] == 'optimal gains'][0]
    want = doc['optimal']['spar1']['boundary-discon']
    assert (opt_run['kp'], opt_run['Ti']) == (want['kp'], want['Ti'])
    assert 0.0 < opt_run['overshoot'] < 0.5 and opt_run['rms_speed_error'] > 0
    # the Table 2 view of `fwt stability` reads it by default too
    st = ['stability', '--platforms', 'spar1', '--ti-min', '20', '--ti-max', '40', '--ti-step', '20',
          '--kp-count', '3', '--plot-dir', str(tmp_path / 'st'), '--json']
    assert main(st) == 0
    p = json.loads(capsys.readouterr().out)['platforms']['spar1']
    assert (p['gains']['kp'], p['gains']['Ti']) == (want['kp'], want['Ti']) and p['drivetrain']['omega'] > 0
    # ... and does not use a default file of another variant (a note), but refuses one given explicitly
    assert main(st + ['--added-mass', 'table1']) == 0
    cap = capsys.readouterr()
    assert 'not used' in cap.err and 'variant.added_mass' in cap.err
    assert json.loads(cap.out)['platforms']['spar1']['gains']['kp'] == pytest.approx(0.006275604, rel=1e-9)
    assert main(st + ['--added-mass', 'table1', '--gains', res]) == 2
    assert 'variant.added_mass' in capsys.readouterr().err
    # another variant: refused, naming it
    assert main(['gust', '--spars', 'spar1', '--added-mass', 'table1', '--no-plot']) == 2
    err = capsys.readouterr().err
    assert "variant.added_mass: the file has 'strip_theory', fwt gust uses 'table1'" in err
    # another platform file (same name, other content): refused, naming the file
    doc['files']['platforms']['spar1']['sha256'] = '0' * 64
    bad = tmp_path / 'bad.json'
    bad.write_text(json.dumps(doc))
    assert main(['gust', '--spars', 'spar1', '--gains', str(bad), '--no-plot']) == 2
    assert 'platform spar1 (config/platforms/spar1.yaml): content differs' in capsys.readouterr().err
    # a missing file names the command that makes it; --gains reference falls back
    assert main(['gust', '--spars', 'spar1', '--gains', 'nothing.json', '--no-plot']) == 2
    assert 'run `fwt optimize` to make it' in capsys.readouterr().err
    assert main(['gust', '--spars', 'spar1', '--gains', 'reference', '--duration', '20', '--start-time', '5',
                 '--no-plot']) == 0
    assert 'optimal gains' not in capsys.readouterr().out


def test_cli_errors(capsys):
    """User errors: one line, exit status 2."""
    from fwt_cli.main import main
    assert main(['optimize', '--duration', '10', '--transient', '20']) == 2
    assert 'transient' in capsys.readouterr().err
    assert main(['gust', '--gains', 'spar1=abc']) == 2
    assert 'SPAR=KP,TI' in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:
        main(['optimize', '--grid', '0x3'])
    assert exc.value.code == 2
