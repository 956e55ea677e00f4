"""The 9-DOF model: one derivation with the 4-DOF one, conservation laws, hydrostatics, mooring,
Froude-Krylov, gyroscopic and torque-reaction loads, free decay of OC3-Hywind, wave heading, symmetry."""
import math

import numpy as np
import pytest

from fwt_sim.derive import K_NAMES
from fwt_sim.model import build_model
from fwt_sim.platform import load_platform

EXTRA = ('platform_sway', 'platform_heave', 'platform_roll', 'platform_yaw', 'tower_top_side_side')
#: Jonkman (2010) NREL/TP-500-47535, OC3-Hywind full-system natural frequencies from the FAST
#: linearization, Hz (quoted in the pybmodes test file tests/test_floating_weight_restoring.py).
JONKMAN_2010_HZ = {'platform_surge': 0.0080, 'platform_sway': 0.0080, 'platform_heave': 0.0324,
                   'platform_roll': 0.0342, 'platform_pitch': 0.0343, 'platform_yaw': 0.1210}
OFF = {'drag_coefficient': 0.0, 'end_drag_coefficient': 0.0, 'tower_damping': 0.0, 'tower_damping_ss': 0.0,
       'air_density': 0.0, 'linear_damping': np.zeros((6, 6))}


@pytest.fixture(scope='module')
def oc3_9(turbine):
    return build_model(turbine, load_platform('oc3_hywind', turbine), model='9dof')


def _run(scn_path_or_name, overrides, model=None):
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import run
    scn = load_scenario(scn_path_or_name, overrides)
    return run(scn, model=model)


@pytest.mark.parametrize('scenario, duration', [('default', 200.0), ('turbulent', 120.0)])
def test_locked_9dof_reproduces_the_4dof_trajectories(turbine, scenario, duration):
    """With sway, heave, roll, yaw and side-side locked, the 9-DOF code integrates the 4-DOF model:
    the closed-loop trajectories of the default (wind step) and turbulent scenarios agree to 1e-9 of
    each channel's range.  The two generated codes evaluate the same expressions in a different
    order (round-off 1e-16); the closed loop carries that to ~1e-14 of the range here, so 1e-9 is
    tight while any physical difference (a missing term at the 1e-6 level) fails."""
    from fwt_compose.scenario import build_model_for, load_scenario
    ov = {'duration': duration}
    r4 = _run(scenario, ov)
    m4 = build_model_for(load_scenario(scenario, ov))
    m9 = build_model(m4.turbine, m4.platform, model='9dof', locked=EXTRA)
    r9 = _run(scenario, {**ov, 'variant': {'model': '9dof'}}, model=m9)
    assert r9.names[:len(r4.names)] == r4.names and r4.data.shape[0] == r9.data.shape[0]
    for i, name in enumerate(r4.names):
        a, b = r4.data[:, i], r9.data[:, i]
        assert np.max(np.abs(a - b)) <= 1e-9 * max(np.ptp(a), 1e-300) + 1e-300, name
    for name in ('sway', 'heave', 'roll', 'yaw', 'tower_top_ss'):
        assert np.all(r9[name] == 0.0)


def test_energy_is_conserved_in_a_motion_of_all_nine_coordinates(turbine):
    """Damping, aerodynamics and drag off: T + V is constant while all nine coordinates move (large
    surge, sway, heave, 3-6 deg rotations, tower bending both ways, a spinning rotor with its
    gyroscopic coupling, the Kirchhoff added mass, exact hydrostatics, the 6 × 6 mooring).  RK4 at
    25 ms over 300 s: 5e-8 of the mechanical energy measured; 1e-6 as for the 4-DOF model (a wrong
    inertia or Coriolis term shows at the 1e-2 level)."""
    for name in ('spar1', 'oc3_hywind'):
        m = build_model(turbine, load_platform(name, turbine), OFF, model='9dof')
        x = np.zeros(18)
        x[:9] = [3.0, -2.0, 0.5, 0.05, 0.06, 0.1, 0.4, -0.3, 0.0]
        x[9:] = [0.2, 0.1, -0.1, 0.01, 0.01, 0.02, 0.3, 0.2, 1.2]
        ground = sum(m.energy(np.zeros(18)))
        e0 = sum(m.energy(x)) - ground
        drift = 0.0
        for _ in range(6000):
            x = m.advance(x, 0.05, 2, 0.0, 0.0, 0.0, 0.0)
            drift = max(drift, abs(sum(m.energy(x)) - ground - e0))
        assert e0 > 1e7
        assert drift / e0 < 1e-6, name


