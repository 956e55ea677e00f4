"""Files a black-box fuzzer broke (issue 16, items 4, 5 and 10): the command line must answer every one of
them with one clear line and exit status 2 (a user error, README "Output files"), never a traceback, a hang
or a read without end, and leave nothing half-written behind.

* a write the system refuses (``ulimit -f``: EFBIG, as a full disk gives ENOSPC), very long paths
  (ENAMETOOLONG) and paths that are not UTF-8, for several commands and options;
* inputs that are not regular files of a sane size (/dev/zero, a FIFO, a directory, an oversized file) or
  nested too deeply (JSON/YAML), for each kind of input the command line reads;
* valid input that was refused: a new bag below a folder of loose .mcap files; and the limits that were
  found only late (a bag name the recorder extends past NAME_MAX) or stated wrongly (--transient).

Every command runs as a subprocess (its exit status, stdout and stderr are the interface) with a memory and
time limit, so a read without end fails the test instead of exhausting the machine.
"""
from __future__ import annotations

import json
import os
import resource
import signal
import subprocess
import sys

import numpy as np
import pytest

FWT = [sys.executable, '-m', 'fwt_cli.main']
FSIZE_ERRNO = 27                     # EFBIG on Linux: "File too large"
#: virtual memory a command may take: numpy, scipy, numba and matplotlib need about 1.5 GB of address space;
#: a read of /dev/zero without end fails with MemoryError at this limit instead of exhausting the machine
MEMORY_LIMIT = 4 << 30


def _fwt(*args, cwd, fsize: int | None = None, timeout: float = 240):
    """Run ``fwt ARGS`` (str or bytes arguments) in ``cwd``; (exit status, stdout, stderr) as text with
    non-UTF-8 bytes backslash-escaped.  fsize: ``ulimit -f`` in bytes, with SIGXFSZ ignored as a shell
    would leave it, so that the write over the limit fails with EFBIG."""
    def limits():
        resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
        if fsize is not None:
            resource.setrlimit(resource.RLIMIT_FSIZE, (fsize, fsize))
            signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    argv = [os.fsencode(a) for a in FWT + list(args)]
    env = dict(os.environ, PYTHONUNBUFFERED='1')
    r = subprocess.run(argv, cwd=cwd, capture_output=True, preexec_fn=limits, timeout=timeout, env=env)
    return (r.returncode, r.stdout.decode('utf-8', 'backslashreplace'),
            r.stderr.decode('utf-8', 'backslashreplace'))


def _one_line_error(res, *needles):
    """Status 2, a single line on stderr without a traceback, holding every needle."""
    rc, out, err = res
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert rc == 2 and 'Traceback' not in err and len(lines) == 1, (rc, out[-800:], err[-3000:])
    for n in needles:
        assert n in lines[0], (n, lines[0])
    return lines[0]


def _leftovers(directory) -> list[str]:
    """Temporary files or directories of fwt's writers left in ``directory`` (recursively)."""
    out = []
    for root, dirs, files in os.walk(directory):
        out += [os.path.join(root, n) for n in dirs + files if n.startswith(('.tmp-', '.fwt-recover-', '.fwt-probe-'))]
    return out


# ------------------------------------------------------------------------------------------ a small fwt bag
#: the /fwt/outputs channels fwt analyze reads (fwt_studies/analysis.py MAIN and key_figures)
_CHANNELS = ('time', 'wind', 'rotor_speed', 'blade_pitch', 'gen_power', 'thrust', 'pitch', 'tower_top',
             'tower_base_moment')


