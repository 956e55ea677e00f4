"""Systematic bad command-line input (issue 11), generated from the live argparse tree.

1. Every numeric option (the range-checked types of fwt_cli/args.py carry their bounds) gets
   values below and above its range, NaN, infinity, a word, an empty string, and a fraction for
   integers; every option with choices gets an unknown choice.  Each must exit with status 2 and ONE
   line on stderr naming the option, before any work (run in-process: argparse fails while parsing).
2. Every path-like option of the commands gets an empty string, a missing file and a directory where a
   file is expected, in a subprocess: a non-zero status, a last stderr line naming the option or the
   path, no traceback, and no file created or changed in the working directory except where named.
"""
from __future__ import annotations

import argparse
import contextlib
import io
import os
import subprocess
import sys

import pytest

from fwt_cli.main import build_parser, main

FWT = [sys.executable, '-m', 'fwt_cli.main']


def _subcommands():
    p = build_parser()
    sub = [a for a in p._actions if isinstance(a, argparse._SubParsersAction)][0]
    return sub.choices


def _numeric_cases():
    for cmd, sp in _subcommands().items():
        for a in sp._actions:
            if not a.option_strings:
                continue
            opt = max(a.option_strings, key=len)
            t = a.type
            if hasattr(t, 'lo'):
                lo, hi = t.lo, t.hi
                vals = [repr(lo - max(1, abs(lo))), repr(hi + max(1, abs(hi))), 'nan', 'inf', '-inf', 'abc', '']
                if getattr(t, 'integer', False):
                    vals.append('2.5')
                for v in vals:
                    yield pytest.param(cmd, opt, v, id=f'{cmd}{opt}={v}')
            elif a.choices and a.nargs is None:
                yield pytest.param(cmd, opt, 'no-such-choice', id=f'{cmd}{opt}=bad-choice')
            elif t is int:
                for v in ('-1', 'abc', '2.5'):
                    yield pytest.param(cmd, opt, v, id=f'{cmd}{opt}={v}')


@pytest.mark.parametrize('cmd,opt,value', list(_numeric_cases()))
def test_bad_number_or_choice(cmd, opt, value):
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            rc = main([cmd, f'{opt}={value}'] + (['x'] if cmd in ('analyze', 'recover-bag') else [])
                      + (['x', 'y'] if cmd == 'compare' else []))
        except SystemExit as exc:
            rc = exc.code
    lines = err.getvalue().strip().splitlines()
    assert rc == 2, (rc, err.getvalue())
    assert len(lines) == 1 and opt in lines[0] and 'Traceback' not in lines[0], err.getvalue()