def test_momenta_of_the_free_floating_system_are_conserved(turbine):
    """Gravity, hydrostatics and mooring off (a body in free space with its added mass): the momenta
    conjugate to the three translations, the rotor's about its shaft and the angular momentum about
    the vertical, p_ψ − y p_x + x p_y, are constants of motion (p = M q̇).  Energy conservation does
    not see a wrong gyroscopic term (it does no work); these do.  RK4 error over 100 s of a 20 deg
    tumbling motion: < 1e-7 relative."""
    ov = dict(OFF, g=0.0, F_b=0.0, C33=0.0, C_wp=0.0, F_v=0.0, **{k: 0.0 for k in K_NAMES})
    m = build_model(turbine, load_platform('oc3_hywind', turbine), ov, model='9dof')
    x = np.zeros(18)
    x[:9] = [3.0, -2.0, 0.5, 0.05, 0.06, 0.1, 0.4, -0.3, 0.0]
    x[9:] = [0.2, 0.1, -0.1, 0.01, 0.01, 0.02, 0.3, 0.2, 1.2]

    def invariants(x):
        p = m.mass_matrix(x[:9]) @ x[9:]
        return np.array([p[0], p[1], p[2], p[8], p[5] - x[1] * p[0] + x[0] * p[1]])
    c0 = invariants(x)
    dev = np.zeros(5)
    for _ in range(2000):
        x = m.advance(x, 0.05, 2, 0.0, 0.0, 0.0, 0.0)
        dev = np.maximum(dev, np.abs(invariants(x) - c0))
    assert np.all(dev <= 1e-7 * np.abs(c0)), dev / np.abs(c0)
    assert abs(x[3]) + abs(x[4]) > 0.3    # it really tumbled


def test_static_stiffness_equals_hydrostatic_and_mooring_formulas(oc3_9, turbine):
    """K = −∂f/∂q at rest (central differences of the generated static forces) against eq. 1 and the
    platform file: C33 = ρgA_wp + K33; C44 = C55 = ρg(I_wp + V z_b) − g Σ m z + K44 (about MSL; OC3's
    pretension acts at MSL and adds none); K15, K24, K66 and K11 = K22 from the published matrix;
    no heave-pitch coupling for the upright hull.  Central differences of smooth functions with
    steps of 1e-4: 1e-6 relative."""
    from fwt_sim.hydrostatics import combine, restoring_c55, turbine_parts
    m, p = oc3_9, oc3_9.platform
    env = turbine.env
    rho, g = env['water_density'], env['gravity']
    parts = list(p.parts) + turbine_parts(turbine)
    c55 = restoring_c55(p.volume, p.cb_z, p.waterplane_inertia, parts, g, rho)
    K = np.zeros((6, 6))
    h = 1e-4
    for j in range(6):
        q = np.zeros(9)
        q[j] = h
        fp = m.static_forces(q)
        q[j] = -h
        fm = m.static_forces(q)
        K[:, j] = -(fp[:6] - fm[:6]) / (2 * h)
    Km = p.mooring_matrix
    expect = Km.copy()
    expect[2, 2] += rho * g * p.waterplane_area
    expect[3, 3] += c55
    expect[4, 4] += c55
    scale = np.abs(expect).max()
    assert np.max(np.abs(K - expect)) <= 1e-6 * scale, (K - expect) / scale
    assert K[2, 2] == pytest.approx(332941.0 + 11940.0, rel=0.002)   # WAMIT C33 [BMI] + K33 (A_wp to 0.2 %)
    _, z_sys, _ = combine(parts)
    assert m.system_mass * g == pytest.approx(rho * g * p.volume - p.mooring_pretension, rel=1e-3)


