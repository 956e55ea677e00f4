"""Hosted controllers (issue 16, item 8): a controller command that exits at once, a controller command that
leaves child processes behind, warnings in a node log, a DISCON library that crashes. Real processes: `fwt run`
(or run_graph) with real nodes over DDS on loopback, on a private domain; a tiny DISCON library compiled here
with gcc."""
from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

from fwt_ros.bag import read_bag
from ros_helpers import HERE, domain_id, read, rogue_cmd, write_scenario

ROOT = os.path.dirname(HERE)
EXAMPLE = os.path.join(ROOT, 'examples', 'pi_controller.py')
SPAR_IN = os.path.join(ROOT, 'config', 'discon', 'DISCON_spar_floating.IN')


def _graph(tmp_path, **kw):
    from fwt_studies.launcher import run_graph
    return run_graph(kw.pop('scn'), bag=str(tmp_path / 'bag'), domain_id=domain_id(), progress=False,
                     log_dir=str(tmp_path / 'logs'), **kw)


def _fwt(*args, timeout=240):
    return subprocess.run([sys.executable, '-m', 'fwt_cli.main', *args], capture_output=True, text=True,
                          timeout=timeout)


# --- (i) a controller command that ends before the run started ---------------------------------------------

@pytest.mark.parametrize('code, said', [(0, ''), (3, 'error: cannot open gains.yaml')])
def test_controller_command_that_exits_at_once(tmp_path, code, said):
    """A --controller-cmd that exits at once (code 0, or code 3 with a line on stderr) is reported at once, with
    its exit code and that it ended before publishing: well inside the 60 s start-up time-out (before, code 0
    was the plant's 'no publisher on /fwt/command' after the whole time-out). The bag is still closed."""
    scn = write_scenario(tmp_path, duration=5.0)
    cmd = [sys.executable, '-c', f'import sys; print({said!r}, file=sys.stderr) if {said!r} else None; '
                                 f'sys.exit({code})']
    t0 = time.monotonic()
    r = _graph(tmp_path, scn=scn, controller_cmd=cmd, startup_timeout=60.0)
    took = time.monotonic() - t0
    assert (r.rc, r.state) == (1, 'failed'), r.message
    assert r.message.startswith(f'controller exited with code {code} before publishing on /fwt/command'), r.message
    assert said in r.message
    # start-up of the other nodes (a few s, more on a loaded machine) plus the 2 s grace, far below 60 s
    assert took < 40.0, took
    assert r.node_rc['controller'] == code and all(c is not None for c in r.node_rc.values())
    assert r.bag_state in ('closed', 'none')


# --- (ii) children of a controller command ------------------------------------------------------------------

def _alive(pid: int) -> bool:
    try:
        with open(f'/proc/{pid}/stat', encoding='ascii') as fh:
            return fh.read().rsplit(')', 1)[1].split()[0] not in ('Z', 'X')
    except OSError:
        return False


@pytest.mark.parametrize('how', ['sh_background_ignoring_sigterm', 'python_subprocess'])
def test_controller_command_children_are_stopped(tmp_path, how):
    """The controller command runs the worked example but first starts a child that would outlive it: `sh -c
    '(trap "" TERM; exec sleep 1000) & exec python EXAMPLE'` (a background job that ignores SIGTERM: it needs
    the SIGKILL after the grace period) or a Python controller that starts `sleep 1000` with subprocess. The run
    is done, and when run_graph returns the child is gone (before, it outlived `fwt run`); the summary warns
    that the controller's process group still had that process after the controller exited."""
    scn = write_scenario(tmp_path, duration=2.0)
    pidfile = tmp_path / 'child.pid'
    if how.startswith('sh'):
        cmd = ['sh', '-c', f'(trap "" TERM; exec sleep 1000) & echo $! > {pidfile}; exec "$0" "$@"',
               sys.executable, EXAMPLE]
    else:
        cmd = [sys.executable, '-c',
               'import runpy, subprocess, sys\n'
               f"p = subprocess.Popen(['sleep', '1000']); open({str(pidfile)!r}, 'w').write(str(p.pid))\n"
               f'sys.argv = [{EXAMPLE!r}] + sys.argv[1:]\n'
               f"runpy.run_path({EXAMPLE!r}, run_name='__main__')\n"]
    child = None
    try:
        r = _graph(tmp_path, scn=scn, controller_cmd=cmd)
        child = int(pidfile.read_text().strip())
        assert (r.rc, r.state) == (0, 'done'), r.message
        assert not _alive(child), f'the controller command\'s child {child} outlived the run'
        assert any(w.startswith('controller: 1 process(es) it started') and str(child) in w for w in r.warnings), \
            r.warnings
        assert read_bag(tmp_path / 'bag').counts['/fwt/outputs'] == 41
    finally:
        if child is not None and _alive(child):
            os.kill(child, signal.SIGKILL)         # the child this test started (only if the launcher did not)


# --- (iii) warnings in a node log -----------------------------------------------------------------------