def _write_bag(path, n: int = 400) -> str:
    """An fwt-like bag (rosbags' Writer, the recorder's): /fwt/outputs(+names) and /fwt/wind at 20 Hz with a
    little variation (an analysis needs some), written as ``<path>/<name>.mcap`` + metadata.yaml."""
    from rosbags.rosbag2 import StoragePlugin, Writer

    from fwt_ros.bag import typestore
    ts = typestore()
    F64 = ts.types['std_msgs/msg/Float64MultiArray']
    Lay = ts.types['std_msgs/msg/MultiArrayLayout']
    Str = ts.types['std_msgs/msg/String']
    w = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    w.open()
    co = w.add_connection('/fwt/outputs', 'std_msgs/msg/Float64MultiArray', typestore=ts)
    cn = w.add_connection('/fwt/outputs/names', 'std_msgs/msg/String', typestore=ts)
    w.write(cn, 0, ts.serialize_cdr(Str(data=','.join(f'{c}[-]' for c in _CHANNELS)), 'std_msgs/msg/String'))
    for k in range(n):
        t = k * 50_000_000
        x = 1.0 + 0.1 * np.sin(0.1 * k + np.arange(len(_CHANNELS)))
        x[0] = t / 1e9
        w.write(co, t, ts.serialize_cdr(F64(layout=Lay(dim=[], data_offset=0), data=x),
                                        'std_msgs/msg/Float64MultiArray'))
    w.close()
    return str(path)


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    return _write_bag(tmp_path_factory.mktemp('bags') / 'good')


def _unclosed(bag_dir, where):
    """A copy of a bag as a killed recorder leaves it: the storage file without metadata.yaml."""
    os.makedirs(where)
    name = os.path.basename(where)
    with open(os.path.join(bag_dir, os.path.basename(bag_dir) + '.mcap'), 'rb') as fh:
        data = fh.read()
    with open(os.path.join(where, name + '.mcap'), 'wb') as fh:
        fh.write(data)
    return where


# ------------------------------------------------------------------------------- 4: writes the system refuses
def test_a_refused_write_is_one_line_and_leaves_the_earlier_file(tmp_path, bag):
    """``ulimit -f`` below the size of the output (EFBIG, errno 27; a full disk is the same path with ENOSPC):
    one line naming the option, the path and the system's reason, status 2, the earlier file byte for byte
    as it was, no temporary file left.  Cases: simulate --output (an earlier CSV; none), analyze --out (PNGs
    over earlier ones), recover-bag -o (a new bag), design-space --plot."""
    # numba's kernel cache is written by the first run of new sources: fill it without the limit (a cache
    # the limit refuses fails too, but without an option to name)
    rc, _out, err = _fwt('simulate', '--duration', '2', '--quiet', '--no-plot', '--output', 'warm.csv', cwd=tmp_path)
    assert rc == 0, err[-2000:]
    # simulate --output over an earlier result: 2 s at 20 Hz is ~19 kB of CSV, more than the 4 kB allowed
    earlier = tmp_path / 'run.csv'
    earlier.write_bytes(b'earlier result\n')
    line = _one_line_error(_fwt('simulate', '--duration', '2', '--quiet', '--no-plot', '--output', 'run.csv',
                                cwd=tmp_path, fsize=4096),
                           'fwt simulate: error: --output run.csv: cannot write: File too large (errno 27)',
                           'the earlier file is unchanged')
    assert line.startswith('fwt simulate: error:')
    assert earlier.read_bytes() == b'earlier result\n'
    # no earlier file: nothing written, nothing left
    _one_line_error(_fwt('simulate', '--duration', '2', '--quiet', '--no-plot', '--output', 'new.csv',
                         cwd=tmp_path, fsize=4096), '--output new.csv: cannot write: File too large',
                    'nothing written')
    assert not (tmp_path / 'new.csv').exists()

    # analyze --out DIR: the PNGs (tens of kB) over earlier ones
    plots = tmp_path / 'plots'
    plots.mkdir()
    (plots / 'timeseries.png').write_bytes(b'old png')
    _one_line_error(_fwt('analyze', bag, '--out', 'plots', cwd=tmp_path, fsize=8192),
                    'fwt analyze: error: --out plots: timeseries.png: cannot write: File too large (errno 27)',
                    'the earlier file is unchanged')
    assert (plots / 'timeseries.png').read_bytes() == b'old png'

    # recover-bag -o NEW: the rebuilt bag (~60 kB) is staged in a temporary directory, removed again
    cut = _unclosed(bag, str(tmp_path / 'cut'))
    _one_line_error(_fwt('recover-bag', cut, '-o', 'rec', cwd=tmp_path, fsize=16384),
                    'fwt recover-bag: error: --output rec: cannot write: File too large (errno 27)',
                    'nothing written')
    assert not (tmp_path / 'rec').exists()

    # design-space --plot: matplotlib's savefig fails
    _one_line_error(_fwt('design-space', '--plot', 'ds.png', cwd=tmp_path, fsize=2048),
                    '--plot ds.png: cannot write: File too large (errno 27)', 'nothing written')
    assert not (tmp_path / 'ds.png').exists()
    assert _leftovers(tmp_path) == []


