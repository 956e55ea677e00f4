"""``fwt linearize`` and ``fwt stability``: the paper's linear controller-design stage."""
from __future__ import annotations

import json
import math

import numpy as np


from fwt_studies.paper_data import linear_reference

PAPER = linear_reference()  # Table 2 and text of Sandner et al. 2014, from config/paper/sandner2014.yaml


def _setup(platform, wind, controller='nrel5mw_oc3', interpolation=None, added_mass=None, model=None):
    from fwt_controller.baseline import BaselineController, load_controller_params
    from fwt_studies.linear import linearize
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_config.schema import resolve_named
    from fwt_sim.turbine import load_turbine
    turbine = load_turbine('nrel5mw', interpolation)
    mdl = build_model(turbine, load_platform(platform, turbine, added_mass), model=model or '4dof')
    ctl = BaselineController(load_controller_params(resolve_named(controller, 'controller',
                                                                  'controller')))
    return mdl, ctl, linearize(mdl, ctl, wind)


def linear_report(platform: str, wind: float, interpolation=None, added_mass=None, model=None,
                  kp: float = 0.006275604, Ti: float = 7.0) -> dict:
    """Modes, wind→x_t,isys poles and zeros, the RHP zero and the surge pole of one platform.

    The surge pole is given in open loop and with the PI closed at (kp, Ti) (default: the OC3 gains):
    with quadratic Morison drag alone its real part is positive in closed loop (issue 8 §2)."""
    import control
    from fwt_studies.linear import closed_loop, lin_modes, surge_pole
    model, ctl, lin = _setup(platform, wind, interpolation=interpolation, added_mass=added_mass, model=model)
    g = lin.ss(['wind'], ['tower_top_abs'])
    zeros = control.zeros(g)
    poles = control.poles(g)
    # The loop the PI closes: blade pitch -> rotor speed. Its zeros are the open-loop zeros of
    # Fig. 6; the pair in the right half plane near the combi mode is the floating-turbine problem.
    loop_zeros = control.zeros(lin.ss(['blade_pitch'], ['rotor_speed']))
    modes = [dict(name=m.name, eigenvalue=[m.eigenvalue.real, m.eigenvalue.imag],
                  omega=m.omega, zeta=m.zeta) for m in lin_modes(lin)]
    N = lin.gearbox_ratio
    J = model.param('J_r')
    dP_dtheta = lin.op.rotor_speed * J * lin.B[lin.rotor_speed_index, 1]
    s_ol = surge_pole(lin)
    A_cl, _, _ = closed_loop(lin, kp, Ti, ctl.params.gain_corner_pitch)
    s_cl = surge_pole(lin, A_cl)
    return dict(platform=platform, wind=wind, pitch0=lin.op.blade_pitch, variant=model.variant,
                modes=modes, surge_pole_open_loop=[s_ol.real, s_ol.imag],
                surge_pole_closed_loop=dict(kp=kp, Ti=Ti, eigenvalue=[s_cl.real, s_cl.imag]),
                poles=[[p.real, p.imag] for p in poles],
                zeros=[[z.real, z.imag] for z in zeros if abs(z) < 1e3],
                loop_zeros=[[z.real, z.imag] for z in loop_zeros if abs(z) < 1e3],
                rhp_zeros=[[z.real, z.imag] for z in loop_zeros if z.real > 1e-9 and abs(z) < 1e3],
                dP_dtheta=dP_dtheta, gearbox_ratio=N,
                A=lin.A.tolist(), B=lin.B.tolist(), C=lin.C.tolist(), D=lin.D.tolist())