#: (command line, what the one error line must contain); run in a fresh directory
PATH_CASES = [
    (['design-space', '--plot', ''], "--plot"),
    (['design-space', '--plot', 'adir'], 'adir'),
    (['design-space', '--config', ''], "--config"),
    (['design-space', '--config', 'missing.yaml'], 'missing.yaml'),
    (['oppoint', '--wind', '16', '--platform', ''], '--platform'),
    (['oppoint', '--wind', '16', '--platform', 'missing.yaml'], 'missing.yaml'),
    (['oppoint', '--wind', '16', '--turbine', ''], '--turbine'),
    (['oppoint', '--wind', '16', '--controller', ''], '--controller'),
    (['oppoint', '--wind', '16', '--controller', 'adir'], 'adir'),
    (['simulate', ''], 'scenario'),
    (['simulate', 'missing.yaml'], 'missing.yaml'),
    (['simulate', 'adir'], 'adir'),
    (['simulate', '--duration', '1', '--platform', ''], '--platform'),
    (['linearize', '--platforms', '', '--plot', 'b.png'], '--platforms'),
    (['linearize', '--plot', ''], '--plot'),
    (['linearize', '--platforms', 'spar1', '--plot', 'adir'], '--plot'),
    (['stability', '--platforms', 'spar1', '--plot-dir', ''], '--plot-dir'),
    (['stability', '--platforms', 'spar1', '--plot-dir', 'afile'], '--plot-dir'),
    (['tune', '--platform', ''], '--platform'),
    (['analyze', ''], 'bag'),
    (['analyze', 'missing'], 'missing'),
    (['analyze', 'afile'], 'afile'),
    (['compare', 'missing', 'afile'], 'missing'),
    (['recover-bag', ''], 'bag'),
    (['recover-bag', 'missing'], 'missing'),
    (['optimize', '--out', ''], '--out'),
    (['optimize', '--results', 'adir'], '--results'),
    (['gust', '--gains', 'missing.json'], 'missing.json'),
    (['compare-spars', '--out', 'adir'], '--out'),
    (['compare-spars', '--config', 'missing.yaml'], 'missing.yaml'),
    (['paper', '--out', 'afile'], '--out'),
    (['paper', '--config', 'missing.yaml'], 'missing.yaml'),
    # found by a black-box fuzzer: root passes os.access on /proc, where no file can be created
    (['design-space', '--plot', '/proc/x.png'], '--plot'),
    (['simulate', '--duration', '1', '--output', '/proc/x.csv'], '--output'),
    (['stability', '--platforms', 'spar1', '--plot-dir', '/proc/x'], '--plot-dir'),
    (['analyze', 'missing', '--out', '/proc/x'], '--out'),
    (['analyze', 'missing', '--out', 'afile'], '--out'),
    (['analyze', 'missing', '--out', 'afile/x'], '--out'),
    (['compare', 'missing', 'missing2', '--out', '/proc/x'], '--out'),
    (['simulate', '--duration', '1', '--output', 'x' * 300 + '.csv'], '--output'),
    (['optimize', '--scheduler', 'bogus'], '--scheduler'),
    (['optimize', '--scheduler', 'tcp://host:99999'], '--scheduler'),
    (['optimize', '--grid', '1000x1000'], '--grid'),
    (['optimize', '--transient', '595'], '--transient'),
    (['compare-spars', '--duration', '60', '--transient', '59.99'], '--transient'),
    (['run', '--controller-cmd', '"unterminated'], '--controller-cmd'),
    # conflicting or degenerate options, also from the fuzzer (each was accepted silently)
    (['run', '--controller', 'discon', '--controller-cmd', 'true'], '--controller-cmd'),
    (['run', '--discon-in', 'x.IN'], '--discon-in'),
    (['run', '--foxglove', '--no-bag'], '--foxglove'),
    (['run', '--foxglove', '70000', '--no-bag'], '--foxglove'),
    (['stability', '--platforms', 'spar1', '--kp', '0.01', '--gains', 'reference'], '--gains'),
    (['compare-spars', '--models', '4dof', '--model', '9dof'], '--model'),
    (['compare-spars', '--duration', '60.01'], '--duration'),
    (['gust', '--gains', 'reference', '--optimum', 'grid'], '--optimum'),
    (['gust', '--gains', 'spar1=0.01,20', '--gains', 'spar1=0.02,20'], 'spar1 has gains already'),
    (['design-space', '--rmin', '4', '--rmax', '4'], '--rmax'),
    (['optimize', '--spars', 'spar1,,spar2'], '--spars'),
    (['optimize', '--spars', 'spar1,spar1'], '--spars'),
    # messages that did not name the option or the file (fuzzer: UNCLEAR)
    (['optimize', '--spars', 'spar1,bogus'], "--spars bogus: unknown platform 'bogus'"),
    (['run', '--duration', '0.07', '--no-bag'], '--duration: 0.07 s is not a whole number'),
    (['run', '--controller', 'discon', '--discon-lib', 'adir', '--no-bag'], 'adir: is a directory'),
    (['simulate', '--platform', './adir', '--duration', '1'], 'adir: is a directory'),
    (['design-space', '--c55', '-inf'], '--c55: -inf is out of range'),       # not 'expected one argument'
    (['oppoint', '--wind', '-1e5'], '--wind: -100000 is out of range'),
    # output and input paths of the newer commands, each refused before any work (codesign's --out '' used to
    # start the default study in out/codesign; a bad --baseline failed only after the whole run)
    (['codesign', '--out', ''], '--out'),
    (['codesign', '--out', 'afile'], '--out'),
    (['codesign', '--baseline', 'missing.yaml'], 'missing.yaml'),
    (['codesign', '--baseline', 'adir'], '--baseline'),
    (['codesign', '--baseline', 'afile'], '--baseline afile: not a baseline of fwt codesign'),
    (['codesign', '--update-baseline', 'adir'], '--update-baseline'),
    (['codesign', '--update-baseline', '/proc/x.yaml'], '--update-baseline'),
    (['import-openfast', 'adir', '--out', 'o'], 'adir: is a directory'),
    (['import-openfast', 'afile', '--out', 'o', '--name', '../x'], '--name'),
    (['import-openfast', 'afile', '--out', 'o', '--name', ''], '--name'),
    (['export', 'missing', 'x.outb'], 'missing'),
    (['export', 'adir', 'x.outb'], 'adir'),
]