def test_paths_too_long_are_one_line_errors(tmp_path, bag):
    """ENAMETOOLONG: a path component over NAME_MAX (255 bytes) and a path over PATH_MAX (4096 bytes), as an
    output file, an output directory, a new bag and an input bag, name the option and the limit (checked
    before any work); nothing is created."""
    long_name = 'n' * 300
    deep = os.path.join(*(['d' * 200] * 25))            # 5 kB, every component within NAME_MAX
    cases = [
        (('simulate', '--duration', '1', '--output', deep + '/r.csv'), ('--output', 'bytes long')),
        (('simulate', '--duration', '1', '--output', long_name + '.csv'), ('--output', 'at most')),
        (('analyze', bag, '--out', deep), ('--out', 'bytes long')),
        (('analyze', os.path.join(str(tmp_path), long_name)), (long_name[:40], 'File name too long')),
        (('analyze', os.path.join(str(tmp_path), deep)), ('File name too long',)),
        (('recover-bag', _unclosed(bag, str(tmp_path / 'cut')), '-o', long_name), ('-o/--output', 'at most')),
        (('recover-bag', os.path.join(str(tmp_path), deep)), ('File name too long',)),
        (('compare', bag, os.path.join(str(tmp_path), long_name), '--no-plot'), ('File name too long',)),
        (('run', '--duration', '1', '--bag', deep), ('--bag', 'bytes long')),
    ]
    for args, needles in cases:
        _one_line_error(_fwt(*args, cwd=tmp_path), *needles)
    assert sorted(os.listdir(tmp_path)) == ['cut'] and _leftovers(tmp_path) == []


def test_paths_that_are_not_utf8(tmp_path, bag):
    """Raw bytes that are not UTF-8 in a path (Python passes them on as surrogate escapes): the files are
    written under exactly those bytes and the summary prints them escaped; where the path must go to the ROS
    nodes as a parameter (a UTF-8 string: --bag, --replay-wind, the scenario of fwt run), a one-line error
    names the option and the byte, before anything starts."""
    bad = b'\xff\xfe'
    # outputs of in-process commands: written under the raw name
    rc, out, err = _fwt(b'simulate', b'--duration', b'1', b'--quiet', b'--output', b'r' + bad + b'.csv',
                        cwd=tmp_path)
    assert rc == 0 and 'Traceback' not in err, err[-2000:]
    assert os.path.isfile(os.path.join(os.fsencode(tmp_path), b'r' + bad + b'.csv'))
    assert os.path.isfile(os.path.join(os.fsencode(tmp_path), b'r' + bad + b'.png'))
    assert 'r\\xff\\xfe.csv' in out, out[-500:]         # printed with the bytes escaped
    # an input bag and an output directory with such names
    src = os.path.join(os.fsencode(tmp_path), b'b' + bad)
    os.makedirs(src)
    for f in os.listdir(bag):                   # metadata.yaml names good.mcap: the files keep their names
        with open(os.path.join(bag, f), 'rb') as fh, open(os.path.join(src, os.fsencode(f)), 'wb') as g:
            g.write(fh.read())
    rc, out, err = _fwt(b'analyze', src, b'--out', b'o' + bad, cwd=tmp_path)
    assert rc == 0 and 'Traceback' not in err, err[-2000:]
    assert sorted(os.listdir(os.path.join(os.fsencode(tmp_path), b'o' + bad))) == [b'psd.png', b'timeseries.png']
    # recover-bag from and to such names
    cut = _unclosed(bag, os.path.join(str(tmp_path), 'c' + os.fsdecode(bad)))
    rc, out, err = _fwt(os.fsencode('recover-bag'), os.fsencode(cut), b'-o', b'rec' + bad, cwd=tmp_path)
    assert rc == 0 and 'Traceback' not in err, err[-2000:]
    assert os.path.isfile(os.path.join(os.fsencode(tmp_path), b'rec' + bad, b'metadata.yaml'))
    # paths the ROS nodes get as parameters
    before = sorted(os.listdir(tmp_path))
    for args, opt in (((b'--bag', b'bag' + bad), '--bag'), ((b'--replay-wind', src), '--replay-wind'),
                      ((b'x' + bad + b'.yaml',), 'scenario')):
        _one_line_error(_fwt(b'run', b'--duration', b'1', *args, cwd=tmp_path),
                        f'fwt run: error: {opt}:', 'is not valid UTF-8 (byte 0xff)')
    assert sorted(os.listdir(tmp_path)) == before
    # an input that is not there, named in the message with the bytes escaped
    _one_line_error(_fwt(b'gust', b'--gains', b'g' + bad + b'.json', b'--no-plot', cwd=tmp_path),
                    'g\\xff\\xfe.json')