def cmd_linearize(args) -> int:
    from fwt_studies.freqplot import bode_wind_to_tower_top
    reports = [linear_report(p, args.wind, args.interpolation, args.added_mass, args.model) for p in args.platforms]
    systems = []
    for p in args.platforms:
        _, _, lin = _setup(p, args.wind, interpolation=args.interpolation, added_mass=args.added_mass,
                           model=args.model)
        systems.append((p, lin.ss(['wind'], ['tower_top_abs'])))
    png = bode_wind_to_tower_top(systems, args.plot)
    if args.json:
        print(json.dumps({'reports': reports, 'plot': png}, indent=1))
        return 0
    for r in reports:
        print(f"{r['platform']} at {r['wind']:g} m/s (blade pitch {math.degrees(r['pitch0']):.2f} deg, "
              f"{r['variant']['model']} model): open-loop modes")
        print(f"  {'mode':8s} {'omega [rad/s]':>14} {'zeta [-]':>9} {'paper omega':>12} {'paper zeta':>11}")
        for m in r['modes']:
            ref_w, ref_z = '', ''
            if m['name'] == 'surge':
                ref_w = f"{PAPER['surge_omega']:.3f}"
            elif m['name'] == 'tower':
                ref_w = f"{PAPER['tower_omega']:.2f}"
            elif m['name'] == 'combi' and r['platform'] in PAPER['combi']:
                ref_w, ref_z = (f'{v:.3f}' for v in PAPER['combi'][r['platform']])
            print(f"  {m['name']:8s} {m['omega']:14.4f} {m['zeta']:9.4f} {ref_w:>12} {ref_z:>11}")
        z = ', '.join(f'{a:+.4f}{b:+.4f}j' for a, b in r['zeros'])
        print(f'  zeros of G(v -> x_t,isys): {z}')
        z = ', '.join(f'{a:+.4f}{b:+.4f}j' for a, b in r['loop_zeros'])
        print(f'  zeros of G(theta -> rotor speed), the loop the PI closes: {z}')
        rhp = ', '.join(f'{a:+.4f}{b:+.4f}j' for a, b in r['rhp_zeros'])
        print(f"  right-half-plane zeros of that loop: {rhp or 'none'} (the thrust falls as the "
              'blades pitch to feather: with the speed held, dF_a/dv < 0 above rated)')
        print(f"  dP/dtheta = {r['dP_dtheta'] / 1e6:.2f} MW/rad")
        sc = r['surge_pole_closed_loop']
        print(f"  surge pole: Re = {r['surge_pole_open_loop'][0]:+.5f} 1/s open loop, "
              f"{sc['eigenvalue'][0]:+.5f} 1/s with the PI at k_p = {sc['kp']:g} s, T_i = {sc['Ti']:g} s"
              + (' (negatively damped: only quadratic drag, no linear hydrodynamic damping)'
                 if sc['eigenvalue'][0] > 0 else ''))
    if args.schedule_table:
        from fwt_controller.gains import pole_placement_gains
        from fwt_studies.linear import implied_schedule
        model, ctl, lin = _setup(args.platforms[0], args.wind, interpolation=args.interpolation,
                                 added_mass=args.added_mass, model=args.model)
        rows, dp0, tk = implied_schedule(model, ctl)
        J, om, N = model.param('J_r'), ctl.params.rated_gen_speed / 97.0, lin.gearbox_ratio
        print('Gain schedule implied by the rotor table (bandwidth view, zeta = 0.7):')
        print(f"  {'wind':>5} {'theta0 [deg]':>12} {'dP/dtheta [MW/rad]':>19} {'KP(0.6) [s]':>12} "
              f"{'KP(0.2) [s]':>12}")
        for v, th, dp in rows:
            k6 = pole_placement_gains(0.6, 0.7, dp, J, om, N)[0]
            k2 = pole_placement_gains(0.2, 0.7, dp, J, om, N)[0]
            print(f'  {v:5.1f} {math.degrees(th):12.2f} {dp / 1e6:19.2f} {k6:12.6f} {k2:12.6f}')
        print(f'  fit over theta0 >= 5 deg: dP/dtheta = {dp0 / 1e6:.2f} MW/rad + '
              f'{dp0 / tk / 1e6:.2f} MW/rad^2 * theta  (DISCON basis: -25.52 MW/rad at 0, theta_K 6.30 deg)')
        if dp0 < 0:
            g6 = pole_placement_gains(0.6, 0.7, dp0, J, om, N)
            print(f'  theta_K = {math.degrees(tk):.2f} deg; table-implied KP, KI at omega = 0.6 rad/s: '
                  f'{g6[0]:.6f} s, {g6[1]:.6f} (DISCON: 0.018827, 0.008069)')
        else:
            print('  the line passes through ~0 at theta = 0: this table implies a schedule close to '
                  '1/theta (theta_K -> 0), not 1/(1 + theta/6.3 deg); see docs/model.md')
    print(f'Bode plot: {png}')
    return 0