@pytest.mark.parametrize('argv,needle', PATH_CASES, ids=[' '.join(c[0]) or 'empty' for c in PATH_CASES])
def test_bad_path(tmp_path, argv, needle):
    (tmp_path / 'adir').mkdir()
    (tmp_path / 'afile').write_text('not a bag, not a directory\n')
    before = sorted(os.listdir(tmp_path))
    r = subprocess.run([*FWT, *argv], capture_output=True, text=True, cwd=tmp_path, timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode != 0, (r.stdout, r.stderr)
    assert lines and 'Traceback' not in r.stderr, r.stderr
    assert len(lines) == 1, r.stderr
    assert needle in lines[-1], r.stderr
    assert sorted(os.listdir(tmp_path)) == before, 'a failed command left files behind'


def test_gust_gains_for_a_platform_not_in_the_run(tmp_path):
    r = subprocess.run([*FWT, 'gust', '--gains', 'spar7=0.01,20'], capture_output=True, text=True, cwd=tmp_path,
                       timeout=120)
    assert r.returncode == 2 and 'spar7 is not a platform of this run (spar1, spar2, spar3)' in r.stderr, r.stderr


def test_undefined_figures_print_as_na_not_nan(tmp_path):
    """A gust run shorter than the gust's aftermath has no 'after' statistics: the table says n/a and
    why, the JSON says null; never a NaN printed as a result."""
    import json
    args = [*FWT, 'gust', '--gains', 'reference', '--spars', 'spar1', '--duration', '6', '--start-time', '1',
            '--no-plot']
    r = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path, timeout=300)
    assert r.returncode == 0, r.stderr
    assert 'nan' not in r.stdout.lower() and 'n/a' in r.stdout
    r = subprocess.run(args + ['--json'], capture_output=True, text=True, cwd=tmp_path, timeout=300)
    doc = json.loads(r.stdout)
    assert doc['runs'][0]['sigma_tower_top_abs_after'] is None


def test_results_file_with_non_numeric_gains(tmp_path):
    """A results file whose optimum has Ti = 'x' (hand-edited): a ConfigError naming the file and the key, not
    a ValueError from float()."""
    from fwt_studies import gains_file
    from fwt_config.schema import ConfigError
    doc = {'optimal': {'spar1': {'grid': {'kp': 0.017, 'Ti': 'x'}}}, 'use': 'grid'}
    with pytest.raises(ConfigError, match=r"r\.json: key 'optimal\.spar1\.grid': kp = 0\.017, Ti = 'x'"):
        gains_file.gains(doc, ['spar1'], path='r.json')
    doc['optimal']['spar1']['grid'] = {'kp': -1.0, 'Ti': 30.0}
    with pytest.raises(ConfigError, match=r'kp in \(0, 10\] s'):
        gains_file.gains(doc, ['spar1'], path='r.json')


