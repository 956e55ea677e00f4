"""The (k_p, T_i) stability boundary of the linear closed loop (issue 16 §2): modes followed by continuity,
cross-checked by the sign of the rightmost real part of the closed-loop eigenvalues."""

import math

import numpy as np
import pytest
from scipy.optimize import brentq

from fwt_studies.linear import boundary_crossings, closed_loop, linearize, stability_boundary

THETA_K = 0.1099965


def _rightmost_crossing(lin, Ti, schedule='paper'):
    """An independent look at where the loop loses stability: the largest real part of all closed-loop
    eigenvalues but the slow drift modes (|Im λ| < 0.1 rad/s, half the combi frequency: surge is
    negatively damped in closed loop with quadratic drag alone, issue 8 §2), scanned on a fine k_p grid
    from 1e-4 s and refined by brentq (xtol 1e-10 s)."""
    def right(kp):
        w = np.linalg.eigvals(closed_loop(lin, kp, Ti, THETA_K, schedule)[0])
        return float(np.max(w.real[(np.abs(w.imag) >= 0.1) | (np.abs(w.imag) < 1e-9)]))
    grid = np.linspace(1e-4, 0.2, 2001)
    vals = [right(k) for k in grid]
    for a, b, fa, fb in zip(grid, grid[1:], vals, vals[1:]):
        if fa < 0.0 <= fb:
            return brentq(right, a, b, xtol=1e-10), right
    return math.nan, right


@pytest.fixture(scope='module')
def oc3(turbine, oc3_controller):
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    p = load_platform('oc3_hywind', turbine)
    return {m: linearize(build_model(turbine, p, model=m), oc3_controller, 16.0) for m in ('4dof', '9dof')}


def test_oc3_boundary_at_Ti_55_is_where_the_loop_loses_stability(oc3):
    """OC3-Hywind at 16 m/s, T_i = 55 s: the 9-DOF loop loses stability at k_p = 0.059296 s, the 4-DOF one at
    0.032632 s (before the fix the 9-DOF boundary was NaN: the frequency tracker followed the mode that stays
    stable).  Each equals the independent rightmost-real-part crossing to 1e-8 s (two brentq roots of the
    same function with xtol 1e-10 s), the loop is stable 1 % below it and unstable 1 % above.  The values
    are held to 1e-4 relative: the central-difference linearization moves the eigenvalues by ~1e-7
    relative, which shifts k_p by < 1e-5 relative (dRe λ/dk_p ≈ 0.05 1/s²); brentq adds 2e-9."""
    expected = {'9dof': 0.059296, '4dof': 0.032632}
    for m in ('9dof', '4dof'):
        lin = oc3[m]
        (Ti, kp), = stability_boundary(lin, [55.0], THETA_K)
        assert Ti == 55.0 and kp == pytest.approx(expected[m], rel=1e-4), (m, kp)
        ref, right = _rightmost_crossing(lin, 55.0)
        assert abs(kp - ref) < 1e-8, (m, kp, ref)
        assert right(0.99 * kp) < 0.0 < right(1.01 * kp), m
        c = boundary_crossings(lin, 55.0, THETA_K)
        assert abs(c['rightmost'] - kp) < 1e-8, m
    # the crossing branch of the 9-DOF model starts as the open-loop heave mode (0.204 rad/s, next to the
    # combi mode's 0.200 rad/s); the branch that starts as the combi mode stays stable (docs/model.md §6)
    c = boundary_crossings(oc3['9dof'], 55.0, THETA_K)
    assert c['mode'] == 'heave' and math.isnan(c['combi'])
    assert boundary_crossings(oc3['4dof'], 55.0, THETA_K)['mode'] == 'combi'


def test_spar2_discon_boundary_at_small_Ti_is_not_the_drivetrain_pole(models, oc3_controller):
    """Spar 2, DISCON schedule, T_i = 5 s: the loop loses stability at k_p = 0.010087 s (the independent
    rightmost crossing, to 1e-8 s).  The old tracker took the complex eigenvalue nearest the open-loop
    combi frequency, which below k_p = 0.0111 s is the drivetrain pair (-0.21 + 0.084j, |λ| = 0.23 rad/s),
    and put the boundary at the jump to the combi pole, 0.011114 s, a gain that is 10 % beyond the
    boundary (the optimize stage took it as a candidate ON the boundary)."""
    lin = linearize(models['spar2'], oc3_controller, 16.0)
    (_, kp), = stability_boundary(lin, [5.0], THETA_K, schedule='discon')
    ref, right = _rightmost_crossing(lin, 5.0, 'discon')
    assert abs(kp - ref) < 1e-8 and kp == pytest.approx(0.010087, rel=1e-4), (kp, ref)
    assert right(0.99 * kp) < 0.0 < right(1.01 * kp)