def test_buoyancy_is_exact_for_a_heaved_and_tilted_cylinder(turbine):
    """Spar 1 (straight cylinder), heave 1.5 m down and tilted 0.3 rad (17 deg) in roll and pitch:
    the generated heave force and pitch moment of buoyancy (masses, mooring off) equal ρ g V and
    −ρ g V x_B of the submerged volume integrated directly: column by column along the tilted axis
    on a polar grid of the cross-section (independent of the derivation).  The grid resolves V and
    x_B to 1e-6; 1e-5 relative."""
    p = load_platform('spar1', turbine)
    ov = dict(m_p=0.0, m_t=0.0, m_n=0.0, F_v=0.0, **{k: 0.0 for k in K_NAMES})
    m = build_model(turbine, p, ov, model='9dof')
    rho, g = turbine.env['water_density'], turbine.env['gravity']
    zeta, roll, pitch = -1.5, 0.3, 0.3
    q = np.zeros(9)
    q[2], q[3], q[4] = zeta, roll, pitch
    f = m.static_forces(q)
    R_ = 4.0
    draft = p.draft
    cph, sph, cth, sth = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    Rm = np.array([[cth, sth * sph, sth * cph], [0.0, cph, -sph], [-sth, cth * sph, cth * cph]])
    nr, nphi = 400, 720
    r = (np.arange(nr) + 0.5) / nr * R_
    phi = (np.arange(nphi) + 0.5) / nphi * 2 * math.pi
    rr, pp = np.meshgrid(r, phi, indexing='ij')
    dA = rr * (R_ / nr) * (2 * math.pi / nphi)
    bx, by = rr * np.cos(pp), rr * np.sin(pp)
    # world position of the column point at body height s: O + R (bx, by, s); submerged where z < 0
    x0 = Rm[0, 0] * bx + Rm[0, 1] * by
    z0 = zeta + Rm[2, 0] * bx + Rm[2, 1] * by
    s_top = -z0 / Rm[2, 2]
    length = s_top + draft                                  # from the keel s = -draft to the water plane
    V = float(np.sum(length * dA))
    # ∫ x dV along each column: x = x0 + R02 s, s from -draft to s_top
    xm = x0 * length + Rm[0, 2] * 0.5 * (s_top**2 - draft**2)
    Mx = float(np.sum(xm * dA))
    assert f[2] == pytest.approx(rho * g * V, rel=1e-5)
    # pitch moment of a vertical force F at x: M_y = −x F (world axes; the pitch generalized force is
    # M·(−sin ψ, cos ψ, 0) = M_y at yaw 0)
    assert f[4] == pytest.approx(-rho * g * Mx, rel=1e-5)


def test_morison_and_froude_krylov_forces_by_hand_in_3d(oc3_9, turbine):
    """Upright hull at rest, uniform current u and acceleration a along a 90 deg heading: the sway force
    is ½ρC_D Σ D dz u² + ρ(1+C_a) Σ A dz a and the roll moment −Σ z dF (a +y force below O rolls the
    top toward +y: negative about +x); surge and pitch get nothing.  A dynamic pressure p on the
    keel (and the taper, OC3-Hywind) gives the heave force p Σ ΔA along the axis; tilted by θ it
    also pushes surge by sin θ.  Strip sums are exact for the strip model: 1e-9 relative."""
    m, p = oc3_9, oc3_9.platform
    rho, ca = turbine.env['water_density'], p.added_mass_coefficient
    x = np.zeros(18)
    M = m.mass_matrix(np.zeros(9))
    base = M @ m.derivatives(x, 0.0, 0.0, 0.0)[9:]
    ns = m.n_strips
    u, a = 1.3, 0.7
    drag = 0.5 * rho * p.drag_coefficient * p.strip_d * p.strip_dz * u * u
    inert = rho * (1 + ca) * math.pi / 4 * p.strip_d**2 * p.strip_dz * a
    dq = M @ m.derivatives(x, 0.0, 0.0, 0.0, uw=np.full(ns, u), aw=np.full(ns, a), heading=math.pi / 2)[9:] - base
    dF = drag + inert
    assert dq[1] == pytest.approx(dF.sum(), rel=1e-9)
    assert dq[3] == pytest.approx(-np.sum(dF * p.strip_z), rel=1e-9)
    assert max(abs(dq[0]), abs(dq[4])) <= 1e-9 * abs(dq[1]) + 1e-6 * abs(dq[3]) * 1e-6
    pk = 2.0e4
    npk = len(p.pressure_z)
    dq = M @ m.derivatives(x, 0.0, 0.0, 0.0, pk=np.full(npk, pk))[9:] - base
    area = np.sum(p.pressure_area)
    assert area == pytest.approx(math.pi / 4 * 6.5**2, rel=1e-12)   # keel minus taper = top section
    assert dq[2] == pytest.approx(pk * area, rel=1e-9)
    xt = x.copy()
    xt[4] = 0.1
    M1 = m.mass_matrix(xt[:9])
    d0 = M1 @ m.derivatives(xt, 0.0, 0.0, 0.0)[9:]
    d1 = M1 @ m.derivatives(xt, 0.0, 0.0, 0.0, pk=np.full(npk, pk))[9:]
    assert d1[0] - d0[0] == pytest.approx(pk * area * math.sin(0.1), rel=1e-9)


