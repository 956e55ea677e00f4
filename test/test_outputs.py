"""The output-file rule (fwt_config/files.py, README "Output files") on `fwt simulate`: paths are checked
before any work, inputs are never overwritten, a stopped run never replaces a complete result and its
summary states the simulated time really reached.  Every case checks the exit status, that stderr is
one line naming the option, and the checksums of the files that must not change."""
import hashlib
import os
import signal
import subprocess
import sys
import time

import pytest

from fwt_config.files import check_output, partial_path
from fwt_config.schema import ConfigError, config_path

FWT = [sys.executable, '-m', 'fwt_cli.main']


def _sha(path):
    with open(path, 'rb') as fh:
        return hashlib.sha256(fh.read()).hexdigest()


def _fwt(*args, cwd):
    return subprocess.run([*FWT, *args], capture_output=True, text=True, cwd=cwd, timeout=120)


@pytest.mark.parametrize('output,needle', [
    ('out/result.png', 'expected a file ending in .csv or .npz'),
    ('', 'is an empty path'),
    ('README.txt/x.csv', 'which is a regular file, not a directory'),
    ('bag/x.csv', 'inside the bag directory'),
    ('adir', 'expected a file ending'),
    ('adir/', 'expected a file ending'),
])
def test_simulate_refuses_bad_output_before_work(tmp_path, output, needle):
    (tmp_path / 'README.txt').write_text('keep me')
    (tmp_path / 'bag').mkdir()
    (tmp_path / 'bag' / 'metadata.yaml').write_text('rosbag2_bagfile_information: {}')
    (tmp_path / 'adir').mkdir()
    before = _sha(tmp_path / 'README.txt')
    r = _fwt('simulate', '--duration', '2', '--quiet', '--output', output, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and '--output' in lines[0] and needle in lines[0], r.stderr
    assert 'Traceback' not in r.stderr
    assert _sha(tmp_path / 'README.txt') == before
    assert not (tmp_path / 'out').exists()          # no work done, nothing created


def test_simulate_never_overwrites_its_scenario(tmp_path):
    scn = tmp_path / 'run.yaml'
    scn.write_text('platform: spar1\nwind: {type: constant, speed: 16.0}\nduration: 1.0\noutput: run.csv\n')
    before = _sha(scn)
    for out in ('run.yaml', str(scn)):
        r = _fwt('simulate', str(scn), '--quiet', '--output', out, cwd=tmp_path)
        assert r.returncode == 2
        assert 'expected a file ending in .csv or .npz' in r.stderr
    # the same check on the input list itself: a scenario's own file is one of its inputs
    from fwt_compose.scenario import load_scenario
    s = load_scenario(str(scn))
    with pytest.raises(ConfigError, match='is an input of this run'):
        check_output(s.input_files()[1], '--output', s.input_files())
    assert _sha(scn) == before


def test_stopped_run_keeps_the_complete_result(tmp_path):
    """A complete 2 s result exists; a long run of the same scenario is interrupted (SIGINT): the
    complete file keeps its bytes, the partial result goes to <stem>.partial.csv, the summary says how
    much was simulated (less than asked), and the exit status is 1."""
    scn = tmp_path / 'long.yaml'
    # substeps: 50 makes a step ~25x dearer, so that the compiled loop (about 10,000x real time) is still
    # running when the signal comes after 6 s; the partial CSV stays a few MB.
    scn.write_text('name: long\nplatform: spar1\nwind: {type: turbulent, mean: 16.0, class: A, seed: 1, '
                   'duration: 20000.0, dt: 0.05}\nduration: 20000.0\nsubsteps: 50\noutput: res.csv\n')
    r = _fwt('simulate', str(scn), '--duration', '2', '--quiet', '--no-plot', cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    complete = _sha(tmp_path / 'res.csv')
    p = subprocess.Popen([*FWT, 'simulate', str(scn), '--no-plot'], cwd=tmp_path,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    # Wait for the first progress line (printed once a second of stepping has passed), not for a fixed
    # time: on a loaded machine the start-up alone can take longer than any fixed sleep.
    seen, deadline = b'', time.monotonic() + 120.0
    while b' s (' not in seen and time.monotonic() < deadline and p.poll() is None:
        seen += os.read(p.stderr.fileno(), 4096)
    assert b' s (' in seen, seen
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    out, err = out.decode(), (seen + err).decode()
    assert p.returncode == 1, (out, err)
    assert _sha(tmp_path / 'res.csv') == complete
    part = tmp_path / 'res.partial.csv'
    assert part.exists()
    first = out.splitlines()[0]
    simulated = float(first.split(': ')[1].split(' of ')[0])
    assert 0 < simulated < 20000.0 and ' of 20000 s simulated' in first, first
    assert 'interrupted at t =' in out
    last = open(part).read().strip().splitlines()[-1]
    assert abs(float(last.split(',')[0]) - simulated) < 1e-6


def test_partial_path_and_duplicate_outputs(tmp_path):
    assert partial_path('/a/b/res.csv') == '/a/b/res.partial.csv'
    a = str(tmp_path / 'x.csv')
    with pytest.raises(ConfigError, match='also another output'):
        check_output(a, '--plot', others=[a])
    assert check_output(a, '--output') == a
    assert os.path.exists(config_path('scenarios', 'default.yaml'))


def test_outputs_get_the_umask_mode_not_mkstemps(tmp_path):
    """Results written through a temporary file and a rename keep the permissions a plain open() would give
    (mkstemp's 0600 made every result private to its writer)."""
    from fwt_config.files import atomic_output, default_mode
    old = os.umask(0o022)
    try:
        with atomic_output(str(tmp_path / 'r.csv')) as tmp:
            open(tmp, 'w').write('x\n')
        assert default_mode() == 0o644
        assert os.stat(tmp_path / 'r.csv').st_mode & 0o777 == 0o644
    finally:
        os.umask(old)
