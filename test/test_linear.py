"""Linearization and closed-loop analysis (paper eq. 8-14, Fig. 4, 6, 7, Table 2)."""

import numpy as np
import pytest

from fwt_studies.linear import (aero_partials, closed_loop, combi_pole, linearize, mode, name_modes,
                            stability_boundary)

THETA_K = 0.1099965


@pytest.fixture(scope='module')
def lins(models, oc3_controller):
    return {n: linearize(models[n], oc3_controller, 16.0) for n in ('spar1', 'spar2', 'spar3')}


def test_aero_partials_central_differences_equal_exact_interpolant_derivative(turbine):
    """Inside a table cell the bilinear interpolant is linear in each variable, so a central
    difference with a step inside the cell equals its exact derivative up to rounding
    (~1e-12/h); 1e-7 relative allows for that."""
    tab = turbine.table
    for lam, th in ((5.0 + 0.13, 0.208), (6.97, 0.05), (4.2, 0.31)):
        c = aero_partials(tab, lam, th, method='central')
        e = aero_partials(tab, lam, th, method='exact')
        for a, b in zip(c, e):
            assert a == pytest.approx(b, rel=1e-7, abs=1e-9)


def test_linear_model_matches_nonlinear_small_wind_step(models, lins):
    """Open loop (pitch and torque held): a small wind step; the linear response agrees with
    the nonlinear one within 2 % of the response amplitude over 200 s (the issue's figure).

    "Small" is set by the rotor table: the operating point at 16 m/s sits at λ = 4.996, just
    below the grid line λ = 5.0 where the bilinear interpolant (the paper's choice) has a kink.
    In open loop the rotor speeds up after a wind step and λ crosses that line already for
    ΔΩ = 0.07 % of rated: +0.1 m/s gives a 12 % difference, +0.02 m/s 8 %; +0.01 m/s stays
    in the cell and the difference is second order (0.03 %). A smooth (C1) interpolant of
    the table would remove this; see docs/model.md, "known limitations"."""
    import control
    m, lin = models['spar1'], lins['spar1']
    op = lin.op
    x = np.array(op.state)
    dv, dt, n = 0.01, 0.05, 4000
    out0 = m.outputs(0.0, x, 16.0, op.blade_pitch, op.gen_torque)
    from fwt_sim.model import CHANNEL_INDEX as ci
    names = ('tower_top_abs', 'rotor_speed', 'pitch')
    nl = {k: [] for k in names}
    for k in range(n):
        x = m.advance(x, dt, 4, 16.0 + dv, 16.0 + dv, op.blade_pitch, op.gen_torque)
        o = m.outputs(0.0, x, 16.0 + dv, op.blade_pitch, op.gen_torque)
        for name in names:
            nl[name].append(o[ci[name]] - out0[ci[name]])
    t = dt * np.arange(1, n + 1)
    sys = lin.ss(['wind'], list(names))
    resp = control.forced_response(sys, T=np.r_[0.0, t], U=np.full(n + 1, dv))
    for i, name in enumerate(names):
        y_lin = resp.outputs[i][1:]
        y_nl = np.array(nl[name])
        err = np.max(np.abs(y_lin - y_nl)) / np.max(np.abs(y_nl))
        assert err < 0.02, (name, err)


def test_cubic_table_linearization_holds_for_larger_steps(oc3_controller):
    """With the bicubic-spline table (kinks 8x smaller) a +0.1 m/s open-loop step agrees
    within 2 % over 200 s (1.6 % measured), where the bilinear table gives 12 %."""
    import control
    from fwt_sim.model import CHANNEL_INDEX as ci
    from fwt_sim.turbine import load_turbine
    t = load_turbine(interpolation='cubic')
    m = build_model_for(t)
    lin = linearize(m, oc3_controller, 16.0)
    op = lin.op
    x = np.array(op.state)
    dv, dt, n = 0.1, 0.05, 4000
    y0 = m.outputs(0.0, x, 16.0, op.blade_pitch, op.gen_torque)[ci['tower_top_abs']]
    ys = []
    for _ in range(n):
        x = m.advance(x, dt, 4, 16.0 + dv, 16.0 + dv, op.blade_pitch, op.gen_torque)
        ys.append(m.outputs(0.0, x, 16.0 + dv, op.blade_pitch, op.gen_torque)[ci['tower_top_abs']] - y0)
    t_ = dt * np.arange(1, n + 1)
    r = control.forced_response(lin.ss(['wind'], ['tower_top_abs']), T=np.r_[0.0, t_],
                                U=np.full(n + 1, dv))
    ys = np.array(ys)
    assert np.max(np.abs(r.outputs[1:] - ys)) / np.max(np.abs(ys)) < 0.02


