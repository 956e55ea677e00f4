"""The 4-DOF nonlinear model: derivation, energy, tower, aerodynamics, free decay (9-DOF: test_model9.py)."""
import math

import numpy as np
import pytest

from fwt_sim.aero import interp2, read_rotor_table, rotor_loads
from fwt_sim.model import build_model
from fwt_sim.platform import load_platform
from fwt_config.schema import config_path


@pytest.mark.parametrize('model', ['4dof', '9dof'])
def test_generated_equations_are_up_to_date(model):
    """fwt_sim/_eom4.py and _eom9.py are exactly what the one symbolic derivation produces today
    (``python -m fwt_sim.derive`` regenerates them; the 9-DOF one takes about 10 s)."""
    from fwt_sim import derive
    with open(derive.generated_path(model), encoding='utf-8') as fh:
        assert fh.read() == derive.generate(model)


def test_energy_is_conserved_without_damping_and_external_forces(turbine):
    """With aerodynamics, Morison drag and tower damping off, T + V stays constant.

    RK4 at 25 ms over 300 s of a motion with periods of 2-120 s: the truncation error
    of the energy is of order (ωh)^4 per period; 1e-6 of the mechanical energy is
    far above that and far below any modelling error (a missing Coriolis term would
    show up at the 1e-2 level).
    """
    m = build_model(turbine, load_platform('spar1', turbine),
                    {'drag_coefficient': 0.0, 'tower_damping': 0.0, 'air_density': 0.0})
    x = np.zeros(8)
    x[:4] = [3.0, 0.06, 0.4, 0.0]
    x[4:] = [0.2, 0.01, 0.3, 1.2]
    ground = sum(m.energy(np.zeros(8)))  # static equilibrium is within mm of q = 0
    e0 = sum(m.energy(x)) - ground
    energies = []
    for _ in range(6000):
        x = m.advance(x, 0.05, 2, 0.0, 0.0, 0.0, 0.0)
        energies.append(sum(m.energy(x)) - ground)
    drift = max(abs(e - e0) for e in energies)
    assert e0 > 1e7
    assert drift / e0 < 1e-6


def test_mass_matrix_symmetric_positive_definite(models, turbine):
    """Both models: M is symmetric (written from one triangle) and positive definite at rest and at
    large displacements; the 4-DOF M is exactly the sub-block of the 9-DOF M with the other
    coordinates at zero (one derivation, coordinates locked before differentiation; 1e-12 relative
    covers the different operation order of the two generated codes)."""
    for m in models.values():
        m9 = build_model(turbine, m.platform, model='9dof')
        sub = [m9.dof(c) for c in m.dof_names]
        for q in ([0, 0, 0, 0], [5.0, 0.1, 0.5, 1.0], [-3.0, -0.2, -1.0, 4.0]):
            M = m.mass_matrix(q)
            assert np.allclose(M, M.T, rtol=0, atol=1e-6 * abs(M).max())
            assert np.all(np.linalg.eigvalsh(M) > 0)
            q9 = np.zeros(9)
            q9[sub] = q
            M9 = m9.mass_matrix(q9)
            assert np.max(np.abs(M9[np.ix_(sub, sub)] - M)) <= 1e-12 * abs(M).max()
        for q9 in ([5.0, -3.0, 0.5, 0.1, -0.2, 0.3, 0.5, -0.4, 1.0], [-3.0, 2.0, -1.0, -0.3, 0.1, 2.0, -1.0, 1.0, 4.0]):
            M9 = m9.mass_matrix(q9)
            assert np.array_equal(M9, M9.T)
            assert np.all(np.linalg.eigvalsh(M9) > 0)


def test_tower_equivalent_properties(turbine):
    """Section integrals against model_data.md §2.2 and the onshore frequency of the paper."""
    tw = turbine.tower
    # [ED-sum] tower mass 249,718 kg; our integral of the RAFT geometry, 0.1 %.
    assert tw.mass == pytest.approx(249718.0, rel=1e-3)
    # model_data §2.2: CM 43.35 m above SWL (derived), 0.1 %.
    assert tw.base_z + tw.cm_from_base == pytest.approx(43.35, rel=1e-3)
    # model_data §4: OC3 static tip stiffness 1/∫(L−z)²/EI dz = 2.414e6 N/m (from the BMI EI);
    # our EI from the RAFT geometry matches the BMI EI to 0.5 %, hence 1 % here.
    assert tw.tip_stiffness == pytest.approx(2.414e6, rel=0.01)