def test_rotor_torque_reaction_and_gyroscopic_moments_by_hand(oc3_9):
    """Rotor torque M_a about the tilted shaft e_s = (cos τ, 0, −sin τ): generalized force 1 on the
    azimuth, cos τ on roll, −sin τ on yaw and −cos τ/L on the side-side tower coordinate (a roll moment
    at the tower top); the generator torque is internal (azimuth only).  Gyroscopic moment of the spin
    J_x Ω about e_s under a pitch rate θ̇: −θ̇ e_y × J_x Ω e_s = J_x Ω θ̇ (sin τ, 0, cos τ), i.e. roll and
    yaw, from the generated Coriolis terms.  Exact expressions: 1e-12 relative."""
    m = oc3_9
    tau = m.turbine.rna['shaft_tilt']
    L = m.param('L_t')
    x = np.zeros(18)
    G, H = m.rotor_coefficients(x)
    assert H[8] == 1.0
    assert H[3] == pytest.approx(math.cos(tau), rel=1e-12)
    assert H[5] == pytest.approx(-math.sin(tau), rel=1e-12)
    assert H[7] == pytest.approx(-math.cos(tau) / L, rel=1e-12)
    assert H[4] == 0.0 and H[6] == 0.0 and H[0] == 0.0
    assert G[0] == 1.0 and G[4] == pytest.approx(m.turbine.hub_height, rel=1e-12)
    Jx, W, thd = m.param('J_x'), 1.2, 0.02
    x[13], x[17] = thd, W
    f1 = m.static_forces(np.zeros(9))
    n = 9
    from fwt_sim import _eom9
    f = np.empty(n)
    _eom9.evaluate(x[:9], x[9:], m.p, np.empty((n, n)), f, np.empty(_eom9.N_KIN))
    x2 = x.copy()
    x2[17] = 0.0
    f0 = np.empty(n)
    _eom9.evaluate(x2[:9], x2[9:], m.p, np.empty((n, n)), f0, np.empty(_eom9.N_KIN))
    assert f[3] - f0[3] == pytest.approx(Jx * W * thd * math.sin(tau), rel=1e-9)
    assert f[5] - f0[5] == pytest.approx(Jx * W * thd * math.cos(tau), rel=1e-9)
    assert np.isfinite(f1).all()


def _decay_period(model, idx, amplitude, duration, dt=0.05):
    x = np.zeros(model.n_state)
    for _ in range(int(300.0 / dt)):     # settle into the still-water equilibrium
        x = model.advance(x, dt, 2, 0.0, 0.0, 0.0, 0.0)
    x_eq = x.copy()
    x[idx] += amplitude
    ys = []
    for _ in range(int(duration / dt)):
        x = model.advance(x, dt, 2, 0.0, 0.0, 0.0, 0.0)
        ys.append(x[idx] - x_eq[idx])
    ys = np.array(ys)
    t = dt * np.arange(1, len(ys) + 1)
    s = np.sign(ys)
    k = np.nonzero(s[1:] != s[:-1])[0]
    zc = t[k] - ys[k] * (t[k + 1] - t[k]) / (ys[k + 1] - ys[k])
    return 2.0 * float(np.mean(np.diff(zc[:7])))