def stability_report(platform: str, wind: float, Ti_values, kp_values, Ti_pz: float,
                     schedule: str, interpolation=None, added_mass=None, model=None):
    from fwt_studies.linear import boundary_details, closed_loop, combi_track, mode
    model, ctl, lin = _setup(platform, wind, interpolation=interpolation, added_mass=added_mass, model=model)
    tk = ctl.params.gain_corner_pitch
    boundary = boundary_details(lin, Ti_values, tk, schedule=schedule)
    pz = {}
    for kp in kp_values:
        A, _, _ = closed_loop(lin, kp, Ti_pz, tk, schedule)
        pz[float(kp)] = np.linalg.eigvals(A)
    curves = []
    for Ti in Ti_values:
        curves.append((Ti, list(combi_track(lin, kp_values, Ti, tk, schedule))))
    ol = mode(lin.A, 'combi', lin.coordinates)
    return lin, boundary, pz, curves, ol, tk


def cmd_stability(args) -> int:
    import control
    from fwt_studies.freqplot import boundary_plot, combi_poles, pole_zero_map
    from fwt_studies.linear import closed_loop, lin_modes, surge_pole
    from fwt_config.schema import ConfigError
    if args.ti_max < args.ti_min:
        raise ConfigError(f'--ti-max {args.ti_max:g} s is below --ti-min {args.ti_min:g} s')
    if args.kp_max < args.kp_min:
        raise ConfigError(f'--kp-max {args.kp_max:g} s is below --kp-min {args.kp_min:g} s')
    if (args.ti_max - args.ti_min) / args.ti_step > 1000:
        raise ConfigError(f'--ti-step {args.ti_step:g} s gives more than 1000 values of T_i between '
                          f'{args.ti_min:g} and {args.ti_max:g} s; expected at most 1000')
    from fwt_studies.gains_file import reference
    from fwt_studies.table2 import drivetrain, stability_gains
    gains, gains_label = stability_gains(args)
    Ti_values = np.arange(args.ti_min, args.ti_max + 1e-9, args.ti_step)
    kp_values = np.linspace(args.kp_min, args.kp_max, args.kp_count)
    out = {'wind': args.wind, 'schedule': args.schedule, 'added_mass': args.added_mass,
           'model': args.model or '4dof', 'platforms': {}}
    boundaries = []
    plots = []
    for p in args.platforms:
        lin, boundary, pz, curves, ol, tk = stability_report(p, args.wind, Ti_values, kp_values,
                                                             args.ti_pz, args.schedule,
                                                             args.interpolation, args.added_mass, args.model)
        zeros = control.zeros(lin.ss(['blade_pitch'], ['rotor_speed']))
        stem = f'{args.plot_dir}/{p}'
        plots.append(pole_zero_map(pz, zeros, f'{stem}_pzmap.png',  # zeros of the PI loop
                                   f'{p}: closed-loop poles, $k_p$ = {kp_values[0]:g}...'
                                   f'{kp_values[-1]:g} s, $T_i$ = {args.ti_pz:g} s (Fig. 6)'))
        plots.append(combi_poles(curves, f'{stem}_combi.png',
                                 f'{p}: combi pole over $k_p$ for each $T_i$ (Fig. 7)'))
        boundaries.append((p, [(b['Ti'], b['kp']) for b in boundary]))
        # Table 2: closed-loop drivetrain (real or complex) poles for the chosen gains.
        A, _, _ = closed_loop(lin, *gains[p], tk, args.schedule)
        cl = lin_modes(lin, A)
        s_ol, s_cl = surge_pole(lin), surge_pole(lin, A)
        out['platforms'][p] = dict(
            open_loop_combi=dict(omega=ol.omega, zeta=ol.zeta),
            gains=dict(kp=gains[p][0], Ti=gains[p][1], source=gains_label),
            drivetrain=drivetrain(lin, *gains[p], tk, args.schedule),
            surge_pole_open_loop=[s_ol.real, s_ol.imag], surge_pole_closed_loop=[s_cl.real, s_cl.imag],
            boundary=[dict(Ti=b['Ti'], kp=b['kp'], mode=b['mode'], kp_rightmost=b['rightmost'])
                      for b in boundary],
            closed_loop_modes=[dict(name=m.name, omega=m.omega, zeta=m.zeta,
                                    eigenvalue=[m.eigenvalue.real, m.eigenvalue.imag]) for m in cl])
    plots.append(boundary_plot(boundaries, f'{args.plot_dir}/stability_boundary.png',
                               reference('nrel5mw_oc3')))
    out['plots'] = plots
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f'Stability boundary at {args.wind:g} m/s (gain schedule: {args.schedule}); k_p [s] that puts '
          'the combi mode (*: another platform mode) on the imaginary axis:')
    print(f"  {'Ti [s]':>7} " + ' '.join(f'{p:>11}' for p in args.platforms))
    others = set()
    for i, Ti in enumerate(Ti_values):
        cells = []
        for p in args.platforms:
            b = out['platforms'][p]['boundary'][i]
            mark = '*' if b['mode'] not in (None, 'combi') else ' '
            if mark == '*':
                others.add(b['mode'])
            cells.append(f"{b['kp']:10.5f}{mark}")
        print(f"  {Ti:7.1f} {' '.join(cells)}")
    if others:
        print(f"  * the branch that crosses starts as the open-loop {', '.join(sorted(others))} mode: near the "
              'combi frequency it exchanged character with the combi mode (modes followed by continuity, '
              'docs/model.md §6)')
    print(f'Closed loop with the gains of {gains_label} (Table 2 view):')
    for p in args.platforms:
        d = out['platforms'][p]
        ol = d['open_loop_combi']
        cl = ', '.join(f"{m['name']} {m['omega']:.3f} rad/s zeta {m['zeta']:.3f}"
                       for m in d['closed_loop_modes'] if m['name'] in ('combi', 'rotor', 'real'))
        dt = d['drivetrain']
        print(f"  {p}: k_p {d['gains']['kp']:.5g} s, T_i {d['gains']['Ti']:.4g} s | open-loop combi "
              f"{ol['omega']:.3f} rad/s zeta {ol['zeta']:.3f} | drivetrain {dt['omega']:.3f} rad/s zeta "
              f"{dt['zeta']:.2f} | closed loop: {cl}")
        print(f"  {p}: surge pole Re = {d['surge_pole_open_loop'][0]:+.5f} 1/s open loop, "
              f"{d['surge_pole_closed_loop'][0]:+.5f} 1/s closed loop"
              + (' (negatively damped)' if d['surge_pole_closed_loop'][0] > 0 else ''))
    for png in plots:
        print(f'plot: {png}')
    return 0


