"""Load (or, on a cold cache, compile once) every compiled kernel the suite and the node processes use.

Run by conftest.py before the tests start, in one process: numba's on-disk cache is keyed on fwt's sources
(fwt_config/jitcache.py), so after any source change the first process to need a kernel compiles it. In a
ROS test that first process is a node, whose start-up time-out (30 s) a compilation can exceed on a loaded
machine; compiled here once, every node and pytest worker then loads the cached code in about a second.
usage: python warm_kernels.py
"""
import time

from fwt_compose.scenario import load_scenario
from fwt_compose.simulate import run

t0 = time.perf_counter()
for model in ('4dof', '9dof'):
    for engine in ('compiled', 'stepwise'):
        scn = load_scenario('turbulent', {'duration': 1.0, 'variant': {'model': model},
                                          'wind': {'duration': 61.0}})
        run(scn, engine=engine)
print(f'compiled kernels ready in {time.perf_counter() - t0:.1f} s')
