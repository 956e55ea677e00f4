"""fwt codesign (issue 19): the quick study against its stored baseline, resuming from the cache, the hull of the
design space, the Pareto bookkeeping and the bad-input errors.

One quick run (module fixture, in this process: no pool start) is shared by every test; the later tests reuse its
cache, so they run no simulation.
"""
from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest

from fwt_cli.main import main

HERE = os.path.dirname(os.path.abspath(__file__))
BASELINE = os.path.join(HERE, 'baselines', 'codesign_quick.yaml')


def _run(args, capsys):
    try:
        rc = main(args)
    except SystemExit as exc:          # argparse's own errors (an option's type check)
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.fixture(scope='module')
def quick(tmp_path_factory):
    out = str(tmp_path_factory.mktemp('codesign') / 'q')
    rc = main(['codesign', '--quick', '--workers', '1', '--quiet', '--no-plot', '--out', out, '--baseline', BASELINE])
    with open(os.path.join(out, 'codesign.json')) as fh:
        res = json.load(fh)
    return rc, out, res


def test_quick_matches_baseline(quick):
    """Front size, designs, feasible designs and the paper spars' objectives as stored (deterministic records and a
    seeded NSGA-II: exact counts, objectives to 1e-6, see fwt_studies.codesign.BASELINE_REL)."""
    rc, out, res = quick
    assert rc == 0
    assert len(res['front']) >= 2
    # the front is non-dominated and feasible; every design has its objectives, seed spread and constraints
    F = np.array([[f['objectives'][k] for k in ('rotor_speed_var', 'tower_base_del', 'hull_mass')] for f in res['front']])
    for i in range(len(F)):
        assert not any(np.all(F[j] <= F[i]) and np.any(F[j] < F[i]) for j in range(len(F)) if j != i)
    assert all(f['feasible'] for f in res['front'])
    for d in res['designs']:
        assert set(d['constraints']) == {'runs_complete', 'static_pitch', 'pitch_std', 'limit_cycle', 'draft',
                                         'pitch_travel', 'rate_limit'}
        assert d['n_seeds'] == 2 and d['std_error']['rotor_speed_var'] > 0
    # provenance: the input files by SHA-256, the variant of the search and of the re-evaluation, the code version
    prov = res['provenance']
    assert len(prov['inputs']['controller']['sha256']) == 64 and 'spar1' in prov['inputs']['platforms']
    assert prov['variant']['model'] == '4dof' and res['recheck']['model'] == '9dof'
    assert len(prov['code_sha256']) == 64


def test_resume_takes_every_design_from_the_cache(quick, capsys):
    """The same command again: NSGA-II with the same seed asks for the same designs, all of them cached."""
    _, out, res = quick
    rc, text, _ = _run(['codesign', '--quick', '--workers', '1', '--quiet', '--no-plot', '--out', out, '--json'], capsys)
    assert rc == 0
    again = json.loads(text)
    assert again['evaluations']['computed'] == 0
    assert [f['design'] for f in again['front']] == [f['design'] for f in res['front']]


def test_hull_of_radius_4_is_spar1():
    """R = 4 m at C55 = 1.4e9 N m/rad: the draft of Table 1's spar 1 (138.5 m, to the 0.4 % the hull mass model
    reproduces Table 1, config/design_space.yaml) and the shipped spar 1's hull mass (same mass model, draft within
    0.4 %: mass within 0.5 %)."""
    from fwt_studies import codesign_problem as cp
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    cfg = cp.load_codesign('codesign')
    h = cp.hull_figures(4.0, 1.4e9, cp.settings(cfg))
    assert h['draft'] == pytest.approx(138.5, rel=4e-3)
    assert h['hull_mass'] == pytest.approx(load_platform('spar1', load_turbine('nrel5mw')).mass, rel=5e-3)


