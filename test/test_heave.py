"""Axial (end) hydrodynamics of the keel (issue 16 item 1; docs/model.md §8): the end drag
½ρC_d,end A_end |w|w along the hull axis and RAFT's end added mass; spar 1's heave free decay against the
equivalent-linear value of quadratic drag; the 4-DOF model untouched; heave under wind alone."""
import math

import numpy as np
import pytest

from fwt_sim.model import build_model
from fwt_sim.platform import ConfigError, end_heave_damping, load_platform

RHO = 1025.0
G = 9.80665


def test_platform_files_carry_the_end_coefficients(turbine):
    """Spars 1-3: C_d,end = 0.6 ([RAFT] CdEnd) on the keel, A_end = πa²; OC3-Hywind: AxCd = 0 of its
    HydroDyn deck (its heave damping is AddBLin B33), A_end the keel plus the upward taper face."""
    for name, a in (('spar1', 4.0), ('spar2', 5.0), ('spar3', 6.0)):
        p = load_platform(name, turbine)
        assert p.end_drag_coefficient == 0.6
        assert p.end_area == pytest.approx(math.pi * a * a, rel=1e-12)
        assert p.heave_added_mass == pytest.approx(8.0 / 3.0 * RHO * a**3, rel=1e-12)   # unchanged
    p = load_platform('oc3_hywind', turbine)
    assert p.end_drag_coefficient == 0.0
    assert p.end_area == pytest.approx(math.pi / 4 * (9.4**2 + (9.4**2 - 6.5**2)), rel=1e-12)
    assert p.heave_added_mass == 241255.0


def _oc3_variant(tmp_path, hydro_extra, keep_a33=False):
    import yaml
    from fwt_config.schema import config_path
    raw = yaml.safe_load(open(config_path('platforms', 'oc3_hywind.yaml')))
    if not keep_a33:
        del raw['added_mass']['A33']
    raw['hydrodynamics'].update(hydro_extra)
    path = tmp_path / 'oc3_variant.yaml'
    path.write_text(yaml.safe_dump(raw))
    return str(path)


def test_raft_end_added_mass_of_oc3_hywind_is_near_wamit(tmp_path, turbine):
    """RAFT's end added mass ρ C_a,end Σ(π/12)|d_lower³ − d_upper³| with its CaEnd = 0.6 on OC3-Hywind's hull
    (keel 9.4 m: (2/3)πa³; the 9.4 → 6.5 m taper as one face) is 223,243 kg, 7.5 % below WAMIT's infinite-
    frequency A33 = 241,255 kg [BMI]: within 10 %, the accuracy a strip-theory end coefficient can claim."""
    p = load_platform(_oc3_variant(tmp_path, {'end_added_mass_coefficient': 0.6}), turbine)
    expect = 0.6 * RHO * math.pi / 12 * (9.4**3 + (9.4**3 - 6.5**3))
    assert p.heave_added_mass == pytest.approx(expect, rel=1e-12)
    assert p.heave_added_mass == pytest.approx(241255.0, rel=0.10)
    assert 'end added mass' in p.heave_added_mass_origin


def test_bad_end_coefficients_name_file_and_key(tmp_path, turbine):
    """A coefficient out of [0, 5], or an end coefficient beside a given A33: one line naming file and key."""
    path = _oc3_variant(tmp_path, {'end_drag_coefficient': -0.1})
    with pytest.raises(ConfigError) as e:
        load_platform(path, turbine)
    assert path in str(e.value) and 'hydrodynamics.end_drag_coefficient' in str(e.value) and '5' in str(e.value)
    path = _oc3_variant(tmp_path, {'end_added_mass_coefficient': 0.6}, keep_a33=True)
    with pytest.raises(ConfigError) as e:
        load_platform(path, turbine)
    assert path in str(e.value) and 'hydrodynamics.end_added_mass_coefficient' in str(e.value)
    assert 'A33' in str(e.value)


