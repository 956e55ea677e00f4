"""DISCON parameter files the library would run on silently or die on (issue 16.8, 16.9), ROSCO's own
fatal errors and its LoggingLevel files. ROSCO 2.10.6 (the rosco wheel) hosted by the controller_discon
node; graph runs are real nodes in separate processes (fwt run / run_graph)."""
from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from ros_helpers import HERE, domain_id, read, start_node, stop_all, write_scenario

ROOT = os.path.dirname(HERE)
SPAR_IN = os.path.join(ROOT, 'config', 'discon', 'DISCON_spar.IN')
ROTOR = os.path.join(ROOT, 'config', 'rotor')


def _spar_text() -> str:
    """DISCON_spar.IN with its performance table named by absolute path (the copies live elsewhere)."""
    with open(SPAR_IN, encoding='utf-8') as fh:
        return fh.read().replace('"../rotor/', f'"{ROTOR}/')


def _set(text: str, key: str, value: str) -> str:
    """The file with the values of entry ``key`` replaced by ``value``."""
    out, n = re.subn(rf'^[^!\n]*(!\s*{key}\b)', lambda m: f'{value:<20}{m.group(1)}', text, flags=re.M)
    assert n == 1, key
    return out


def _line_of(text: str, key: str) -> int:
    return next(i for i, ln in enumerate(text.splitlines(), 1) if re.search(rf'!\s*{key}\b', ln))


def _cut(text: str, frac: float) -> str:
    return text[:int(len(text) * frac)]


#: (case, file text, what the one error line must hold besides the file name); each of these ran to
#: "done" (NaN, inf, cut short at 85 % or 95 %), or killed the controller with a Fortran runtime error
#: on ROSCO's stdout (a missing table file), before the checks
def _cases():
    t = _spar_text()
    return [
        ('nan gain', _set(t, 'PC_RefSpd', 'NaN'), f"line {_line_of(t, 'PC_RefSpd')} (PC_RefSpd): value 'NaN' is not a finite number"),
        ('inf in a table', _set(t, 'PC_GS_KP', '-0.01 inf -0.005'),
         f"line {_line_of(t, 'PC_GS_KP')} (PC_GS_KP): value 'inf' is not a finite number"),
        ('overflow', _set(t, 'VS_RtTq', '1e999'), f"line {_line_of(t, 'VS_RtTq')} (VS_RtTq): value '1e999' is not a finite number"),
        ('cut at 95 %', _cut(t, 0.95), 'cut short? its entries stop at line'),
        ('cut at 85 %', _cut(t, 0.85), 'cut short? its entries stop at line'),
        ('cut after 4 entries', _cut(t, 0.03), "cut short? its entries stop at line 10 (Echo); ROSCO's entries "
                                                "from F_LPFType on (191 of 195) are missing"),
        ('cut to the header', '\n'.join(t.splitlines()[:5]) + '\n', "none of ROSCO's 195 entries"),
        ('missing Cp table', _set(t, 'PerfFileName', '"no_such_Cp_Ct_Cq.txt"'),
         f"line {_line_of(t, 'PerfFileName')} (PerfFileName): ") ,
        ('missing open-loop file', _set(_set(t, 'OL_Mode', '1'), 'OL_Filename', '"no_such_open_loop.dat"'),
         f"line {_line_of(t, 'OL_Filename')} (OL_Filename): "),
    ]


CASES = _cases()


@pytest.mark.parametrize('case', range(len(CASES)), ids=[c[0] for c in CASES])
def test_parameter_file_checked_before_the_run(tmp_path, case):
    """`fwt run --controller discon --discon-in BAD`: exit code 2 and one line naming the option, the file, the
    line and entry and the problem, before any node starts (no traceback, no bag); the missing tables also
    name the file ROSCO would have opened."""
    _name, text, want = CASES[case]
    bad = tmp_path / 'bad.IN'
    bad.write_text(text)
    scn = write_scenario(tmp_path, duration=2.0)
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'run', scn, '--bag', str(tmp_path / 'bag'),
                        '--controller', 'discon', '--discon-in', str(bad)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 2, r.stdout + r.stderr
    assert f'--discon-in: {bad}' in r.stderr and want in r.stderr, r.stderr
    assert 'Traceback' not in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr
    assert not (tmp_path / 'bag').exists()
    if 'missing' in _name:
        assert f'{tmp_path}/no_such_' in r.stderr and 'no such file' in r.stderr