def test_free_decay_of_oc3_hywind_in_all_six_rigid_body_coordinates(turbine, capsys):
    """Free decay (no wind, rotor parked) of each rigid-body coordinate of OC3-Hywind against
    the one-DOF hydrostatic + mooring estimates and Jonkman (2010)'s full-system frequencies.

    Estimates: surge/sway 2π√((m + A11)/K11); heave 2π√((m + A33)/(ρgA_wp + K33)); roll/pitch about
    z* = K15/K11, where the mooring leaves the rotation free, 2π√(I_z* / (C55 + K55 − K15²/K11)); yaw
    2π√(I_z/K66) with the delta-line stiffness.  3 % covers what the one-DOF estimates leave out
    (tower bending, surge-pitch inertia coupling; the coupled eigenvalues differ by up to 2 %) and the
    damping (AddBLin, drag) shifts periods by < 0.5 %; against Jonkman's FAST model (flexible tower
    and blades, WAMIT radiation), 3 % as well (measured 0.1-1.9 %)."""
    from fwt_sim.hydrostatics import combine, restoring_c55, turbine_parts
    p = load_platform('oc3_hywind', turbine)
    m = build_model(turbine, p, {'air_density': 0.0}, model='9dof')
    env = turbine.env
    rho, g = env['water_density'], env['gravity']
    parts = list(p.parts) + turbine_parts(turbine)
    mass, zg, i_cm = combine(parts)
    c55 = restoring_c55(p.volume, p.cb_z, p.waterplane_inertia, parts, g, rho)
    a11, a15, a55 = p.added_mass
    K = p.mooring_matrix
    zs = K[0, 4] / K[0, 0]
    i_zs = i_cm + mass * (zg - zs)**2 + a55 - 2 * zs * a15 + zs**2 * a11
    tw, rna = turbine.tower, turbine.rna
    i_z = p.yaw_inertia + tw.polar_inertia + rna['yaw_inertia'] + rna['mass'] * rna['cm_x']**2
    two_pi = 2 * math.pi
    est = {'platform_surge': two_pi * math.sqrt((mass + a11) / K[0, 0]),
           'platform_sway': two_pi * math.sqrt((mass + a11) / K[1, 1]),
           'platform_heave': two_pi * math.sqrt((mass + p.heave_added_mass)
                                                / (rho * g * p.waterplane_area + K[2, 2])),
           'platform_roll': two_pi * math.sqrt(i_zs / (c55 + K[3, 3] - K[1, 3]**2 / K[1, 1])),
           'platform_pitch': two_pi * math.sqrt(i_zs / (c55 + K[4, 4] - K[0, 4]**2 / K[0, 0])),
           'platform_yaw': two_pi * math.sqrt(i_z / K[5, 5])}
    amp = {'platform_surge': (4.0, 900.0), 'platform_sway': (4.0, 900.0), 'platform_heave': (0.5, 300.0),
           'platform_roll': (0.04, 300.0), 'platform_pitch': (0.04, 300.0), 'platform_yaw': (0.05, 100.0)}
    lines = []
    for c, (a, dur) in amp.items():
        T = _decay_period(m, m.dof(c), a, dur)
        ref = 1.0 / JONKMAN_2010_HZ[c]
        lines.append(f'  {c:15s} decay {T:7.2f} s  estimate {est[c]:7.2f} s  Jonkman 2010 {ref:7.2f} s')
        assert T == pytest.approx(est[c], rel=0.03), c
        assert T == pytest.approx(ref, rel=0.03), c
    with capsys.disabled():
        print('\n' + '\n'.join(lines))


def _wave_scenario(tmp_path, heading, extra=''):
    body = (f'platform: spar1\nwind: {{type: constant, speed: 16.0}}\nduration: 200.0\n'
            f'waves: {{type: jonswap, Hs: 4.3, Tp: 13.5, seed: 3, depth: 320, heading: {heading}}}\n'
            f'variant: {{model: 9dof}}\n{extra}')
    path = tmp_path / f'w{abs(hash((heading, extra))) % 10**8}.yaml'
    path.write_text(body)
    return str(path)