def test_tower_fixed_base_frequency_near_paper(models):
    """Paper: ω_tower,onshore ≈ 2.3 rad/s. The equivalent model (rigid-body tower mass,
    RNA, gravity) gives its fixed-base frequency; 5 % covers the paper's two digits and the
    modal-mass approximation."""
    assert models['spar1'].tower_fixed_base_omega == pytest.approx(2.3, rel=0.05)


def test_rotor_table_and_loads():
    tab = read_rotor_table(config_path('rotor', 'Cp_Ct_Cq.NREL5MW.txt'))
    assert tab.cp.shape == (26, 36) and tab.ct.shape == (26, 36)
    # model_data §3: Cp_max = 0.4659 at λ = 7.5, θ = 0 in [ROSCO-Cp22] (the file has 6 digits).
    cp, lam, th = tab.cp_max()
    assert cp == pytest.approx(0.4659, abs=1e-4) and lam == 7.5 and th == 0.0
    # Grid points are reproduced exactly; a mid-cell value is the bilinear average.
    i, j = 11, 5  # λ = 7.5, θ = 0
    assert interp2(tab.tsr, tab.pitch, tab.cp, tab.tsr[i], tab.pitch[j]) == tab.cp[i, j]
    mid = interp2(tab.tsr, tab.pitch, tab.cp, 0.5 * (tab.tsr[i] + tab.tsr[i + 1]),
                  0.5 * (tab.pitch[j] + tab.pitch[j + 1]))
    assert mid == pytest.approx(tab.cp[i:i + 2, j:j + 2].mean(), rel=1e-14)
    # Eq. 11-12 by hand at v = 11.4 m/s, Ω = 12.1 rpm, θ = 0.
    v, om, R, rho = 11.4, 12.1 * math.pi / 30, 63.0, 1.225
    F, M, P, lam, cp, ct = rotor_loads(v, om, 0.0, R, rho, tab.tsr, tab.pitch, tab.cp, tab.ct)
    cp_h, ct_h = tab.coefficients(om * R / v, 0.0)
    area = math.pi * R**2
    assert F == pytest.approx(0.5 * rho * area * v**2 * ct_h, rel=1e-14)
    assert M == pytest.approx(0.5 * rho * area * v**3 * cp_h / om, rel=1e-14)


def _decay_period(model, idx, amplitude, duration):
    """Period of the free decay of coordinate idx from its still-water equilibrium, s."""
    x = np.zeros(8)
    for _ in range(4000):  # 200 s of settling into the still-water equilibrium
        x = model.advance(x, 0.05, 2, 0.0, 0.0, 0.0, 0.0)
    x_eq = x.copy()
    x[idx] += amplitude
    ys = []
    for _ in range(int(duration / 0.05)):
        x = model.advance(x, 0.05, 2, 0.0, 0.0, 0.0, 0.0)
        ys.append(x[idx] - x_eq[idx])
    ys = np.array(ys)
    t = 0.05 * np.arange(1, len(ys) + 1)
    s = np.sign(ys)
    k = np.nonzero(s[1:] != s[:-1])[0]
    # Linear interpolation of the zero crossings.
    zc = t[k] - ys[k] * (t[k + 1] - t[k]) / (ys[k + 1] - ys[k])
    return 2.0 * float(np.mean(np.diff(zc[:7])))


