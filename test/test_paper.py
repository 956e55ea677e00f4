"""`fwt paper` (issue 8): the quick chain against the regression baseline (as OpenFAST's r-tests), its
resumption, the report, and the stage machinery.  The quick chain takes about a minute on 2 cores."""
import json
import os
import re
import subprocess
import sys

import pytest

from fwt_studies import paper_baseline
from fwt_studies.paper import Chain, load_paper_study

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


@pytest.fixture(scope='module')
def quick(tmp_path_factory):
    """One real `fwt paper --quick` in a fresh folder (a subprocess: the command a user and CI run)."""
    out = tmp_path_factory.mktemp('paper') / 'q'
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'paper', '--quick', '--out', str(out)],
                       capture_output=True, text=True)
    return out, r


def _load_chain(out):
    """The chain result as `fwt paper` saw it, rebuilt from the stage files."""
    from fwt_studies.paper import run_chain
    return run_chain(load_paper_study('paper'), str(out), quick=True, progress=False)


def test_quick_chain_matches_the_baseline(quick):
    """Every key number of the quick chain within its stated tolerance of test/baselines/paper_quick.yaml
    (tolerances and their reasons are in that file and in fwt_studies/paper_baseline.py). A change that
    moves one must update the baseline in the same commit: `fwt paper --quick --update-baseline`."""
    out, r = quick
    assert r.returncode == 0, r.stdout + r.stderr
    assert 'all' in r.stdout and 'numbers within their tolerances' in r.stdout
    chain = _load_chain(out)
    bad = paper_baseline.compare(paper_baseline.key_numbers(chain), paper_baseline.read_baseline())
    assert not bad, '\n'.join(bad)


def test_second_call_reuses_every_stage(quick):
    out, _ = quick
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'paper', '--quick', '--out', str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert re.search(r'0 stages computed, (\d+) reused', r.stdout)
    assert 'reused (inputs unchanged' in r.stderr


def test_report_covers_every_table_figure_and_claim(quick):
    from fwt_studies.paper_data import paper
    from fwt_studies.report_numbers import Evidence, claims
    out, _ = quick
    md = (out / 'report.md').read_text()
    for what in ('Table 1', 'Fig. 1', 'Fig. 4', 'Fig. 6', 'Fig. 7', 'Table 2', 'Fig. 8', 'Fig. 9', 'Table 3',
                 'Fig. 10'):
        assert what in md, what
    # every figure the Markdown links exists; the HTML embeds them all (one file for a reviewer)
    links = re.findall(r'!\[[^\]]*\]\(([^)]+)\)', md)
    assert len(links) >= 12 and all((out / p).is_file() for p in links)
    html = (out / 'report.html').read_text()
    assert html.count('<img src="data:image/png;base64,') == len(links) and 'src="stages' not in html
    # every claim of the paper's file is decided, for each variant it applies to
    chain = _load_chain(out)
    got = {c['id']: c for c in claims(Evidence(chain))}
    assert set(got) == set(paper()['claims'])
    for c in got.values():
        assert set(c['verdict']) == set(chain['variants'])
    # the paper's Table 2 and the EOG figure are in the summary table, with their differences
    assert '| ω_combi (open loop), spar 1 | 0.19 rad/s |' in md
    assert 'EOG rotor-speed overshoot, OC3 gains, spar 1 | 0.15 |' in md


def test_report_names_no_absolute_path(quick):
    """Paths in the report are relative to the output folder and inside it (the folder can be moved or
    shared): report.md holds neither the folder's absolute path (as given or resolved) nor the source tree's
    or the temporary directory's; every file it links or names exists under the folder.  The HTML is checked
    the same way with its embedded images taken out (base64 may spell anything)."""
    import tempfile
    out, r = quick
    assert r.returncode == 0, r.stdout + r.stderr
    md = (out / 'report.md').read_text()
    html = re.sub(r'data:image/png;base64,[A-Za-z0-9+/=]+', '', (out / 'report.html').read_text())
    for text in (md, html):
        for bad in {str(out), os.path.realpath(out), ROOT, os.path.realpath(ROOT), '/work/',
                    tempfile.gettempdir().rstrip(os.sep) + os.sep}:
            assert bad not in text, bad
    gains = re.findall(r'gains: (\S+?\.json)', md)      # Table 3's optimal-gains file (was absolute)
    links = re.findall(r'!\[[^\]]*\]\(([^)]+)\)', md) + gains
    assert gains and all(not os.path.isabs(p) and '..' not in p.split('/') and (out / p).is_file() for p in links)


def test_stage_reuse_follows_the_inputs_hash(tmp_path):
    """A stage is reused when its inputs hash is unchanged and recomputed (from an emptied folder) when
    it changed; an interrupted stage keeps its folder for the resume."""
    cfg = load_paper_study('paper')
    calls = []

    def fn(d):
        calls.append(d)
        with open(os.path.join(d, 'part.txt'), 'a') as fh:
            fh.write('x')
        return {'n': len(calls)}
    c = Chain(cfg, str(tmp_path), progress=False)
    assert c.run('s', {'a': 1}, fn) == {'n': 1}
    assert Chain(cfg, str(tmp_path), progress=False).run('s', {'a': 1}, fn) == {'n': 1} and len(calls) == 1
    assert Chain(cfg, str(tmp_path), progress=False).run('s', {'a': 2}, fn) == {'n': 2}
    assert (tmp_path / 'stages' / 's' / 'part.txt').read_text() == 'x'      # emptied before the rerun

    def boom(d):
        with open(os.path.join(d, 'part.txt'), 'a') as fh:
            fh.write('y')
        raise KeyboardInterrupt
    with pytest.raises(KeyboardInterrupt):
        Chain(cfg, str(tmp_path), progress=False).run('t', {'a': 1}, boom)
    assert Chain(cfg, str(tmp_path), progress=False).run('t', {'a': 1}, fn) == {'n': 3}
    assert (tmp_path / 'stages' / 't' / 'part.txt').read_text() == 'yx'     # same inputs: resumed
    with open(tmp_path / 'stages' / 't' / 'stage.json') as fh:
        assert json.load(fh)['data'] == {'n': 3}


def test_baseline_compare_names_what_moved():
    base = {'tolerances': {'modes': {'rel': 1e-6}}, 'values': {'modes': {'a': 1.0, 'b': 2.0}}}
    assert paper_baseline.compare({'modes': {'a': 1.0 + 5e-7, 'b': 2.0}}, base) == []
    bad = paper_baseline.compare({'modes': {'a': 1.01, 'c': 3.0}}, base)
    assert any('a: 1.01 vs baseline 1.0' in b for b in bad)
    assert any('b: in the baseline' in b for b in bad) and any('c: computed' in b for b in bad)


def test_bad_paper_study(tmp_path):
    bad = tmp_path / 'p.yaml'
    bad.write_text('spars: [spar1]\nvariants: [platform, nosuchset]\nlinear: {Ti: [15.0]}\n')
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'paper', '--config', str(bad), '--out',
                        str(tmp_path / 'o')], capture_output=True, text=True)
    assert r.returncode == 2 and "key 'variants[1]'" in r.stderr and 'Traceback' not in r.stderr
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'paper', '--update-baseline'],
                       capture_output=True, text=True)
    assert r.returncode == 2 and '--quick' in r.stderr