# ---------------------------------------------------------------------------------------- 5: unbounded reads
def _bad_inputs(d, name: str, ext: str, deep: bytes, big: int):
    """{kind: path} of inputs no command may read: /dev/zero (behind a name with the right extension), a
    FIFO with no writer (an open would block), a directory, a file over the size limit (sparse: ``big`` bytes
    on disk cost nothing) and a file nested far too deeply (``deep``)."""
    os.makedirs(d, exist_ok=True)
    out = {}
    out['device'] = os.path.join(d, f'{name}-zero{ext}')
    os.symlink('/dev/zero', out['device'])
    out['fifo'] = os.path.join(d, f'{name}-fifo{ext}')
    os.mkfifo(out['fifo'])
    out['directory'] = os.path.join(d, f'{name}-dir{ext}')
    os.mkdir(out['directory'])
    out['oversized'] = os.path.join(d, f'{name}-big{ext}')
    with open(out['oversized'], 'wb') as fh:
        fh.truncate(big)
    out['deep'] = os.path.join(d, f'{name}-deep{ext}')
    with open(out['deep'], 'wb') as fh:
        fh.write(deep)
    return out


#: the clear answer expected for each kind of bad input
_SAYS = {'device': 'not a regular file', 'fifo': 'not a regular file', 'directory': 'directory',
         'oversized': 'MB', 'deep': 'nested more than'}