@pytest.mark.parametrize('who', ['plant', 'controller'])
def test_node_log_warnings_are_shown_and_logs_kept(tmp_path, who):
    """A warning in a node log is in `fwt run`'s summary and the logs are kept (docs/interfaces.md: kept when a
    run warns), without --keep-logs: the plant's warning for a second, different command for one step (the
    rogue controller answers every stamp twice), and a hosted controller's own rclpy warning (the worked example
    behind a logger call). The run is still done (exit 0)."""
    scn = write_scenario(tmp_path, duration=2.0)
    if who == 'plant':
        cmd = ' '.join(rogue_cmd('twice', 0))
        want = 'warning: plant: /fwt/command: a second, different command stamped t = '
    else:
        cmd = (f'{sys.executable} -c "import rclpy.logging, runpy, sys; rclpy.logging.get_logger(\'pi\').warning('
               f'\'gain table older than the scenario\'); sys.argv = [\'{EXAMPLE}\'] + sys.argv[1:]; '
               f'runpy.run_path(\'{EXAMPLE}\', run_name=\'__main__\')"')
        want = 'warning: controller: gain table older than the scenario'
    r = _fwt('run', scn, '--bag', str(tmp_path / 'bag'), '--domain-id', str(domain_id()), '--quiet',
             '--controller-cmd', cmd)
    assert r.returncode == 0 and 'run: done' in r.stdout, r.stdout + r.stderr
    assert want in r.stdout, r.stdout
    assert r.stdout.count(want) == 1
    logs = [ln.split('node logs: ', 1)[1].strip() for ln in r.stdout.splitlines() if 'node logs: ' in ln]
    assert len(logs) == 1, r.stdout
    try:
        log = read(os.path.join(logs[0], f'{who}.log'))
        assert '[WARN]' in log and want.split(': ', 2)[2] in log, log
    finally:
        shutil.rmtree(logs[0], ignore_errors=True)


# --- (iv) a DISCON library that crashes -------------------------------------------------------------------

TINY_DISCON = r"""
#include <stddef.h>
#include <string.h>
/* Bladed-style DISCON (fwt_controller/discon.py): holds the measured pitch and torque; dereferences NULL at
   the first call with time >= CRASH_AT s. WARN: aviFAIL = 1 (a warning) with a message at the first call. */
void DISCON(float *avrSWAP, int *aviFAIL, const char *accINFILE, const char *avcOUTNAME, char *avcMSG) {
    static int calls = 0;
    if (avrSWAP[1] >= CRASH_AT) { volatile int *p = NULL; *p = 1; }
    avrSWAP[44] = avrSWAP[3];
    avrSWAP[46] = avrSWAP[22];
#ifdef WARN
    if (calls == 0) { *aviFAIL = 1; strcpy(avcMSG, "tiny DISCON: demo warning"); }
#endif
    calls++;
}
"""


def _tiny_discon(tmp_path, name, *defines):
    if shutil.which('gcc') is None:
        pytest.skip('gcc is not installed')
    src = tmp_path / 'tiny_discon.c'
    src.write_text(TINY_DISCON)
    lib = tmp_path / f'{name}.so'
    subprocess.run(['gcc', '-shared', '-fPIC', '-O0', *[f'-D{d}' for d in defines], '-o', str(lib), str(src)],
                   check=True, capture_output=True, timeout=60)
    return str(lib)


@pytest.mark.parametrize('crash_at, steps', [(0.0, 0), (0.5, 10)])
def test_crashing_discon_library_is_named(tmp_path, crash_at, steps):
    """A DISCON library that dereferences NULL (at its first call, or at t = 0.5 s) kills the controller_discon
    node with SIGSEGV; `fwt run` names the signal and the --discon-lib path, and that the crash was inside a
    DISCON call (Python's fault handler left the stack in the node's log). The bag is closed with the steps
    before the crash (0, or t = 0 ... 0.45 s at dt = 0.05 s)."""
    scn = write_scenario(tmp_path, duration=2.0)
    lib = _tiny_discon(tmp_path, 'crash', f'CRASH_AT={crash_at}f')
    r = _graph(tmp_path, scn=scn, controller='discon', discon_lib=lib, discon_in=SPAR_IN)
    assert r.rc == 1 and r.message.startswith('controller killed by signal 11 (SIGSEGV)'), r.message
    assert f'the DISCON library {lib} (--discon-lib) crashed in a DISCON call' in r.message, r.message
    assert r.bag_state == 'closed'
    assert read_bag(tmp_path / 'bag').counts['/fwt/outputs'] == steps


def test_discon_library_warning_is_shown(tmp_path):
    """A DISCON library's warning (aviFAIL = 1 with a message) is a warning of the run, shown in its result,
    with the logs kept; the run is done."""
    scn = write_scenario(tmp_path, duration=1.0)
    lib = _tiny_discon(tmp_path, 'warn', 'CRASH_AT=1e9f', 'WARN')
    r = _graph(tmp_path, scn=scn, controller='discon', discon_lib=lib, discon_in=SPAR_IN)
    assert (r.rc, r.state) == (0, 'done'), r.message
    assert any(w.startswith('controller: ') and 'tiny DISCON: demo warning' in w for w in r.warnings), r.warnings