def test_end_drag_leaves_the_4dof_model_and_locked_heave_untouched(turbine):
    """The end drag acts only where heave is a free coordinate: the 4-DOF model's right-hand side is the same,
    bit for bit, with C_d,end = 0.6 and 0 at a pitched, moving state, and so is the 9-DOF one with heave
    locked; with heave free it adds ½ρC_d,end A_end |w|w to the heave force."""
    p = load_platform('spar1', turbine)
    m4 = build_model(turbine, p)
    m40 = build_model(turbine, p, {'end_drag_coefficient': 0.0})
    x = np.array([3.0, 0.08, 0.4, 1.0, 0.6, 0.02, 0.3, 1.2])
    assert np.array_equal(m4.derivatives(x, 14.0, 0.05, 3e4), m40.derivatives(x, 14.0, 0.05, 3e4))
    locked = ('platform_sway', 'platform_heave', 'platform_roll', 'platform_yaw', 'tower_top_side_side')
    m9l = build_model(turbine, p, model='9dof', locked=locked)
    m9l0 = build_model(turbine, p, {'end_drag_coefficient': 0.0}, model='9dof', locked=locked)
    x9 = np.zeros(18)
    x9[0], x9[4], x9[9], x9[13] = 3.0, 0.08, 0.6, 0.02
    assert np.array_equal(m9l.derivatives(x9, 14.0, 0.05, 3e4), m9l0.derivatives(x9, 14.0, 0.05, 3e4))
    # heave free, upright and at rest but for a heave velocity w: the heave force differs by -k|w|w
    m9 = build_model(turbine, p, {'air_density': 0.0}, model='9dof')
    m90 = build_model(turbine, p, {'air_density': 0.0, 'end_drag_coefficient': 0.0}, model='9dof')
    i = m9.dof('platform_heave')
    x9 = np.zeros(18)
    x9[9 + i] = -0.5
    M = m9.mass_matrix(x9[:9])
    dq = M @ (m9.derivatives(x9, 0.0, 0.0, 0.0)[9:] - m90.derivatives(x9, 0.0, 0.0, 0.0)[9:])
    k = 0.5 * RHO * 0.6 * math.pi * 16.0
    assert dq[i] == pytest.approx(k * 0.25, rel=1e-9)      # w = -0.5 m/s: the drag pushes up
    assert np.max(np.abs(np.delete(dq, i))) < 1e-6 * k * 0.25


def _heave_decay(model, amplitude, duration, dt=0.05):
    """Free heave decay from the still-water equilibrium: (times, heave − equilibrium)."""
    x = np.zeros(model.n_state)
    for _ in range(int(300.0 / dt)):        # settle into the still-water equilibrium
        x = model.advance(x, dt, 2, 0.0, 0.0, 0.0, 0.0)
    i = model.dof('platform_heave')
    x_eq = x[i]
    x[i] += amplitude
    ys = np.empty(int(duration / dt))
    for j in range(ys.size):
        x = model.advance(x, dt, 2, 0.0, 0.0, 0.0, 0.0)
        ys[j] = x[i] - x_eq
    return dt * np.arange(1, ys.size + 1), ys


def _peaks(t, y):
    """Extrema of y (parabola through the three samples around each): (times, |values|)."""
    k = np.nonzero((np.abs(y[1:-1]) >= np.abs(y[:-2])) & (np.abs(y[1:-1]) > np.abs(y[2:])))[0] + 1
    y0, y1, y2 = y[k - 1], y[k], y[k + 1]
    den = y0 - 2 * y1 + y2
    s = 0.5 * (y0 - y2) / den
    return t[k] + s * (t[1] - t[0]), np.abs(y1 - 0.25 * (y0 - y2) * s)