def test_inputs_that_are_not_sane_regular_files_are_refused(tmp_path, bag):
    """Every kind of input the command line reads gets the check the wind files had: a regular file (not
    /dev/zero, which would be read until memory runs out; not a FIFO, which would block: checked before the
    open, opened non-blocking), within a size limit, and not nested thousands of levels deep ("[" * 100000:
    a clear error, not a RecursionError).  Cases, each for /dev/zero, a FIFO, a directory, an oversized and a
    deeply nested file: the --gains results file (JSON) of gust, compare-spars and stability; the scenario,
    --platform and study --config YAML; a scenario's CSV wind file; the paper's --baseline YAML; a bag's
    metadata.yaml and storage file (analyze, compare, recover-bag, run --replay-wind); --discon-in; the run
    log of compare-spars (deep JSON)."""
    from concurrent.futures import ThreadPoolExecutor

    from fwt_config import schema
    MAX_CSV_BYTES, MAX_YAML_BYTES = schema.MAX_CSV_BYTES, schema.MAX_YAML_BYTES
    MAX_JSON_BYTES = getattr(schema, 'MAX_JSON_BYTES', 200_000_000)
    deep_json = b'[' * 100_000
    deep_yaml = b'a: ' + b'[' * 100_000 + b'\n'
    every = ('device', 'fifo', 'directory', 'oversized', 'deep')
    cases = []
    # the optimal-gains results file: every kind for gust, two for the other commands that read it
    gains = _bad_inputs(tmp_path / 'gains', 'gains', '.json', deep_json, MAX_JSON_BYTES + 1)
    cases += [(('gust', '--gains', gains[k], '--no-plot'), k) for k in every]
    cases += [(('compare-spars', '--gains', gains[k], '--no-plot', '--out', str(tmp_path / 'log.jsonl')), k)
              for k in ('fifo', 'deep')]
    cases += [(('stability', '--gains', gains[k], '--plot-dir', str(tmp_path / 'stab'), '--json'), k)
              for k in ('device', 'deep')]
    # YAML: a scenario (every kind), a platform, a study, the paper's baseline (an output too: a device,
    # FIFO or directory never passes its output check, so the two that reach the read)
    yml = _bad_inputs(tmp_path / 'yaml', 'cfg', '.yaml', deep_yaml, MAX_YAML_BYTES + 1)
    cases += [(('simulate', yml[k], '--no-plot'), k) for k in every]
    cases += [(('simulate', '--platform', yml[k], '--no-plot'), k) for k in ('fifo', 'deep')]
    cases += [(('gust', '--config', yml[k], '--no-plot'), k) for k in ('device', 'oversized')]
    cases += [(('paper', '--quick', '--baseline', yml[k]), k) for k in ('oversized', 'deep')]
    # a scenario whose wind is a CSV file of each bad kind (a CSV has no nesting)
    csvs = _bad_inputs(tmp_path / 'csv', 'wind', '.csv', b'0,16\n', MAX_CSV_BYTES + 1)
    for k in ('device', 'fifo', 'directory', 'oversized'):
        scn = tmp_path / f'scn-{k}.yaml'
        scn.write_text(f'name: x\nturbine: nrel5mw\nplatform: spar1\ncontroller: {{file: nrel5mw_oc3, kind: '
                       f'baseline, dt: 0.05}}\nduration: 1\nwind: {{type: csv, file: {csvs[k]}}}\n')
        cases.append((('simulate', str(scn), '--no-plot'), k))
    # bags: metadata.yaml of each bad kind (analyze), and for compare and the replayed wind of fwt run
    for k in every:
        b = tmp_path / 'bags' / f'meta-{k}'
        os.makedirs(b)
        os.link(os.path.join(bag, 'good.mcap'), b / 'good.mcap')
        os.rename(_bad_inputs(tmp_path / 'bagfiles' / k, 'm', '.yaml', deep_yaml, MAX_YAML_BYTES + 1)[k],
                  b / 'metadata.yaml')
        cases.append((('analyze', str(b), '--no-plot'), k))
        if k == 'fifo':
            cases += [(('compare', bag, str(b), '--no-plot'), k),
                      (('run', '--duration', '1', '--replay-wind', str(b), '--no-bag'), k)]
    # ... and the storage file a device or a FIFO (analyze the bag or the file, recover it)
    for k in ('device', 'fifo'):
        b = tmp_path / 'bags' / f'store-{k}'
        os.makedirs(b)
        with open(os.path.join(bag, 'metadata.yaml'), 'rb') as fh:
            (b / 'metadata.yaml').write_bytes(fh.read())
        os.rename(_bad_inputs(tmp_path / 'storefiles' / k, 's', '.mcap', b'', 1)[k], b / 'good.mcap')
        cases += [(('analyze', str(b), '--no-plot'), k), (('analyze', str(b / 'good.mcap'), '--no-plot'), k),
                  (('recover-bag', str(b / 'good.mcap'), '-o', str(tmp_path / f'rec-{k}')), k)]
    # the DISCON parameter file, read by the library inside the controller node
    discon = _bad_inputs(tmp_path / 'discon', 'DISCON', '.IN', b'', 10_000_001)
    cases += [(('run', '--duration', '1', '--no-bag', '--controller', 'discon', '--discon-in', discon[k]), k)
              for k in ('fifo', 'oversized')]
    # the run log compare-spars resumes (JSON lines)
    log = tmp_path / 'deep-log.jsonl'
    log.write_bytes(deep_json + b'\n')
    cases.append((('compare-spars', '--gains', 'reference', '--out', str(log), '--no-plot'),
                  'not an fwt compare-spars run log'))

    def check(case):
        args, kind = case
        try:
            _one_line_error(_fwt(*args, cwd=tmp_path, timeout=120), _SAYS.get(kind, kind))
        except (AssertionError, subprocess.TimeoutExpired) as exc:
            return f'{" ".join(map(str, args))}: {exc}'[:1500]
        return None
    with ThreadPoolExecutor(3) as pool:         # the commands mostly wait on imports
        failed = [f for f in pool.map(check, cases) if f]
    assert not failed, '\n'.join(failed)
    assert not any(n.startswith('rec-') for n in os.listdir(tmp_path))


