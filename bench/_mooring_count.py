"""The instruction-count driver of bench_mooring.py --callgrind: m control steps of the model kernels alone
(sensors' kinematics, the output row, the RK4 advance), each from the plant's initial state with the step's own
wave vectors (the state is not carried on: without the controller a held command drifts, the two platforms
then take different paths through data-dependent code, such as libm's sin and cos of the growing azimuth, and
the counts differ by more than the lines cost: carried on, the catenary counted 7,000 fewer instructions per
step than the linear mooring), one cached compiled function, so
that a process under valgrind loads it from numba's cache instead of compiling it (which takes minutes there).
The counted part lies between two system calls that nothing else here makes (getppid, getpgrp): callgrind's
--zero-before / --dump-before on them count it alone.

    python bench/_mooring_count.py PREPARED.npz PLATFORM STEPS
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))   # this checkout's packages
import fwt_sim.model as fm        # first: fwt_config.jitcache points numba's cache before numba is configured
import numpy as np

from _step_count import steps     # the same counted steps as bench_instructions.py (this directory is sys.path[0])


def run(prepared: str, platform: str, m: int) -> float:
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    d = np.load(prepared)
    tb = load_turbine('nrel5mw')
    model = fm.build_model(tb, load_platform(platform, tb), model='9dof')
    x = d[platform + '/x'].copy()
    w = d[platform + '/w']
    pitch, torque = d[platform + '/cmd']
    n = x.shape[0]
    M, work, xn = np.empty((n // 2, n // 2)), np.empty(fm.work_size(n, model.strips[5][5])), np.empty(n)
    out, kin = np.empty(len(model.channels)), np.empty(fm._NK + 8 * (n // 2))
    args = (x, model.p, model.ap, model.strips, w, float(pitch), float(torque), out, kin, M, work, xn)
    steps(0, *args)           # loads the compiled function (numba's cache) before the counted part
    os.getppid()              # callgrind --zero-before=getppid: the count starts here ...
    r = steps(m, *args)
    os.getpgrp()              # ... and --dump-before=getpgrp ends it
    return r


if __name__ == '__main__':
    print(run(sys.argv[1], sys.argv[2], int(sys.argv[3])))