def test_deeply_nested_yaml(tmp_path):
    """YAML nested thousands of levels deep (PyYAML recursed until RecursionError) and 500 levels (parsed,
    then too deep for the validation): one line naming the file."""
    for depth in (5000, 500):
        f = tmp_path / f'deep{depth}.yaml'
        f.write_text('a: ' + '[' * depth + ']' * depth + '\n')
        r = subprocess.run([*FWT, 'simulate', str(f), '--no-plot', '--quiet'], capture_output=True, text=True,
                           cwd=tmp_path, timeout=120)
        assert r.returncode == 2 and 'Traceback' not in r.stderr, r.stderr
        assert r.stderr.strip().count('\n') == 0 and f'deep{depth}.yaml' in r.stderr and 'nested' in r.stderr


def test_run_bag_inside_another_bag(tmp_path):
    """`fwt run --bag` inside an existing bag directory is refused before any node starts (it wrote a bag
    inside the other one)."""
    (tmp_path / 'abag').mkdir()
    (tmp_path / 'abag' / 'metadata.yaml').write_text('rosbag2_bagfile_information: {}\n')
    r = subprocess.run([*FWT, 'run', '--bag', 'abag/inner', '--duration', '1'], capture_output=True, text=True,
                       cwd=tmp_path, timeout=120)
    assert r.returncode == 2 and 'lies inside the bag directory' in r.stderr and 'Traceback' not in r.stderr
    assert sorted(os.listdir(tmp_path / 'abag')) == ['metadata.yaml']


def test_paper_baseline_checked_before_the_chain(tmp_path):
    """`fwt paper --quick --baseline F` reads F before any stage runs: a missing, binary or foreign file is one
    line (a binary one gave a 31-line YAML traceback after the whole chain; a missing one exited 0), and
    --update-baseline never replaces a file that is not a baseline (it replaced a copy of a platform file)."""
    (tmp_path / 'bin.yaml').write_bytes(bytes(range(256)))
    plat = tmp_path / 'spar1.yaml'
    plat.write_text(open(os.path.join(os.path.dirname(__file__), '..', 'config', 'platforms', 'spar1.yaml')).read())
    before = plat.read_bytes()
    for argv, needle in ((['--baseline', 'missing.yaml'], 'missing.yaml: no baseline'),
                         (['--baseline', 'bin.yaml'], 'bin.yaml: not a UTF-8 text file'),
                         (['--baseline', 'spar1.yaml'], 'not a paper baseline'),
                         (['--baseline', 'spar1.yaml', '--update-baseline'], 'exists and is not a paper baseline')):
        r = subprocess.run([*FWT, 'paper', '--quick', '--out', 'o', *argv], capture_output=True, text=True,
                           cwd=tmp_path, timeout=120)
        lines = r.stderr.strip().splitlines()
        assert r.returncode == 2 and len(lines) == 1 and needle in lines[0], r.stderr
        assert not (tmp_path / 'o').exists()              # no stage ran
    assert plat.read_bytes() == before


@pytest.mark.parametrize('edit,needle', [
    (lambda d: d['linear'].update(fig6_kp=[0.05, 0.004]), "key 'linear.fig6_kp': [0.05, 0.004] s is not an increasing"),
    (lambda d: d['optimize'].setdefault('overrides', {}).update(output='/proc/x.csv'),
     "key 'optimize.overrides.output': fwt paper writes its files into the stage folders"),
])
def test_paper_study_nonsense(tmp_path, edit, needle):
    """A reversed Fig. 6 k_p range and an output override the chain would ignore (both ran, exit 0)."""
    import yaml
    doc = yaml.safe_load(open(os.path.join(os.path.dirname(__file__), '..', 'config', 'studies', 'paper.yaml')))
    edit(doc)
    f = tmp_path / 'paper.yaml'
    f.write_text(yaml.safe_dump(doc))
    r = subprocess.run([*FWT, 'paper', '--config', str(f), '--out', 'o'], capture_output=True, text=True,
                       cwd=tmp_path, timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1 and needle in lines[0], r.stderr
    assert not (tmp_path / 'o').exists()