_STAGE_SCRIPT = r'''
import json, os, sys
from fwt_studies.paper import Chain
chain = Chain({}, sys.argv[1], progress=False)
calls = []
data = chain.run('probe', {'x': 1}, lambda d: calls.append(d) or {'v': 1.5})
done = os.path.join(sys.argv[1], 'stages', 'probe', 'stage.json')
assert calls and data == {'v': 1.5}, (calls, data)
assert os.path.isfile(done) and not os.path.islink(done)
with open(done) as fh:
    assert json.load(fh)['data'] == {'v': 1.5}
print('recomputed')
'''


def test_a_bad_stage_file_of_the_paper_chain_is_recomputed(tmp_path):
    """The stage results of ``fwt paper`` (stage.json, inputs.json of each stage, read to decide on reuse) are
    inputs too: a stage whose files are /dev/zero, a FIFO or nested 100000 levels deep is computed afresh
    and its files replaced, instead of a read without end, a hang or a RecursionError."""
    for kind, make in (('device', lambda p: os.symlink('/dev/zero', p)), ('fifo', os.mkfifo),
                       ('deep', lambda p: open(p, 'w').write('[' * 100_000))):
        out = tmp_path / kind
        d = out / 'stages' / 'probe'
        os.makedirs(d)
        make(str(d / 'stage.json'))
        make(str(d / 'inputs.json'))

        def limits():
            resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))
        r = subprocess.run([sys.executable, '-c', _STAGE_SCRIPT, str(out)], capture_output=True, text=True,
                           timeout=120, preexec_fn=limits)
        assert r.returncode == 0 and r.stdout.strip() == 'recomputed', (kind, r.stdout, r.stderr[-2000:])


# ------------------------------------------------------------------------------------ 10: valid input refused
def test_bags_and_limits_the_fuzzer_found_refused_or_misstated(tmp_path, bag, monkeypatch):
    """A folder of loose .mcap files is not a bag: a new bag, an output file or a recovered bag may go below
    it (only a folder with metadata.yaml, or with the storage file a recorder names after the folder, is a
    bag, and stays refused).  A bag name the recorder would extend past NAME_MAX (its probe
    <bag>.does-not-exist adds 15 bytes) is refused before anything starts, with the limit; one within it is
    accepted.  A --transient the duration leaves no room for names the real constraint (at most the duration
    minus the 10 s record; a duration too short for any transient), not an empty range "[0, 0] s"."""
    from fwt_config.schema import ConfigError
    from fwt_studies.launcher import reserve_bag
    loose = tmp_path / 'recordings'
    loose.mkdir()
    for name in ('a.mcap', 'b.mcap', 'c.db3'):
        os.link(os.path.join(bag, 'good.mcap'), loose / name)
    # a new bag, an output file and a recovered bag below the folder: accepted
    assert reserve_bag(str(loose / 'new')) == str(loose / 'new') and os.path.isdir(loose / 'new')
    rc, out, err = _fwt('simulate', '--duration', '1', '--quiet', '--no-plot', '--output', str(loose / 'r.csv'),
                        cwd=tmp_path)
    assert rc == 0 and os.path.isfile(loose / 'r.csv'), err[-2000:]
    cut = _unclosed(bag, str(tmp_path / 'cut'))
    rc, out, err = _fwt('recover-bag', cut, '-o', str(loose / 'rec'), cwd=tmp_path)
    assert rc == 0 and os.path.isfile(loose / 'rec' / 'metadata.yaml'), err[-2000:]
    # ... a loose storage file is recovered beside itself, not as if the folder were its bag
    rc, out, err = _fwt('recover-bag', str(loose / 'a.mcap'), cwd=tmp_path)
    assert rc == 0 and os.path.isfile(loose / 'a-recovered' / 'metadata.yaml'), (out, err[-2000:])
    # inside a real bag (closed, or unclosed: <dir>/<dir>.mcap) stays refused
    for inside in (os.path.join(bag, 'sub'), os.path.join(cut, 'sub')):
        with pytest.raises(ConfigError, match='lies inside the bag directory'):
            reserve_bag(inside)
        _one_line_error(_fwt('simulate', '--duration', '1', '--output', os.path.join(inside, 'r.csv'),
                             cwd=tmp_path), 'lies inside the bag directory')
    # a bag name within NAME_MAX once the recorder's suffix is added: accepted; one beyond it: refused up front
    limit = os.pathconf(str(tmp_path), 'PC_NAME_MAX') - len('.does-not-exist')
    assert reserve_bag(str(tmp_path / ('b' * limit)))
    with pytest.raises(ConfigError, match=f'--bag: the name b+\\.\\.\\. is {limit + 1} bytes long; expected at most '
                                          f'{limit} bytes'):
        reserve_bag(str(tmp_path / ('b' * (limit + 1))))
    line = _one_line_error(_fwt('run', '--duration', '1', '--bag', 'x' * 250, cwd=tmp_path),
                           '--bag', '250 bytes long', f'at most {limit} bytes', 'does-not-exist')
    assert not (tmp_path / ('x' * 250)).exists(), line
    # --transient and --duration: the real constraint, naming the option that set each value
    line = _one_line_error(_fwt('optimize', '--duration', '600', '--transient', '595', '--out', 'o.csv',
                                cwd=tmp_path), '--transient: 595 s', 'at most 590 s', '--duration')
    assert '[0,' not in line
    for dur, tr in (('8', '0'), ('10', '5'), ('9.5', '20')):
        line = _one_line_error(_fwt('optimize', '--duration', dur, '--transient', tr, '--out', 'o.csv',
                                    cwd=tmp_path), f'--duration: the {dur} s run is too short',
                               f'at least {float(tr) + 10:g} s')
        assert '[0, 0]' not in line and '[0,' not in line
    assert not (tmp_path / 'o.csv').exists()