def test_pareto_and_paired_spread():
    from fwt_studies import codesign as cd
    from fwt_studies.codesign_problem import pareto_mask
    F = np.array([[1, 3, 1], [2, 2, 1], [2, 3, 1], [3, 1, 0], [1, 3, 1]], dtype=float)
    # [2,3,1] is dominated by [1,3,1] and [2,2,1]; the equal pair [1,3,1] dominate nothing of each other
    assert pareto_mask(F).tolist() == [True, True, False, True, True]
    a = {'seed_means': {'x': [1.0, 2.0, 3.0]}}
    b = {'seed_means': {'x': [1.5, 2.4, 3.6]}}      # paired differences -0.5, -0.4, -0.6: mean -0.5, se 0.0577
    p = cd.paired(a, b, 'x')
    assert p['diff'] == pytest.approx(-0.5) and p['se'] == pytest.approx(0.1 / math.sqrt(3)) and p['significant']
    b2 = {'seed_means': {'x': [0.0, 2.9, 3.6]}}     # differences 1, -0.9, -0.6: mean -0.17, se 0.59: not significant
    assert not cd.paired(a, b2, 'x')['significant']


@pytest.mark.parametrize('args, words', [
    (['--kp', '0.03,0.01'], ['--kp', 'inverted range']),
    (['--radius', '0,5'], ['--radius', 'out of range']),
    (['--population', '2'], ['--population', 'at least 4']),
    (['--population', '4', '--generations', '1'], ['--generations', 'too small']),
    (['--radius', '5,5', '--kp', '0.01,0.01', '--ti', '10,10'], ['variables', 'nothing to optimize']),
])
def test_bad_options(args, words, capsys, tmp_path):
    rc, _, err = _run(['codesign', '--quick', '--workers', '1', '--out', str(tmp_path / 'x')] + args, capsys)
    assert rc == 2
    line = err.strip().splitlines()[-1]
    assert all(w in line for w in words), line
    assert not os.path.exists(tmp_path / 'x' / 'evaluations.jsonl')


def test_cache_from_other_inputs_is_refused_and_kept(quick, capsys):
    _, out, _ = quick
    cache = os.path.join(out, 'evaluations.jsonl')
    before = open(cache, 'rb').read()
    rc, _, err = _run(['codesign', '--quick', '--workers', '1', '--quiet', '--out', out, '--duration', '200'], capsys)
    assert rc == 2 and 'settings.duration' in err and 'other inputs' in err
    assert open(cache, 'rb').read() == before


def test_infeasible_constraint_is_named(quick, capsys, tmp_path):
    """A platform-pitch limit below every design's: the error names the key and the range the designs gave (the
    designs come from the quick run's cache: constraints do not change a design's records)."""
    from fwt_config.schema import config_path
    _, out, _ = quick
    text = open(config_path('studies', 'codesign.yaml')).read().replace('pitch_std_max: 0.0349', 'pitch_std_max: 0.001')
    study = tmp_path / 'tight.yaml'
    study.write_text(text)
    # one generation: the designs of the quick run's first generation, all in its cache (a second generation would
    # differ, since the constraints steer the selection)
    rc, _, err = _run(['codesign', '--config', str(study), '--quick', '--generations', '1', '--workers', '1',
                       '--quiet', '--out', out], capsys)
    assert rc == 2
    assert "constraints.pitch_std_max" in err and 'no feasible design' in err


def test_report_chapter(quick):
    """The chapter "beyond the paper" of the fwt paper report renders from the study's result, Markdown and HTML:
    the front table (one row per front design and spar) and a verdict for every paper spar."""
    from fwt_studies import codesign
    from fwt_studies.paper_report import _environment
    from fwt_studies.report_numbers import codesign_context
    _, out, res = quick
    ctx = codesign_context(json.loads(json.dumps(codesign.stage_data(res, []))))
    assert len(ctx['front']) == len(res['front']) and len(ctx['verdicts']) == 3
    md = _environment(out).from_string("{% import 'blocks.md.j2' as f %}{% include 'codesign_chapter.j2' %}").render(
        codesign=ctx, figures={})
    assert 'Beyond the paper' in md and md.count('(own gains)') >= 3
    html = _environment(out).from_string("{% import 'blocks.html.j2' as f %}{% include 'codesign_chapter.j2' %}"
                                         ).render(codesign=ctx, figures={})
    assert '<table>' in html and html.count('<title>') == len(res['front']) + 3   # the hover plot