def build_model_for(turbine, platform='spar1'):
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    return build_model(turbine, load_platform(platform, turbine))


def test_modes_are_named_and_near_the_paper(lins):
    """Paper: ω_surge ≈ 0.045, ω_tower ≈ 2.9 rad/s, ω_combi ≈ 0.19/0.21/0.23 rad/s.

    Tolerances: 20 % for surge (spar 1 is 18 % higher: mass + A11 of our Table-1 spar; the
    paper quotes one value for all three), 10 % for the tower, 15 % for combi (the issue's
    threshold for an explained difference; docs/model.md discusses each)."""
    paper_combi = {'spar1': 0.19, 'spar2': 0.21, 'spar3': 0.23}
    for name, lin in lins.items():
        ms = {m.name: m for m in name_modes(lin.A)}
        assert set(ms) >= {'surge', 'combi', 'tower', 'rotor'}
        assert ms['surge'].omega == pytest.approx(0.045, rel=0.20)
        assert ms['tower'].omega == pytest.approx(2.9, rel=0.10)
        assert ms['combi'].omega == pytest.approx(paper_combi[name], rel=0.15)
        assert 0.05 < ms['combi'].zeta < 0.2          # paper 0.087-0.108
        assert ms['rotor'].eigenvalue.real < 0         # ∂M_a/∂Ω < 0 above rated
    # Fig. 1 / Table 2 trend: the combi frequency rises from spar 1 to spar 3.
    w = [mode(lins[n].A, 'combi').omega for n in ('spar1', 'spar2', 'spar3')]
    assert w[0] < w[1] < w[2]


def test_pitch_to_rotor_speed_loop_has_rhp_zero_near_combi_mode(lins):
    """The floating-turbine problem: the loop the PI closes (θ → φ̇) has a right-half-plane
    zero pair at about the combi frequency (within 20 %)."""
    import control
    for lin in lins.values():
        z = control.zeros(lin.ss(['blade_pitch'], ['rotor_speed']))
        rhp = [x for x in z if x.real > 0 and x.imag > 0]
        wc = mode(lin.A, 'combi').omega
        assert any(abs(abs(x) - wc) < 0.2 * wc for x in rhp)


def test_stability_boundary_puts_combi_pole_on_imaginary_axis(lins):
    """Root finding: at the boundary gains Re(λ_combi) = 0 (brentq to 1e-9 in k_p gives
    |Re| < 1e-8 1/s); slightly below it is stable, above unstable; the boundary k_p rises with
    T_i (Fig. 7: larger T_i allows larger k_p) and with the spar radius."""
    Tis = [15.0, 45.0, 85.0, 115.0]
    prev = None
    for name in ('spar1', 'spar2', 'spar3'):
        lin = lins[name]
        b = stability_boundary(lin, Tis, THETA_K)
        kps = [k for _, k in b]
        assert all(np.isfinite(kps)) and all(x < y for x, y in zip(kps, kps[1:]))
        for Ti, kp in b:
            assert abs(combi_pole(lin, kp, Ti, THETA_K).real) < 1e-8
            assert combi_pole(lin, 0.98 * kp, Ti, THETA_K).real < 0
            assert combi_pole(lin, 1.02 * kp, Ti, THETA_K).real > 0
        if prev is not None:
            assert all(k > p for k, p in zip(kps, prev))
        prev = kps


