"""The instruction-count driver of bench_instructions.py: m control steps of the model kernels of the compiled loop
(the sensors' kinematics, the output row, the RK4 advance) at the plant's initial state of the shipped `turbulent`
scenario (spar 1, 16 m/s, Table 3 waves), each step with its own wave vectors, in one cached compiled function,
so that a process under valgrind loads it from numba's cache instead of compiling it. The counted part lies
between two system calls that nothing else here makes (getppid, getpgrp): callgrind's --zero-before /
--dump-before on them count it alone.

    python bench/_step_count.py REPO MODEL STEPS        (REPO: the checkout whose kernels are counted)

bench/_mooring_count.py imports :func:`steps` (then the importer's sys.path picks the checkout).
"""
import os
import sys

if __name__ == '__main__':
    sys.path.insert(0, os.path.abspath(sys.argv[1]))    # that checkout's packages, before any installed copy
import fwt_sim.model as fm        # first: fwt_config.jitcache points numba's cache before numba is configured
import numba
import numpy as np

from fwt_sim.borrowed import borrow as B


@numba.njit(cache=True)
def steps(m, x, p, ap, strips, w, pitch, torque, out, kin, M, work, xn):
    xb, pb, apb, wb, ob, kb, Mb, workb, xnb = B(x), B(p), B(ap), B(w), B(out), B(kin), B(M), B(work), B(xn)
    sb = (B(strips[0]), B(strips[1]), B(strips[2]), B(strips[3]), B(strips[4]), B(strips[5]))
    s = 0.0
    for k in range(m):
        fm.nacelle_motion(xb, pb, kb)
        fm.outputs_k(k * 0.05, xb, pb, apb, sb, 16.0, pitch, torque, wb[k], ob, kb)
        fm.advance_in(xb, pb, apb, sb, 0.05, 2, 16.0, 16.0, pitch, torque, wb[k], wb[k + 1], Mb, workb, xnb)
        s += ob[13] + xnb[0]
    return s


def run(model_name: str, m: int) -> float:
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import make_plant
    scn = load_scenario('turbulent', {'platform': 'spar1', 'duration': 300.0, 'variant': {'model': model_name}})
    model, _, _, plant = make_plant(scn)
    x = plant.x.copy()
    w = np.array([plant.waves.at(k) for k in range(m + 1)])
    n = x.shape[0]
    M, work, xn = np.empty((n // 2, n // 2)), np.empty(fm.work_size(n, model.strips[5][5])), np.empty(n)
    out, kin = np.empty(len(model.channels)), np.empty(fm._NK + 8 * (n // 2))
    args = (x, model.p, model.ap, model.strips, w, float(plant.pitch), float(plant.gen_torque), out, kin, M, work, xn)
    steps(0, *args)           # loads the compiled function (numba's cache) before the counted part
    os.getppid()              # callgrind --zero-before=getppid: the count starts here ...
    r = steps(m, *args)
    os.getpgrp()              # ... and --dump-before=getpgrp ends it
    return r


if __name__ == '__main__':
    print(run(sys.argv[2], int(sys.argv[3])))