def cmd_tune(args) -> int:
    """Bandwidth (pole-placement) design, ROSCO/NREL style, checked on the coupled linear model."""
    from fwt_controller.gains import closed_loop_drivetrain, kp_ki_to_kp_ti, pole_placement_gains
    from fwt_studies.linear import closed_loop, lin_modes
    model, ctl, lin = _setup(args.platform, args.wind, interpolation=args.interpolation,
                             added_mass=args.added_mass, model=args.model)
    J = model.param('J_r')
    N = lin.gearbox_ratio
    if args.dpdtheta is not None:
        dp, om, basis = args.dpdtheta, args.rotor_speed, 'given'
        pitch_k = 0.0
    else:
        dp, om, basis = lin.op.rotor_speed * J * lin.B[lin.rotor_speed_index, 1], lin.op.rotor_speed, \
            f'linearized model at {args.wind:g} m/s'
        pitch_k = lin.op.blade_pitch
    KP, KI = pole_placement_gains(args.omega, args.zeta, dp, J, om, N)
    kp, Ti = kp_ki_to_kp_ti(KP, KI)
    out = dict(omega=args.omega, zeta=args.zeta, dP_dtheta=dp, basis=basis, rotor_speed=om,
               KP=KP, KI=KI, kp=kp, Ti=Ti)
    kp_zero = KP
    if pitch_k > 0.0:
        # Designed at the operating pitch; the schedule stores gains at zero pitch (divide by f_gain).
        g = 1.0 / (1.0 + pitch_k / ctl.params.gain_corner_pitch)
        kp_zero = KP / g
        out['KP_zero_pitch'], out['KI_zero_pitch'] = KP / g, KI / g
    # The coupled closed loop at the operating point, zero-pitch gains scheduled by eq. 14.
    A, _, _ = closed_loop(lin, kp_zero, Ti, ctl.params.gain_corner_pitch)
    modes = lin_modes(lin, A)
    out['coupled_modes'] = [dict(name=m.name, omega=m.omega, zeta=m.zeta) for m in modes]
    w_dt, z_dt = closed_loop_drivetrain(KP, KI, dp, J, om, N)
    out['drivetrain'] = dict(omega=w_dt, zeta=z_dt)
    if args.json:
        print(json.dumps(out, indent=1))
        return 0
    print(f'Pole placement of the rigid drivetrain: omega = {args.omega:g} rad/s, zeta = {args.zeta:g}, '
          f'dP/dtheta = {dp / 1e6:.3f} MW/rad ({basis})')
    print(f'  KP = {KP:.9g} s, KI = {KI:.9g}   (paper notation: kp = {kp:.9g} s, Ti = {Ti:.6g} s)')
    if 'KP_zero_pitch' in out:
        print(f"  stored at zero pitch for the schedule 1/(1 + theta/theta_K): KP = {out['KP_zero_pitch']:.6g} s, "
              f"KI = {out['KI_zero_pitch']:.6g}")
    print(f'  coupled closed loop of {args.platform} at {args.wind:g} m/s (eq. 14):')
    for m in modes:
        print(f'    {m.name:8s} omega {m.omega:.4f} rad/s  zeta {m.zeta:+.4f}')
    return 0