def test_closed_loop_rotor_mode_matches_drivetrain_pole_placement(lins):
    """Bandwidth view: the rigid drivetrain J Δφ̈ = (∂M_a/∂Ω) ΔΩ + (∂M_a/∂θ) Δθ with the PI
    has ω_n² = −N g K_I ∂M_a/∂θ / J and 2ζω_n = −(∂M_a/∂Ω + N g K_P ∂M_a/∂θ)/J. With the
    platform clamped (surge, pitch, tower rows removed) the closed-loop rotor poles of the
    full linear model equal the roots of s² + 2ζω_n s + ω_n² to 1e-9."""
    lin = lins['spar2']
    kp, Ti = 0.006275604, 7.0
    A, _, _ = closed_loop(lin, kp, Ti, THETA_K)
    sub = A[np.ix_([6, 7], [6, 7])]
    N = lin.gearbox_ratio
    g = 1.0 / (1.0 + lin.op.blade_pitch / THETA_K)
    a_om, b_th = lin.A[6, 6], lin.B[6, 1]          # ∂φ̈/∂φ̇ and ∂φ̈/∂θ (already / J)
    wn2 = -N * g * (kp / Ti) * b_th
    two_zw = -(a_om + N * g * kp * b_th)
    roots = np.sort_complex(np.roots([1.0, two_zw, wn2]))
    assert np.allclose(np.sort_complex(np.linalg.eigvals(sub)), roots, rtol=1e-9)


def test_cli_linearize_and_stability_json_and_plots(tmp_path):
    """The commands run, print JSON that parses, and write their PNG plots."""
    import json
    import subprocess
    import sys
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'linearize', '--platforms', 'spar2',
                        '--json', '--plot', str(tmp_path / 'bode.png')], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)['reports'][0]
    assert {m['name'] for m in rep['modes']} >= {'surge', 'combi', 'tower', 'rotor'}
    assert len(rep['rhp_zeros']) >= 2 and (tmp_path / 'bode.png').stat().st_size > 10_000
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'stability', '--platforms', 'spar3',
                        '--ti-min', '20', '--ti-max', '60', '--ti-step', '20', '--kp-count', '6',
                        '--plot-dir', str(tmp_path), '--json'], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    kps = [b['kp'] for b in out['platforms']['spar3']['boundary']]
    assert len(kps) == 3 and all(0.005 < k < 0.03 for k in kps)
    assert (tmp_path / 'stability_boundary.png').exists() and (tmp_path / 'spar3_pzmap.png').exists()


def test_cli_tune_reproduces_nrel_and_oc3_gains():
    """Bandwidth view: ζ = 0.7, ∂P/∂θ(0) = −25.52 MW/rad, Ω0 = 12.1 rpm, J = 4.3784e7 kg m² give
    the DISCON gains (ω = 0.6 rad/s) and the OC3 gains (ω = 0.2 rad/s). The published inputs
    carry 4 digits (−25.52 MW/rad, J rounded to 4.3784e7), so they match to 1e-4 relative."""
    import json
    import subprocess
    import sys
    for omega, KP, KI in ((0.6, 0.01882681, 0.008068634), (0.2, 0.006275604, 0.0008965149)):
        r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'tune', '--dpdtheta=-25.52e6',
                            '--omega', str(omega), '--json'], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        out = json.loads(r.stdout)
        assert out['KP'] == pytest.approx(KP, rel=1e-4) and out['KI'] == pytest.approx(KI, rel=1e-4)
        assert out['drivetrain']['omega'] == pytest.approx(omega, rel=1e-12)


@pytest.fixture(scope='module')
def lins9(turbine, oc3_controller):
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    return {n: linearize(build_model(turbine, load_platform(n, turbine), model='9dof'), oc3_controller, 16.0)
            for n in ('spar1', 'oc3_hywind')}


def test_9dof_linearization_names_every_mode_and_keeps_the_planar_ones(lins, lins9):
    """The 9-DOF linear model (17 states) has one mode of each name: surge, sway, heave, roll, combi
    (pitch), yaw, tower (fore-aft), tower_ss, rotor.  Its planar modes are those of the 4-DOF model
    within 1 % (measured: surge, rotor 0.01 %, combi 0.1 %, tower 0.2 %: the rest is the coupling
    with heave and the gyroscopic terms); the out-of-plane modes of an axisymmetric spar sit next to
    their planar twins (sway within 2 % of surge, roll within 10 % of the aerodynamically loaded combi
    mode, tower side-side within 1 % of fore-aft)."""
    from fwt_studies.linear import lin_modes
    lin9 = lins9['spar1']
    assert lin9.A.shape == (17, 17)
    ms9 = {m.name: m for m in lin_modes(lin9)}
    assert set(ms9) >= {'surge', 'sway', 'heave', 'roll', 'combi', 'yaw', 'tower', 'tower_ss', 'rotor'}
    ms4 = {m.name: m for m in name_modes(lins['spar1'].A)}
    for name in ('surge', 'combi', 'tower', 'rotor'):
        assert ms9[name].omega == pytest.approx(ms4[name].omega, rel=0.01), name
    assert ms9['combi'].zeta == pytest.approx(ms4['combi'].zeta, rel=0.02)
    assert ms9['sway'].omega == pytest.approx(ms9['surge'].omega, rel=0.02)
    assert ms9['roll'].omega == pytest.approx(ms9['combi'].omega, rel=0.10)
    assert ms9['tower_ss'].omega == pytest.approx(ms9['tower'].omega, rel=0.01)
    # heave: ω = √(ρ g A_wp / (m + A33)) (no heave mooring stiffness for the spars); 1 % covers the
    # coupling with pitch at the tilted operating point
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    t = load_turbine()
    p = load_platform('spar1', t)
    m = build_model(t, p, model='9dof')
    w33 = (1025.0 * 9.80665 * p.waterplane_area / (m.system_mass + p.heave_added_mass)) ** 0.5
    assert ms9['heave'].omega == pytest.approx(w33, rel=0.01)


