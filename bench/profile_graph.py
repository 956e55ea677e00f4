"""Where the node graph's time goes: CPU per step of every thread of every node process, while stepping.

    .venv/bin/python bench/profile_graph.py [--duration 600] [--no-bag] [--controller baseline|discon|example]
                                            [--domain-id D]

Samples /proc/<pid>/task/*/stat of the graph's processes every 0.1 s, from the plant's first PROGRESS
line to the end, and prints ms of CPU per control step by process and by thread: ``python*`` is the
node's main thread (Python, rclpy calls, and Fast DDS sending: publishing is synchronous), ``dds.shm.*``
the Fast DDS shared-memory receive thread, ``dds.ev.*`` its event thread (heartbeats, acks).

Measured 2026-12-15 on the 2-core machine shared with other work (load average 3-6), 600 s of the
default scenario at 20 Hz with the recorder (the steps are counted over the whole run, the CPU over
the stepping window):

    before (rclpy message objects, asynchronous publishing, recorder woken per message):
      1229 steps/s; plant 0.562 ms/step (main 0.459), recorder 0.388 (main 0.279), controller 0.235,
      environment 0.083; total 1.27 ms/step
    after (CDR templates, raw subscriptions, recorder draining every 20 ms, measurement first):
      982 steps/s with asynchronous publishing, total 0.82 ms/step: latency bound, not CPU bound;
      plant 0.398 (main 0.308), controller 0.176, recorder 0.163, environment 0.086
    plus RMW_FASTRTPS_PUBLICATION_MODE=SYNCHRONOUS: 1421-1603 steps/s (300 s runs): see bench_graph.py

Messages per step: the plant publishes 6 (measurement, clock, state, outputs, rotor and tower-base
loads), the controller 1, the environment 1 (ahead): 16 deliveries per step with the recorder
(measurement, command and wind reach two readers), 6 without. cProfile of the plant (same run): the
six rclpy publish calls take 60-120 µs of wall time each under asynchronous publishing; the CPU of the
step itself (Plant.measure/record/step, about 15 µs) is small beside the messaging.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
CLK = os.sysconf('SC_CLK_TCK')


def children():
    me, out = os.getpid(), []
    for p in os.listdir('/proc'):
        if p.isdigit():
            try:
                if int(open(f'/proc/{p}/stat').read().rsplit(')', 1)[1].split()[1]) == me:
                    out.append(int(p))
            except (OSError, ValueError):
                pass
    return out


def threads(pid):
    res = {}
    try:
        for t in os.listdir(f'/proc/{pid}/task'):
            try:
                raw = open(f'/proc/{pid}/task/{t}/stat').read()
                f = raw.rsplit(')', 1)[1].split()
                res[(raw[raw.index('(') + 1:raw.rindex(')')], t)] = (int(f[11]) + int(f[12])) / CLK
            except OSError:
                pass
    except OSError:
        pass
    return res


def cmdname(pid):
    try:
        c = open(f'/proc/{pid}/cmdline').read().split('\0')
    except OSError:
        return '?'
    for x in c:
        if 'fwt_ros.' in x:
            return x.split('fwt_ros.')[1].split()[0]
    return os.path.basename(' '.join(c).split()[-1] if c else '?')


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--duration', type=float, default=600.0)
    ap.add_argument('--scenario', default='default')
    ap.add_argument('--no-bag', action='store_true')
    ap.add_argument('--controller', default='baseline', choices=('baseline', 'discon', 'example'))
    ap.add_argument('--domain-id', type=int, default=None)
    args = ap.parse_args()
    from fwt_studies.launcher import run_graph
    last, start, names, stop = {}, {}, {}, []
    logd = tempfile.mkdtemp(prefix='fwt-prof-')

    def sampler():
        started = False
        while not stop:
            for pid in children():
                names.setdefault(pid, cmdname(pid))
                for k, v in threads(pid).items():
                    last[(pid,) + k] = v
            if not started:
                try:
                    if 'PROGRESS' in open(os.path.join(logd, 'plant.log')).read():
                        started = True
                        start.update(last)
                except OSError:
                    pass
            time.sleep(0.1)
    th = threading.Thread(target=sampler, daemon=True)
    th.start()
    ctl = {}
    if args.controller == 'discon':
        ctl = {'controller': 'discon', 'discon_in': os.path.join(ROOT, 'config', 'discon', 'DISCON_spar_floating.IN')}
    elif args.controller == 'example':
        ctl = {'controller_cmd': [sys.executable, os.path.join(ROOT, 'examples', 'pi_controller.py')]}
    bag = None if args.no_bag else os.path.join(logd, 'bag')
    r = run_graph(args.scenario, bag=bag, duration=args.duration, progress=False, domain_id=args.domain_id,
                  keep_logs=True, log_dir=logd, **ctl)
    stop.append(1)
    th.join()
    res = r.result
    n = max(res.get('steps', 0), 1)
    print(f'rc {r.rc} {r.message} steps {n} in {res.get("wall", 0):.2f} s = {n / max(res.get("wall", 1e-9), 1e-9):.0f} '
          f'steps/s ({res.get("rtf", 0):.1f}x real time), domain {r.domain_id}')
    by = {}
    for (pid, name, tid), v in last.items():
        by.setdefault(pid, []).append((name + ('*' if str(pid) == tid else ''), v - start.get((pid, name, tid), 0.0)))
    tot = 0.0
    for pid, lst in by.items():
        s = sum(d for _, d in lst)
        tot += s
        lst.sort(key=lambda x: -x[1])
        print(f'{names[pid]:18s} {1e3 * s / n:.3f} ms/step: ' + ', '.join(
            f'{a} {1e3 * b / n:.3f}' for a, b in lst if b > 0.005 * n / 1000))
    print(f'total {1e3 * tot / n:.3f} ms of CPU per step')
    return r.rc


if __name__ == '__main__':
    sys.exit(main())