def test_spar1_heave_free_decay_matches_quadratic_end_drag(turbine, capsys):
    """Spar 1, 9-DOF, rotor parked without aerodynamics, still water, heave released 3 m from equilibrium.

    Quadratic drag c|ż|ż (c = ½ρC_d,end πa² = 15,457 kg/m) on a lightly damped oscillator of mass
    M = m + A33 removes (8/3) c ω² X³ per cycle, so 1/X grows by (4/3) c/M per half cycle, and the
    logarithmic decrement per cycle at amplitude X is δ = (8/3)(c/M) X = 2π ζ_eq with the equivalent-linear
    ζ_eq = 4cX/(3πM) (Borgman). Nothing else damps heave here: without the end drag 1/X stays constant.
    Tolerance 1 % on the slope: the averaging over a cycle is exact to O(δ²) = 3e-4 (δ = 0.017 at 3 m),
    the peaks are interpolated to 1e-5 m (measured agreement 3e-5). The period equals the hydrostatic
    estimate 2π√(M/(ρ g A_wp)) to 0.2 % (the damping shifts it by ζ² = 1e-5; the static pitch of
    4e-4 rad couples heave to pitch at second order; measured 0.001 %).  Without the end drag the amplitude
    stays within 1e-3 over 10 cycles (measured 1.3e-4: RK4 and the exchange with the other coordinates)."""
    p = load_platform('spar1', turbine)
    m = build_model(turbine, p, {'air_density': 0.0}, model='9dof')
    t, y = _heave_decay(m, 3.0, 480.0)
    tp, xp = _peaks(t, y)
    M = m.system_mass + p.heave_added_mass
    c = 0.5 * RHO * p.end_drag_coefficient * p.end_area
    slope = np.polyfit(np.arange(xp.size), 1.0 / xp, 1)[0]
    assert slope == pytest.approx(4.0 / 3.0 * c / M, rel=0.01)
    # logarithmic decrement per cycle against 2π ζ_eq at the geometric-mean amplitude of the cycle
    delta = np.log(xp[:-2] / xp[2:])
    x_mid = np.sqrt(xp[:-2] * xp[2:])
    zeta_eq = 4.0 * c * x_mid / (3.0 * math.pi * M)
    assert np.max(np.abs(delta / (2 * math.pi * zeta_eq) - 1.0)) < 0.01
    # ζ_eq is the linear damping end_heave_damping gives at U_a = ωX over 2Mω
    T_est = 2 * math.pi * math.sqrt(M / (RHO * G * p.waterplane_area))
    w = 2 * math.pi / T_est
    assert end_heave_damping(p, RHO, w * 3.0) / (2 * M * w) == pytest.approx(4 * c * 3.0 / (3 * math.pi * M),
                                                                             rel=1e-12)
    T = 2.0 * float(np.mean(np.diff(tp)))
    assert T == pytest.approx(T_est, rel=0.002)
    m0 = build_model(turbine, p, {'air_density': 0.0, 'end_drag_coefficient': 0.0}, model='9dof')
    _, y0 = _heave_decay(m0, 3.0, 480.0)
    _, xp0 = _peaks(t, y0)
    assert abs(xp0[-1] / xp0[0] - 1.0) < 1e-3    # RK4 at 25 ms and the exchange with the other coordinates
    with capsys.disabled():
        print(f'\n  spar 1 heave decay: T {T:.3f} s (estimate {T_est:.3f} s), zeta_eq = {4 * c / (3 * math.pi * M):.5f}'
              f' per m of amplitude; amplitude after {xp.size // 2} cycles {xp[-1]:.3f} m (without end drag '
              f'{xp0[-1]:.3f} m)')


def test_heave_under_wind_alone(turbine, capsys):
    """Spar 1, 9-DOF, baseline controller, IEC class A turbulence at 16 m/s (seed 1), still water, 1 h.

    The shaft tilt turns the thrust fluctuations into a heave force at the 23.9 s heave resonance. With
    the end drag (C_d,end = 0.6) the heave standard deviation is below 0.95 of that without it on the same
    wind (measured 0.379 against 0.414 m: stochastic linearization, b = √(8/π) c σ_ż, gives only
    ζ ≈ 6e-4 at σ = 0.38 m) and its growth from the first to the second half is below 1.2 (measured 1.09;
    without the drag 1.13). The end drag alone does not bring the heave far below 0.4 m: a linear heave
    damping as OC3-Hywind's AddBLin B33 = 1.3e5 N s/m (ζ = 3.4 % on spar 1) does, to below 0.15 m
    (measured 0.110 m, halves 0.119 and 0.101 m)."""
    from fwt_compose.scenario import build_model_for, load_scenario
    from fwt_compose.simulate import run
    scn = load_scenario('turbulent', {'waves': {'type': 'none'}, 'variant': {'model': '9dof'}, 'duration': 3600.0,
                                      'wind': {'type': 'turbulent', 'mean': 16.0, 'class': 'A', 'seed': 1,
                                               'duration': 3660.0, 'dt': 0.05}})
    base = build_model_for(scn)
    assert base.platform.name == 'spar1' and base.platform.end_drag_coefficient == 0.6
    B = np.zeros((6, 6))
    B[2, 2] = 1.3e5
    sd = {}
    for label, ov in (('drag', {}), ('none', {'end_drag_coefficient': 0.0}),
                      ('B33', {'linear_damping': B, 'linear_damping_z': 0.0})):
        r = run(scn, model=build_model(base.turbine, base.platform, ov, model='9dof'))
        assert not r.stopped_early
        h = np.asarray(r['heave'])
        n = h.size // 2
        sd[label] = (float(np.std(h)), float(np.std(h[:n])), float(np.std(h[n:])))
    assert sd['drag'][0] < 0.95 * sd['none'][0], sd
    assert sd['drag'][2] < 1.2 * sd['drag'][1], sd
    assert sd['B33'][0] < 0.15 and sd['B33'][2] < 1.2 * sd['B33'][1], sd
    with capsys.disabled():
        print('\n  heave std under wind alone, 1 h [m] (all, 1st half, 2nd half): '
              + '; '.join(f'{k} ' + ' '.join(f'{v:.3f}' for v in vals) for k, vals in sd.items()))