def test_node_checks_the_file_too(tmp_path):
    """The controller_discon node started by hand (no fwt run in front) refuses the NaN and the missing-table
    files the same way: exit code 2, the line in its log, ROSCO never called (no Fortran runtime error)."""
    from fwt_studies.graph_spec import ros_env
    env = ros_env(domain_id(), str(tmp_path / 'log'))
    scn = write_scenario(tmp_path, duration=2.0)
    for i in (0, 6):
        _name, text, want = CASES[i]
        bad = tmp_path / f'bad{i}.IN'
        bad.write_text(text)
        p, log = start_node('controller_discon', env, {'scenario': scn, 'discon_in': str(bad),
                                                       'work_dir': str(tmp_path / 'work')}, tmp=tmp_path,
                            log_name=f'discon{i}')
        try:
            assert p.wait(120) == 2, read(log)
        finally:
            stop_all([p])
        out = read(log)
        assert want in out and str(bad) in out, out
        assert 'Fortran runtime error' not in out and 'Traceback' not in out


def _graph(tmp_path, scn, infile):
    from fwt_studies.launcher import run_graph
    return run_graph(scn, bag=str(tmp_path / 'bag'), domain_id=domain_id(), progress=False,
                     log_dir=str(tmp_path / 'logs'), controller='discon', discon_in=str(infile))


def test_rosco_fatal_error_is_the_message(tmp_path):
    """A performance table cut short: ROSCO itself refuses it (aviFAIL < 0). The run fails with ROSCO's own
    avcMSG text (naming the table and the Cp matrix), blanks of Fortran's fixed-length parts collapsed."""
    cp = tmp_path / 'Cp_short.txt'
    with open(os.path.join(ROTOR, 'Cp_Ct_Cq.NREL5MW.txt'), encoding='utf-8') as fh:
        cp.write_text(fh.read()[:20000])
    bad = tmp_path / 'short_table.IN'
    bad.write_text(_set(_spar_text(), 'PerfFileName', f'"{cp}"'))
    scn = write_scenario(tmp_path, duration=2.0)
    r = _graph(tmp_path, scn, bad)
    assert r.rc == 1 and r.message.startswith('controller exited with code 1'), r.message
    assert f'Error reading {cp} Cp table' in r.message and 'Please check formatting' in r.message, r.message
    assert '  ' not in r.message.split('DISCON library', 1)[1]


@pytest.mark.parametrize('level', [1, 2, 3])
def test_rosco_logging_levels(tmp_path, level):
    """ROSCO LoggingLevel 1-3 (failed at 2 and 3 with 'File already opened in another unit'): the run is done
    and ROSCO's files are <run logs>/discon/<stem>.RO.dbg (1), + .RO.dbg2 (2), + .RO.dbg3 (3), one row per
    control step (2 s at 0.05 s: 41 steps, t = 0 .. 2 s), kept after a successful run; nothing else there."""
    f = tmp_path / 'logged.IN'
    f.write_text(_set(_spar_text(), 'LoggingLevel', str(level)))
    scn = write_scenario(tmp_path, duration=2.0)
    r = _graph(tmp_path, scn, f)
    assert r.rc == 0 and r.state == 'done', (r.message, {k: read(v)[-1500:] for k, v in r.logs.items()})
    work = tmp_path / 'logs' / 'discon'
    want = ['logged.RO.dbg', 'logged.RO.dbg2', 'logged.RO.dbg3'][:level]
    assert sorted(os.listdir(work)) == want
    for name in want:
        rows = [ln.split() for ln in read(work / name).splitlines() if re.match(r'\s*-?[0-9.]+\s', ln)]
        times = [float(r[0]) for r in rows]
        assert len(rows) == 41 and times[0] == pytest.approx(0.0) and times[-1] == pytest.approx(2.0, abs=1e-6), \
            (name, len(rows), times[:2], times[-2:])
    assert 'DISCON library files: ' + str(work / 'logged.RO.dbg') in read(r.logs['controller'])