def test_beam_waves_drive_mostly_sway_and_roll(tmp_path):
    """Waves from 90 deg (along +y; Table 3 sea state) on the operating turbine: the wave-driven motion
    is sway and roll.  Over 200 s the standard deviation of sway is over 5 times that of surge, and
    roll over 5 times pitch (the fore-aft motion left is the response to the constant wind and the
    coupling through the rotor); head waves do the opposite."""
    beam = _run(_wave_scenario(tmp_path, math.pi / 2), {})
    head = _run(_wave_scenario(tmp_path, 0.0), {})
    assert not beam.stopped_early and not head.stopped_early
    sd = {k: float(np.std(beam[k])) for k in ('surge', 'sway', 'pitch', 'roll')}
    assert sd['sway'] > 5 * sd['surge'] and sd['roll'] > 5 * sd['pitch'], sd
    sh = {k: float(np.std(head[k])) for k in ('surge', 'sway', 'pitch', 'roll')}
    assert sh['surge'] > 5 * sh['sway'] and sh['pitch'] > 5 * sh['roll'], sh
    assert np.std(beam['keel_fk_force']) > 1e4    # the vertical Froude-Krylov force acts (N)


def test_planar_symmetry_without_torque_reaction_and_gyroscopic_moments(tmp_path, turbine):
    """Waves and wind along x with the drivetrain torque reacted by the ground and no spin coupling:
    nothing acts out of the x-z plane, so sway, roll, yaw and side-side stay exactly zero (every
    out-of-plane term is a product with a zero).  With the gyroscopic coupling on, the pitch motion
    turns the spin into a yaw and roll moment and the symmetry breaks, as it should."""
    from fwt_compose.scenario import build_model_for, load_scenario
    # from rest (exactly in-plane; a steady-state solve would leave 1e-87 out of plane)
    path = _wave_scenario(tmp_path, 0.0, 'initial: rest\n')
    base = build_model_for(load_scenario(path))
    m = build_model(turbine, base.platform, {'torque_reaction': 0.0, 'gyroscopic': 0.0}, model='9dof')
    r = _run(path, {}, model=m)
    for name in ('sway', 'roll', 'yaw', 'tower_top_ss', 'sway_velocity', 'roll_velocity'):
        assert np.all(r[name] == 0.0), name
    assert np.std(r['pitch']) > 1e-3
    m = build_model(turbine, base.platform, {'torque_reaction': 0.0}, model='9dof')
    r = _run(path, {}, model=m)
    assert np.max(np.abs(r['yaw'])) > 1e-5


def test_9dof_scenario_end_to_end(tmp_path):
    """``variant: {model: 9dof}`` in a scenario: the model reports it, the steady state is a state of
    the 9-DOF model, the result and its CSV carry every channel of the 4-DOF model plus the new ones;
    a bad model name is a one-line error naming the key and the choices."""
    from fwt_config.schema import ConfigError
    from fwt_compose.scenario import build_model_for, load_scenario
    from fwt_compose.simulate import read_result, run, write_result
    from fwt_sim.model import CHANNELS, CHANNELS_9DOF_EXTRA
    path = tmp_path / 's.yaml'
    path.write_text('platform: oc3_hywind\nwind: {type: constant, speed: 16.0}\nduration: 20.0\n'
                    'variant: {model: 9dof}\n')
    scn = load_scenario(str(path))
    m = build_model_for(scn)
    assert m.variant['model'] == '9dof' and m.n_state == 18
    r = run(scn)
    assert r.names == [c[0] for c in CHANNELS + CHANNELS_9DOF_EXTRA]
    out = write_result(r, str(tmp_path / 'r.csv'))
    back = read_result(out)
    assert np.array_equal(back['roll'], r['roll']) and np.array_equal(back['surge'], r['surge'])
    # the steady state holds: nothing moves in 20 s at constant wind (1e-6 of the offsets)
    assert np.ptp(r['roll']) < 1e-6 * abs(r['roll'][0]) + 1e-9 and abs(r['roll'][0]) > 1e-3
    path.write_text(path.read_text().replace('9dof', '7dof'))
    with pytest.raises(ConfigError, match=r"key 'variant.model': '7dof' is not accepted; expected one of "
                                          r"'4dof', '9dof'"):
        load_scenario(str(path))