_WRITERS_SCRIPT = r'''
import os, sys
from fwt_config.files import OutputError
d = sys.argv[1]
big = {'x': 'y' * 20000}                               # over the 8 kB ulimit -f of this process
# the atomic writer of results, stages, baselines and reports (fwt optimize, fwt paper)
from fwt_studies.provenance import write_json_atomic
p = os.path.join(d, 'results.json')
open(p, 'w').write('{"earlier": 1}')
try:
    write_json_atomic(p, big)
    sys.exit('no error')
except OutputError as exc:
    assert 'cannot write: File too large (errno 27); the earlier file is unchanged' in str(exc), exc
assert open(p).read() == '{"earlier": 1}'
# the sweep file of fwt optimize and the run log of fwt compare-spars, appended line by line
from fwt_studies.sweep_file import SweepWriter
w = SweepWriter(os.path.join(d, 'sweep.csv'))
try:
    w.header(big)
    sys.exit('no error')
except OutputError as exc:
    assert 'File too large (errno 27); the runs already in the sweep file are kept' in str(exc), exc
from fwt_studies.comparison import RunLog
log = RunLog(os.path.join(d, 'runs.jsonl'), {'s': 1})
try:
    log.append({'model': '4dof', 'spar': 'spar1', 'seed': 1, 'kp': 0.01, 'Ti': 60.0, **big})
    sys.exit('no error')
except OutputError as exc:
    assert 'File too large (errno 27); the runs already in the log are kept' in str(exc), exc
assert not [n for n in os.listdir(d) if n.startswith('.tmp-')]
print('clean')
'''


def test_the_writers_of_optimize_and_paper_refuse_cleanly(tmp_path):
    """The writers behind ``fwt optimize`` and ``fwt paper`` under ``ulimit -f``: the atomic writer of results
    files, stages and reports raises the one-line OutputError and keeps the earlier file; the append-only
    sweep file and run log say that the runs so far are kept (a resume continues)."""
    def limits():
        resource.setrlimit(resource.RLIMIT_FSIZE, (8192, 8192))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    r = subprocess.run([sys.executable, '-c', _WRITERS_SCRIPT, str(tmp_path)], capture_output=True, text=True,
                       timeout=120, preexec_fn=limits)
    assert r.returncode == 0 and r.stdout.strip() == 'clean', (r.stdout, r.stderr[-2000:])