def _float(lo, hi, unit):
    from .args import float_arg
    return float_arg(lo, hi, unit)


def _int(lo, hi):
    from .args import int_arg
    return int_arg(lo, hi)


def register(sub) -> None:
    from .args import add_variant_args, named_arg, output_arg, output_dir_arg
    s = sub.add_parser('linearize', help='linearized open-loop model: modes, poles/zeros, Bode (Fig. 4)',
                       description='Linearize the nonlinear model about its steady state (eq. 8-13); '
                       'print the named modes beside the paper\'s values, the poles and zeros of '
                       'wind -> absolute tower-top displacement, and write the Bode plot.')
    s.add_argument('--platforms', nargs='+', default=['spar1', 'spar2', 'spar3'], type=named_arg('platforms', 'platform'),
                   help='platform names or YAMLs (default: the three spars of Table 1)')
    s.add_argument('--wind', type=_float(12.0, 25.0, 'm/s (above rated)'), default=16.0,
                   help='wind speed of the operating point, m/s (default %(default)s)')
    s.add_argument('--plot', type=output_arg('.png'), default='out/bode_wind_tower_top.png', help='Bode PNG path')
    s.add_argument('--interpolation', choices=('linear', 'cubic'),
                   help="rotor-table interpolation (default: the turbine file's, linear as the paper)")
    s.add_argument('--json', action='store_true', help='JSON output incl. A, B, C, D (SI)')
    s.add_argument('--schedule-table', action='store_true',
                   help='also print the gain schedule the rotor table implies (12-25 m/s)')
    add_variant_args(s)
    s.set_defaults(func=cmd_linearize)

    s = sub.add_parser('stability', help='PI closed loop: pole-zero maps and stability boundary (Fig. 6, 7)',
                       description='Close the loop with the gain-scheduled PI (eq. 14); pole-zero map '
                       'over k_p, combi-mode pole paths over k_p for several T_i, and the (k_p, T_i) '
                       'stability boundary by root finding.')
    s.add_argument('--platforms', nargs='+', default=['spar1', 'spar2', 'spar3'], type=named_arg('platforms', 'platform'))
    s.add_argument('--wind', type=_float(12.0, 25.0, 'm/s (above rated)'), default=16.0)
    s.add_argument('--ti-min', type=_float(1.0, 1000.0, 's'), default=15.0, help='smallest T_i, s')
    s.add_argument('--ti-max', type=_float(1.0, 1000.0, 's'), default=115.0, help='largest T_i, s')
    s.add_argument('--ti-step', type=_float(0.1, 1000.0, 's'), default=10.0, help='T_i step, s')
    s.add_argument('--kp-min', type=_float(1e-5, 1.0, 's'), default=0.004, help='smallest k_p, s')
    s.add_argument('--kp-max', type=_float(1e-5, 1.0, 's'), default=0.05, help='largest k_p, s')
    s.add_argument('--kp-count', type=_int(1, 1000), default=24, help='number of k_p values, 1 to 1000')
    s.add_argument('--ti-pz', type=_float(1.0, 1000.0, 's'), default=10.0,
                   help='T_i of the pole-zero map, s (paper Fig. 6: 10 s)')
    s.add_argument('--gains', metavar='FILE|reference',
                   help='gains of the closed-loop (Table 2) view: a results file of fwt optimize (default: '
                   'out/optimal_gains.json if it exists), or "reference" (the controller file\'s OC3 gains)')
    s.add_argument('--kp', type=_float(1e-5, 1.0, 's'), default=None,
                   help='k_p for the closed-loop table on every platform, s (instead of --gains)')
    s.add_argument('--ti', type=_float(0.1, 1000.0, 's'), default=None,
                   help='T_i for the closed-loop table on every platform, s (instead of --gains)')
    s.add_argument('--schedule', choices=('paper', 'discon'), default='paper',
                   help="gain-schedule factor: eq. 14 f_gain (paper) or DISCON's effective one")
    s.add_argument('--interpolation', choices=('linear', 'cubic'),
                   help="rotor-table interpolation (default: the turbine file's, linear as the paper)")
    s.add_argument('--plot-dir', type=output_dir_arg(), default='out', help='directory of the PNG plots')
    s.add_argument('--json', action='store_true')
    add_variant_args(s)
    s.set_defaults(func=cmd_stability)

    s = sub.add_parser('tune', help='bandwidth (pole-placement) PI design, checked on the coupled model',
                       description='The classic design view (NREL report, ROSCO): choose the '
                       'drivetrain closed-loop frequency and damping, get KP/KI from dP/dtheta, and '
                       'see the coupled platform modes those gains give. --dpdtheta -25.52e6 '
                       '--rotor-speed 1.26711 reproduces the NREL 5-MW gains (omega 0.6) and the OC3 '
                       'gains (omega 0.2).')
    s.add_argument('--omega', type=_float(0.001, 10.0, 'rad/s'), default=0.6,
                   help='drivetrain closed-loop natural frequency, rad/s (default %(default)s)')
    s.add_argument('--zeta', type=_float(0.01, 10.0, '-'), default=0.7, help='damping ratio')
    s.add_argument('--dpdtheta', type=_float(-1e10, -1.0, 'W/rad (negative)'), default=None,
                   help='dP/dtheta at zero pitch in W/rad, negative, written --dpdtheta=-25.52e6; '
                   'default: from the linearized model at --wind')
    s.add_argument('--rotor-speed', type=_float(0.1, 5.0, 'rad/s'), default=1.26711,
                   help='rotor speed for --dpdtheta, rad/s (default 12.1 rpm)')
    s.add_argument('--platform', type=named_arg('platforms', 'platform'), default='spar1')
    s.add_argument('--wind', type=_float(12.0, 25.0, 'm/s (above rated)'), default=16.0)
    s.add_argument('--interpolation', choices=('linear', 'cubic'))
    s.add_argument('--json', action='store_true')
    add_variant_args(s)
    s.set_defaults(func=cmd_tune)
