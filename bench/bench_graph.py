"""Speed of the ROS 2 node graph in lockstep, compared with the in-process run.

    .venv/bin/python bench/bench_graph.py [--duration 3600] [--scenario turbulent] [--skip-no-bag]
                                          [--controller baseline|discon|example] [--domain-id D]
    .venv/bin/python bench/bench_graph.py --view [--duration 600] [--repeat 3]   # the 3-D and live view's cost

Runs the scenario (default: the built-in default scenario, spar 1 at 16 m/s, 20 Hz control,
stretched to --duration seconds) three ways:

1. in process (fwt_compose.simulate.run);
2. node graph with the recorder (environment, controller, plant, recorder: 4 processes);
3. node graph without recording (environment, controller, plant).

and prints steps/s, real-time factor (stepping only, and including start-up), and the CPU
seconds the node processes used per step: with 2 cores, CPU/step x steps/s close to 2 means
the run is CPU bound (every process is busy), well below it means latency bound (the
plant <-> controller round trip over DDS). A last 60 s run in real-time mode (--rt-factor,
default 10x) reports the achieved pacing error.

Measured before issue 12's work (2026-12-13, 2-core VM, load average 1.7-3.0), default scenario, 1 h:
graph + recorder 1103 steps/s = 55.1x; no bag 65.0x; node CPU per step plant 0.67 ms, recorder 0.46,
controller 0.29, environment 0.11 (1.54 ms in total: CPU bound).

Measured 2026-12-15 (same 2-core VM, shared with other helpers' jobs: load average 5-6, i.e. the two
cores were oversubscribed 2.5-3x during every run), 1 h at 20 Hz = 72 000 steps, with the recorder:

    default (step wind), baseline:        1422 steps/s   71.1x (65.5x with start-up); CPU 0.82 ms/step
    turbulent (+ Table 3 waves), baseline: 1258 steps/s   62.9x; CPU 0.95 ms/step, 1.08 cores busy
    turbulent, DISCON node (ROSCO):        1210 steps/s   60.5x; CPU 1.01 ms/step
    turbulent, examples/pi_controller.py:   802 steps/s   40.1x; CPU 1.45 ms/step (its rclpy executor
                                                          and message objects: 0.54 ms/step of controller)
    turbulent, baseline, two more runs:    1388 and 1040 steps/s (69.4x, 52.0x); no bag 1521 and 1860
                                           steps/s (76.1x, 93.0x); the spread is the other jobs' load
    300 s default runs, same load: 1421-1603 steps/s (71-80x); no bag: 2062 steps/s (103x)
    node CPU per step (default, 1 h): plant 0.39 ms, controller 0.17, recorder 0.17, environment 0.09
    real time 10x (60 s, no bag): pacing error mean 1.1-2.1 ms, max 53-76 ms under this load
                                  (0.8-0.9 ms and 8-20 ms at load 1.7-3 before)

Measured 2026-12-15 16:35-16:45 UTC on the same VM with nothing else running (load average 0.5 before the
first run, 1.5-2.8 during them: the graph's own 4 processes), 1 h at 20 Hz, with the recorder:

    default, baseline, three runs:        2054, 2217, 2234 steps/s = 102.7x, 110.8x, 111.7x (median 110.8x;
                                          96-104x with start-up); CPU 0.70-0.75 ms/step, 1.45-1.47 cores busy
    turbulent (+ Table 3 waves), baseline: 2195 steps/s  109.8x (93.7x with start-up); CPU 0.81 ms/step
    turbulent, DISCON node (ROSCO):        2091 steps/s  104.5x; CPU 0.86 ms/step (controller 0.20)
    turbulent, examples/pi_controller.py:  1562 steps/s   78.1x; CPU 1.11 ms/step (controller 0.42)
    no bag: default 144.7x, turbulent 161.5x
    node CPU per step (default): plant 0.36 ms, controller 0.18, recorder 0.15, environment 0.07
    real time 10x (60 s): achieved 9.992x, pacing error mean 0.41 ms, rms 1.13 ms, max 24 ms

So the >= 80x target of issue 12 holds on an unshared machine (110x with the shipped controllers); on a
machine whose two cores other jobs oversubscribe 2.5-3x (the block above) it falls to 52-71x.

What bounds it now: CPU and the round trip together. Unshared, 0.70-0.81 ms of CPU per step keeps about 1.5 of
the 2 cores busy; the rest of each 0.45 ms step is spent waiting on the plant -> controller -> plant round
trip: two DDS hops, each a Fast DDS receive thread waking and then the node's main thread (two context
switches per hop), on cores that other processes compete for.
bench/profile_graph.py gives the per-thread breakdown. What took it there (each measured with
profile_graph.py and cProfile): pre-serialized CDR templates instead of rclpy message objects
(fwt_ros/cdr.py: 2 µs instead of 10-30 µs per message), raw subscriptions with fixed-layout reads,
the recorder draining every 20 ms instead of waking per message (its CPU 0.39 -> 0.17 ms/step), the
measurement published first and the other five step messages sent while the plant waits for the
command, no per-node /clock subscription for sim time, and RMW_FASTRTPS_PUBLICATION_MODE=SYNCHRONOUS
(1.4-1.6x by itself: rmw_fastrtps's asynchronous mode hands every sample to another thread). The bag
content is unchanged (same topics, one message per step each, bit-identical values).

The 3-D view and the live view (issue 20 items 7, 8), `--view --duration 600 --repeat 4`, 2026-12-18
07:55-08:00 UTC, with other helpers' jobs on the 2 cores (load average 14-20, i.e. 7-10x oversubscribed, so
steps/s moved by +-30 % between runs of the same case; the CPU per step is the steadier figure), medians of 4
interleaved runs of 600 s (12 000 steps), recorder CPU per step including its start-up:

    recorder without the scene (scene:=false):  441 steps/s, recorder 0.265 ms/step, all nodes 1.457 ms/step
    with the scene (the default):               398 steps/s, recorder 0.315 ms/step, all nodes 1.445 ms/step
    scene + --foxglove, a client subscribed:    329 steps/s, recorder 0.388 ms/step, all nodes 1.658 ms/step
                                                (the client received 9 900-14 900 messages per run)

Earlier in the same session, with the scene made per batch but published and decoded per message, the
recorder took 0.42 ms/step; and with the live view sending every message (97 000 per run) 0.45-0.53 ms/step.
On an idle machine the graph's CPU is 0.70-0.75 ms/step (above): the scene adds about 0.05 ms/step of
recorder CPU under this load (less idle), the live view about 0.07 ms/step more, part of it the import of
foxglove-sdk at start-up (counted in these per-step figures). Rerun on an idle machine for steps/s figures.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


def children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--scenario', default='default')
    ap.add_argument('--duration', type=float, default=3600.0)
    ap.add_argument('--skip-no-bag', action='store_true')
    ap.add_argument('--json', help='also write the figures to this JSON file')
    ap.add_argument('--controller', default='baseline', choices=('baseline', 'discon', 'example'),
                    help='baseline node, the DISCON node (ROSCO, spar file), or examples/pi_controller.py '
                    'hosted with --controller-cmd')
    ap.add_argument('--domain-id', type=int, default=None)
    ap.add_argument('--rt-factor', type=float, default=10.0,
                    help='real-time mode check: factor for a 60 s run (0 = skip; default %(default)s)')
    ap.add_argument('--view', action='store_true',
                    help='only the cost of the 3-D view and the live view: the graph with the recorder without '
                    'the scene (scene:=false), with it (the default), and with --foxglove and a WebSocket client '
                    'subscribed to every channel, --repeat times each, interleaved; medians')
    ap.add_argument('--repeat', type=int, default=3)
    args = ap.parse_args()
    if args.view:
        return bench_view(args)

    from fwt_studies.launcher import run_graph
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import run
    scn = load_scenario(args.scenario, {'duration': args.duration})
    ctl = {'controller': 'baseline'}
    if args.controller == 'discon':
        ctl = {'controller': 'discon', 'discon_in': os.path.join(ROOT, 'config', 'discon', 'DISCON_spar_floating.IN')}
    elif args.controller == 'example':
        ctl = {'controller_cmd': [sys.executable, os.path.join(ROOT, 'examples', 'pi_controller.py')]}

    n = int(round(scn.duration / scn.dt))
    out = {'controller': args.controller, 'scenario': scn.name, 'duration_s': scn.duration, 'dt_s': scn.dt, 'steps': n,
           'cpus': os.cpu_count(), 'load_avg_before': os.getloadavg()}
    t = time.perf_counter()
    run(scn)
    wall = time.perf_counter() - t
    out['in_process'] = {'wall_s': wall, 'steps_per_s': n / wall, 'rtf': scn.duration / wall}
    print(f'in-process : {n} steps in {wall:.2f} s = {n / wall:9.0f} steps/s, {scn.duration / wall:8.1f}x real time',
          flush=True)

    tmp = tempfile.mkdtemp(prefix='fwt-bench-')
    try:
        cases = [('graph+recorder', os.path.join(tmp, 'bag'))]
        if not args.skip_no_bag:
            cases.append(('graph, no bag', None))
        for label, bag in cases:
            cpu0 = children_cpu()
            g = run_graph(args.scenario, bag=bag, duration=args.duration, progress=False,
                          domain_id=args.domain_id, **ctl)
            cpu = children_cpu() - cpu0
            if g.rc != 0:
                print(f'{label}: FAILED: {g.message}')
                return 1
            res = g.result
            d = {'stepping_wall_s': res['wall'], 'total_wall_s': g.wall, 'steps_per_s': n / res['wall'],
                 'rtf': scn.duration / res['wall'], 'rtf_with_startup': scn.duration / g.wall,
                 'node_cpu_s': cpu, 'node_cpu_ms_per_step': 1e3 * cpu / n,
                 'cores_busy': cpu / g.wall,
                 'cpu_ms_per_step_by_node': {k: 1e3 * v / n for k, v in g.node_cpu.items()}}
            if bag:
                import yaml
                with open(os.path.join(bag, 'metadata.yaml'), encoding='utf-8') as fh:
                    md = yaml.safe_load(fh)['rosbag2_bagfile_information']
                size = sum(os.path.getsize(os.path.join(bag, f)) for f in os.listdir(bag))
                d.update(bag_messages=md['message_count'], bag_mb=size / 1e6)
            out[label] = d
            print(f'{label:15s}: {n / res["wall"]:7.0f} steps/s, {d["rtf"]:6.1f}x real time stepping, '
                  f'{d["rtf_with_startup"]:6.1f}x with start-up ({g.wall:.1f} s wall); node CPU '
                  f'{d["node_cpu_ms_per_step"]:.3f} ms/step, {d["cores_busy"]:.2f} cores busy'
                  + (f'; bag {d["bag_messages"]} msgs, {d["bag_mb"]:.1f} MB' if bag else ''), flush=True)
            print('                 CPU ms/step by node (incl. start-up): ' + ', '.join(
                f'{k} {v:.3f}' for k, v in d['cpu_ms_per_step_by_node'].items()), flush=True)
        if args.rt_factor > 0:
            g = run_graph(args.scenario, bag=None, duration=60.0, real_time_factor=args.rt_factor, progress=False,
                          domain_id=args.domain_id)
            if g.rc != 0:
                print(f'real time: FAILED: {g.message}')
                return 1
            pc = g.result['pacing']
            out['real_time'] = {'factor': args.rt_factor, 'sim_s': 60.0, 'stepping_wall_s': g.result['wall'],
                                'achieved_rtf': g.result['rtf'], **pc}
            print(f'real time {args.rt_factor:g}x: 60 s in {g.result["wall"]:.3f} s (achieved {g.result["rtf"]:.3f}x); '
                  f'pacing error mean {pc["mean_abs_s"] * 1e3:.3f} ms, rms {pc["rms_s"] * 1e3:.3f} ms, '
                  f'max {pc["max_abs_s"] * 1e3:.3f} ms (period {scn.dt / args.rt_factor * 1e3:.1f} ms)', flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    out['load_avg_after'] = os.getloadavg()
    print(f'load average before/after: {out["load_avg_before"]} / {out["load_avg_after"]} '
          f'(other work on the machine slows the graph down)')
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as fh:
            json.dump(out, fh, indent=2)
    return 0


class LiveClient:
    """A Foxglove WebSocket client (websockets, foxglove.sdk.v1) in a thread: subscribes to every channel and
    counts the messages it receives (what a Foxglove app connected to `fwt run --foxglove` costs the run)."""

    def __init__(self, port: int):
        import threading
        self.port, self.n, self.stop = port, 0, threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        from websockets.sync.client import connect
        while not self.stop.is_set():
            try:
                ws = connect(f'ws://127.0.0.1:{self.port}', subprotocols=['foxglove.sdk.v1'], open_timeout=2)
            except OSError:
                self.stop.wait(0.05)
                continue
            with ws:
                while not self.stop.is_set():
                    try:
                        m = ws.recv(timeout=0.2)
                    except TimeoutError:
                        continue
                    except Exception:  # noqa: BLE001 - the server closed at the end of the run
                        return
                    if isinstance(m, str):
                        j = json.loads(m)
                        if j.get('op') == 'advertise':
                            ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                                {'id': c['id'], 'channelId': c['id']} for c in j['channels']]}))
                    else:
                        self.n += 1
            return

    def close(self):
        self.stop.set()
        self.thread.join(5)


def bench_view(args) -> int:
    """Steps/s of the graph with the recorder: no scene, scene (default), scene + live view with a client."""
    import socket
    import statistics
    from fwt_studies.launcher import run_graph
    from fwt_compose.scenario import load_scenario
    scn = load_scenario(args.scenario, {'duration': args.duration})
    n = int(round(scn.duration / scn.dt))
    cases = ('no scene', 'scene', 'scene + foxglove client')
    res = {c: [] for c in cases}
    cpu = {c: [] for c in cases}
    tot = {c: [] for c in cases}
    received = []
    tmp = tempfile.mkdtemp(prefix='fwt-bench-view-')
    print(f'{scn.name}, {scn.duration:g} s = {n} steps, load average {os.getloadavg()}', flush=True)
    try:
        for rep in range(args.repeat):
            for case in cases:
                kw = {}
                client = None
                if case == 'no scene':
                    kw['recorder_params'] = {'scene': False}
                if 'foxglove' in case:
                    with socket.socket() as so:
                        so.bind(('127.0.0.1', 0))
                        port = so.getsockname()[1]
                    kw['foxglove'] = port
                    client = LiveClient(port)
                cpu0 = children_cpu()
                try:
                    g = run_graph(args.scenario, bag=os.path.join(tmp, f'{rep}-{len(res[case])}-{cases.index(case)}'),
                                  duration=args.duration, progress=False, domain_id=args.domain_id, **kw)
                finally:
                    if client:
                        client.close()
                        received.append(client.n)
                if g.rc != 0:
                    print(f'{case}: FAILED: {g.message}')
                    return 1
                sps = n / g.result['wall']
                res[case].append(sps)
                cpu[case].append(g.node_cpu.get('recorder', 0.0) * 1e3 / n)
                tot[case].append(sum(g.node_cpu.values()) * 1e3 / n)
                print(f'  run {rep + 1} {case:24s}: {sps:7.0f} steps/s, recorder CPU {cpu[case][-1]:.3f} ms/step, '
                      f'all nodes {tot[case][-1]:.3f} ms/step (start-up included)'
                      + (f', client received {client.n} messages' if client else ''), flush=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    base = statistics.median(res['no scene'])
    for case in cases:
        m = statistics.median(res[case])
        print(f'{case:24s}: median {m:7.0f} steps/s ({m / base - 1:+.1%} against no scene), recorder CPU '
              f'{statistics.median(cpu[case]):.3f} ms/step, all nodes {statistics.median(tot[case]):.3f} ms/step')
    m_s, m_f = statistics.median(res['scene']), statistics.median(res['scene + foxglove client'])
    print(f'live view against the scene alone: {m_f / m_s - 1:+.1%}; load average {os.getloadavg()}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