@pytest.mark.parametrize('name', ['spar1', 'spar2', 'spar3', 'oc3_hywind'])
def test_free_decay_periods_match_hydrostatic_and_mooring_estimates(turbine, name, capsys):
    """Surge: T = 2π√((m + A11)/c11). Pitch: T = 2π√((I + A55)/C55) about the point the
    mooring leaves free, z* = K15/K11 (the system CM for the paper's spars, where c11 acts;
    −68.4 m for OC3-Hywind), with C55 of eq. 1 plus the mooring stiffness about that point,
    K55 − K15²/K11 (K about MSL).

    The one-DOF estimates ignore the surge-pitch inertia coupling and the tower; 4 %
    is the size of those couplings here (the coupled eigenvalues differ from the
    estimates by 0.5-3 %). Morison drag damps the motion but shifts the period by
    less than 0.1 % at these amplitudes.
    """
    from fwt_sim.hydrostatics import combine, restoring_c55, turbine_parts
    p = load_platform(name, turbine)
    m = build_model(turbine, p, {'air_density': 0.0})
    parts = list(p.parts) + turbine_parts(turbine)
    mass, zg, i_cm = combine(parts)
    env = turbine.env
    c55 = restoring_c55(p.volume, p.cb_z, p.waterplane_inertia, parts, env['gravity'],
                        env['water_density'])
    a11, a15, a55 = p.added_mass
    K, zP = p.mooring_matrix, m.param('z_P')
    k11, k15, k55 = K[0, 0], K[0, 4] + zP * K[0, 0], K[4, 4] + 2 * zP * K[0, 4] + zP**2 * K[0, 0]  # about MSL
    zm = k15 / k11
    # Pitch about zm: inertia moved there; the hydrostatic restoring is a couple (buoyancy = weight +
    # pretension), the same about any point.
    i_zm = i_cm + mass * (zg - zm)**2 + a55 - 2 * zm * a15 + zm**2 * a11
    c_zm = c55 + k55 - k15**2 / k11
    T_surge = 2 * math.pi * math.sqrt((mass + a11) / k11)
    T_pitch = 2 * math.pi * math.sqrt(i_zm / c_zm)
    ts = _decay_period(m, 0, 4.0, 900.0)
    tp = _decay_period(m, 1, 0.04, 300.0)
    with capsys.disabled():
        print(f'\n  {name}: surge decay {ts:.1f} s (estimate {T_surge:.1f} s), '
              f'pitch decay {tp:.2f} s (estimate {T_pitch:.2f} s)')
    assert ts == pytest.approx(T_surge, rel=0.04)
    assert tp == pytest.approx(T_pitch, rel=0.04)


def test_morison_wave_forces_on_the_hull_at_rest(turbine):
    """Generalized Morison forces of a uniform water acceleration a and current u on the
    upright hull at rest, by hand: inertia ρ(1+C_a)V a (surge) and ρ(1+C_a)a ∫A z dz (pitch
    about MSL); drag ½ρC_D Σ D dz |u|u and its moment. Strip sums are exact for the strip
    model, so 1e-9 relative (solver round-off) applies."""
    p = load_platform('spar2', turbine)
    m = build_model(turbine, p, {'air_density': 0.0})
    x = np.zeros(8)
    ns = m.n_strips
    M = m.mass_matrix(np.zeros(4))
    base = M @ m.derivatives(x, 0.0, 0.0, 0.0)[4:]
    rho, ca = turbine.env['water_density'], p.added_mass_coefficient
    area = math.pi * p.strip_d**2 / 4
    a, u = 0.7, 1.3
    dq = M @ m.derivatives(x, 0.0, 0.0, 0.0, aw=np.full(ns, a))[4:] - base
    assert dq[0] == pytest.approx(rho * (1 + ca) * np.sum(area * p.strip_dz) * a, rel=1e-9)
    assert dq[1] == pytest.approx(rho * (1 + ca) * a * np.sum(area * p.strip_dz * p.strip_z), rel=1e-9)
    drag = 0.5 * rho * p.drag_coefficient * p.strip_d * p.strip_dz * u * u
    dq = M @ m.derivatives(x, 0.0, 0.0, 0.0, uw=np.full(ns, u))[4:] - base
    assert dq[0] == pytest.approx(drag.sum(), rel=1e-9)
    assert dq[1] == pytest.approx(np.sum(drag * p.strip_z), rel=1e-9)


