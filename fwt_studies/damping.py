"""Linear hydrodynamic damping and the negatively damped surge mode (issue 8 §2; docs/model.md §7).

With quadratic Morison drag alone the closed-loop surge mode of the paper's spars is negatively
damped with the OC3 gains (the linearized drag is zero at zero mean relative velocity, and the
controller's thrust response feeds surge): after a wind step the surge grows into a limit cycle at
the surge frequency, bounded only by the quadratic drag.  A linear damping matrix, or the drag
linearized at a velocity amplitude U_a (fwt_sim.platform.equivalent_linear_damping), makes it decay.

    python -m fwt_studies.damping [--duration 8100] [--plot out/surge_limit_cycle.png]

runs the default scenario (spar 1, 16 → 17 m/s step at 100 s) for each damping case, prints the
standard deviation of surge per 1000-s window and the closed-loop surge pole of the linear model, and
writes the plot.
"""
from __future__ import annotations

import argparse
import sys

import numpy as np

KP_OC3, TI_OC3 = 0.006275604, 7.0


def cases(platform, water_density: float, amplitudes=(0.1, 0.3)):
    """(label, model overrides) of the damping cases: quadratic drag only; quadratic drag plus the
    equivalent linear damping at each U_a; the equivalent linear damping alone (C_D = 0)."""
    from fwt_sim.platform import equivalent_linear_damping
    out = [('quadratic drag only', {})]
    for ua in amplitudes:
        B = equivalent_linear_damping(platform, water_density, ua)
        out.append((f'quadratic + linear at U_a = {ua:g} m/s', {'linear_damping': B, 'linear_damping_z': 0.0}))
    for ua in amplitudes[:1]:
        B = equivalent_linear_damping(platform, water_density, ua)
        out.append((f'linear at U_a = {ua:g} m/s only (C_D = 0)',
                    {'linear_damping': B, 'linear_damping_z': 0.0, 'drag_coefficient': 0.0}))
    return out


def surge_limit_cycle(duration: float = 8100.0, scenario: str = 'default', model: str = '4dof',
                      window: float = 1000.0):
    """Run each damping case; returns rows (label, t, surge, [σ per window], surge-pole real part)."""
    from fwt_sim.model import build_model
    from fwt_sim.oppoint import operating_point
    from fwt_compose.scenario import build_controller, build_model_for, load_scenario
    from fwt_compose.simulate import run
    from .linear import closed_loop, linearize, surge_pole
    scn = load_scenario(scenario, {'duration': duration, 'variant': {'model': model}})
    base = build_model_for(scn)
    ctl = build_controller(scn)
    rows = []
    t_step = 100.0
    for label, ov in cases(base.platform, base.turbine.env['water_density']):
        m = build_model(base.turbine, base.platform, ov, model=model)
        r = run(scn, model=m)
        t, x = r['time'], r['surge']
        edges = np.arange(t_step, duration + 1e-9, window)
        sig = [float(np.std(x[(t >= a) & (t < b)])) for a, b in zip(edges[:-1], edges[1:])]
        v1 = float(r['wind'][-1])
        lin = linearize(m, ctl, v1, operating_point(m, ctl, v1))
        A, _, _ = closed_loop(lin, KP_OC3, TI_OC3, ctl.params.gain_corner_pitch)
        rows.append((label, t, x, sig, surge_pole(lin, A).real))
    return rows


def plot(rows, path: str) -> str:
    from .plots import _plt, save_figure
    plt = _plt()
    fig, ax = plt.subplots(1, 1, figsize=(9, 4))
    for label, t, x, _, re in rows:
        sel = t >= 100.0
        ax.plot(t[sel], x[sel] - np.mean(x[sel][-int(2000 / 0.05):]), lw=0.7,
                label=f'{label}: Re(surge pole) = {re:+.5f} 1/s')
    ax.set_xlabel('time [s]')
    ax.set_ylabel('surge minus its late mean [m]')
    ax.set_title('spar 1, OC3 gains, wind step 16 -> 17 m/s at 100 s: surge limit cycle (0.0085 Hz)')
    ax.legend(fontsize=8, loc='upper right')
    ax.grid(alpha=0.3)
    return save_figure(fig, path)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--duration', type=float, default=8100.0, help='s (default %(default)s)')
    ap.add_argument('--model', choices=('4dof', '9dof'), default='4dof')
    ap.add_argument('--plot', default='out/surge_limit_cycle.png')
    args = ap.parse_args(argv)
    rows = surge_limit_cycle(args.duration, model=args.model)
    print(f'surge standard deviation per 1000-s window after the step [m] ({args.model} model), and the '
          'closed-loop surge pole of the linear model at 17 m/s:')
    for label, _, _, sig, re in rows:
        print(f"  {label:45s} {' '.join(f'{s:.3f}' for s in sig)}   Re = {re:+.5f} 1/s")
    print(f'plot: {plot(rows, args.plot)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