def test_surge_pole_real_part_with_and_without_linear_damping(lins, lins9, turbine, oc3_controller):
    """Issue 8 §2: with quadratic Morison drag alone (the paper's spars) the closed-loop surge pole is
    negatively damped with the OC3 gains, Re ≈ +0.001 1/s, in both models; OC3-Hywind's published
    linear damping (AddBLin, B11 = 1e5 N s/m) makes it stable, and without AddBLin OC3-Hywind is
    negatively damped too.  An equivalent linearized drag at U_a = 0.3 m/s stabilizes spar 1."""
    from fwt_sim.model import build_model
    from fwt_sim.platform import equivalent_linear_damping, load_platform
    from fwt_studies.linear import surge_pole
    kp, Ti = 0.006275604, 7.0
    for lin in (lins['spar1'], lins9['spar1']):
        A, _, _ = closed_loop(lin, kp, Ti, THETA_K)
        assert 5e-4 < surge_pole(lin, A).real < 2e-3
        assert surge_pole(lin).real < 0          # open loop: aerodynamic damping
    lin = lins9['oc3_hywind']
    A, _, _ = closed_loop(lin, kp, Ti, THETA_K)
    assert surge_pole(lin, A).real < -1e-3
    p = load_platform('oc3_hywind', turbine)
    lin0 = linearize(build_model(turbine, p, {'linear_damping': np.zeros((6, 6))}), oc3_controller, 16.0)
    A, _, _ = closed_loop(lin0, kp, Ti, THETA_K)
    assert surge_pole(lin0, A).real > 0
    p1 = load_platform('spar1', turbine)
    B = equivalent_linear_damping(p1, turbine.env['water_density'], 0.3)
    lin1 = linearize(build_model(turbine, p1, {'linear_damping': B, 'linear_damping_z': 0.0}), oc3_controller, 16.0)
    A, _, _ = closed_loop(lin1, kp, Ti, THETA_K)
    assert surge_pole(lin1, A).real < -1e-3


def test_cli_linearize_and_stability_9dof_json(tmp_path):
    """`fwt linearize --model 9dof` and `fwt stability --model 9dof` run, name the nine modes and report
    the surge pole's real part (open and closed loop)."""
    import json
    import subprocess
    import sys
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'linearize', '--platforms', 'spar2', '--model',
                        '9dof', '--json', '--plot', str(tmp_path / 'bode.png')], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rep = json.loads(r.stdout)['reports'][0]
    assert rep['variant']['model'] == '9dof'
    assert {m['name'] for m in rep['modes']} >= {'surge', 'sway', 'heave', 'roll', 'combi', 'yaw', 'tower',
                                                 'tower_ss', 'rotor'}
    assert rep['surge_pole_open_loop'][0] < 0 < rep['surge_pole_closed_loop']['eigenvalue'][0]
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'stability', '--platforms', 'spar2', '--model',
                        '9dof', '--ti-min', '20', '--ti-max', '60', '--ti-step', '40', '--kp-count', '4',
                        '--plot-dir', str(tmp_path), '--json'], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    d = out['platforms']['spar2']
    assert out['model'] == '9dof' and d['surge_pole_closed_loop'][0] > 0
    assert all(0.005 < b['kp'] < 0.03 for b in d['boundary'])