def test_irregular_waves_excite_the_platform(tmp_path):
    """Under JONSWAP waves (Hs 4.3 m, Tp 13.5 s, Table 3) and steady wind, platform pitch and
    tower-base moment vary where still water keeps them constant; runs repeat bit for bit."""
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import run
    body = 'platform: spar1\nwind: {type: constant, speed: 16.0}\nduration: 200.0\n'
    (tmp_path / 'calm.yaml').write_text(body)
    (tmp_path / 'sea.yaml').write_text(body + 'waves: {type: jonswap, Hs: 4.3, Tp: 13.5, seed: 3, '
                                              'depth: 320}\n')
    calm = run(load_scenario(str(tmp_path / 'calm.yaml')))
    sea = run(load_scenario(str(tmp_path / 'sea.yaml')))
    sea2 = run(load_scenario(str(tmp_path / 'sea.yaml')))
    assert np.array_equal(sea.data, sea2.data)
    assert np.ptp(calm['pitch']) < 1e-7
    assert np.std(sea['pitch']) > 1e-3            # > 0.06 deg of wave-driven pitch
    assert np.std(sea['tower_base_moment']) > 1e6  # > 1 MN m


def test_strip_kinematics_equal_the_airy_sea():
    """The plant's own Airy sum (fixed summation order, no BLAS) equals fwt_env's kinematics:
    both add the same 500 components; 1e-10 of the amplitude covers the different rounding of
    cos(φ − ωt) against exp(i(kx − ωt + φ)) at t up to an hour (ωt ~ 1e4 rad).  The dynamic
    pressure at the Froude-Krylov points is ρ g Σ a cosh(k(z+h))/cosh(kh) cos θ: at the surface
    (z = 0) it is ρ g η, checked against fwt_env's elevation to the same 1e-10."""
    from fwt_env.waves import IrregularSea
    from fwt_compose.wave_kinematics import StripKinematics
    sea = IrregularSea(4.3, 13.5, 320.0, seed=4)
    z = np.linspace(-120.0, -1.0, 40)
    rho_g = 1025.0 * 9.80665
    sk = StripKinematics(sea, z, 0.0, 0.05, chunk=500, pressure_z=[-120.0, 0.0], rho_g=rho_g)
    ks = np.array([0, 1, 499, 500, 12345, 71999])
    u, _, a, _ = sea.kinematics(ks * 0.05, z)
    eta = sea.elevation(ks * 0.05)
    for i, k in enumerate(ks):
        w = sk.at(int(k))
        uu, aa, pp = w[2:42], w[42:82], w[82:]
        assert (w[0], w[1]) == (1.0, 0.0)   # heading along +x
        assert np.max(np.abs(uu - u[i])) < 1e-10 * np.max(np.abs(u))
        assert np.max(np.abs(aa - a[i])) < 1e-10 * np.max(np.abs(a))
        assert abs(pp[1] - rho_g * eta[i]) < 1e-10 * rho_g * np.max(np.abs(eta))


@pytest.mark.parametrize('model', ['4dof', '9dof'])
def test_output_kinematics_equal_the_full_kinematics(turbine, model):
    """output_kinematics (what the sensors and the output channels read, derive.OUTPUT_KIN) gives the entries of
    the full kinematics and leaves every other entry of k alone, at rest and at large displacements and
    velocities. The two generated functions evaluate the same expressions with different common subexpressions
    and association: round-off of a few ulp of the largest term (the hub height, ~100 m, and velocities of
    ~10 m/s), hence 1e-12 of (1 + |value|)."""
    from fwt_sim import derive
    from fwt_sim.model import _eom_module
    m = build_model(turbine, load_platform('spar1', turbine), model=model)
    mod = _eom_module(model)
    n = m.n_dof
    idx = [derive.kin_index(name, n) for name in derive.OUTPUT_KIN]
    rng = np.random.default_rng(18)
    scale = np.array([{'platform_surge': 5.0, 'platform_sway': 5.0, 'platform_heave': 2.0, 'rotor_azimuth': 3.0,
                       'tower_top_fore_aft': 0.8, 'tower_top_side_side': 0.8}.get(c, 0.1) for c in m.dof_names])
    for trial in range(6):
        q = np.zeros(n) if trial == 0 else rng.normal(size=n) * scale
        u = rng.normal(size=n) * scale * 0.3
        full = np.empty(mod.N_KIN)
        mod.kinematics(q, u, m.p, full)
        k = np.full(mod.N_KIN, np.nan)
        mod.output_kinematics(q, u, m.p, k)
        assert np.all(np.abs(k[idx] - full[idx]) <= 1e-12 * (1.0 + np.abs(full[idx]))), (k[idx], full[idx])
        assert np.isnan(np.delete(k, idx)).all()
