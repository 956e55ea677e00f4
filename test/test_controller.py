"""Tests of fwt_controller: DISCON port (onshore and OC3-Hywind), gain design, parameter files, floating feedback.

Reference values are from /work/shared/reference/model_data.md (§1.3 baseline controller, §2.5 OC3-Hywind,
§7 consistency checks). Each tolerance is justified where it is used.
"""
from __future__ import annotations

import math
import os
import re

import pytest

from fwt_controller import (BaselineController, BaselineParams, Command, Measurement, NacelleFeedbackController,
                            closed_loop_drivetrain, kp_ki_to_kp_ti, kp_ti_to_kp_ki, load_controller_params,
                            nacelle_feedback_gain, pole_placement_gains)
from fwt_config.schema import ConfigError

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OC3 = os.path.join(ROOT, 'config', 'controller', 'nrel5mw_oc3.yaml')
ONSHORE = os.path.join(ROOT, 'config', 'controller', 'nrel5mw_onshore.yaml')

# NREL 5-MW design inputs of the DISCON gains (model_data.md §1.3 "Design basis of the gains", §7 item 3)
J_DT = 43_784_725.0               # kg·m², drivetrain inertia on the LSS
OMEGA0 = 12.1 * 2.0 * math.pi / 60.0   # rad/s, rated rotor speed
N_GEAR = 97.0
DP_DTHETA0 = -25.52e6             # W/rad at zero pitch
ZETA = 0.7


@pytest.fixture(scope='module')
def oc3():
    return load_controller_params(OC3)


@pytest.fixture(scope='module')
def onshore():
    return load_controller_params(ONSHORE)


def rel(a, b):
    return abs(a - b) / abs(b)


# --------------------------------------------------------------------------------------------- gains

def test_gain_conversions_roundtrip_and_oc3_values():
    KP, KI = kp_ti_to_kp_ki(0.006275604, 7.0)
    assert KP == 0.006275604
    # DISCON-OC3 PC_KP/PC_KI = 6.9999997 s, so Ti = 7.0 reproduces PC_KI only to ~5e-8 relative.
    assert rel(KI, 0.0008965149) < 1e-6
    kp, Ti = kp_ki_to_kp_ti(0.01882681, 0.008068634)
    assert kp == 0.01882681
    assert rel(Ti, 2.3333330) < 1e-6
    # conversions are exact inverses up to one rounding of a division (1e-15 relative)
    for kp0, Ti0 in ((0.004, 10.0), (0.05, 3.3), (0.0188, 2.33)):
        k2, T2 = kp_ki_to_kp_ti(*kp_ti_to_kp_ki(kp0, Ti0))
        assert k2 == kp0 and rel(T2, Ti0) < 1e-15
    with pytest.raises(ValueError):
        kp_ti_to_kp_ki(0.01, 0.0)
    with pytest.raises(ValueError):
        kp_ki_to_kp_ti(0.01, 0.0)


@pytest.mark.parametrize('omega_n, KP_ref, KI_ref', [
    (0.6, 0.01882681, 0.008068634),     # [DISCON] onshore
    (0.2, 0.006275604, 0.0008965149),   # [DISCON-OC3]
])
def test_pole_placement_reproduces_discon_gains(omega_n, KP_ref, KI_ref):
    KP, KI = pole_placement_gains(omega_n, ZETA, DP_DTHETA0, J_DT, OMEGA0, N_GEAR)
    # The design inputs are rounded in the report (−25.52 MW/rad, 12.1 rpm); they reproduce the DISCON gains
    # to 3.1e-5 relative (model_data.md §7), so 1e-4 is the tolerance the brief sets with ~3x margin.
    assert rel(KP, KP_ref) < 1e-4
    assert rel(KI, KI_ref) < 1e-4


def test_closed_loop_drivetrain_inverts_pole_placement(oc3, onshore):
    for wn, z in ((0.2, 0.7), (0.6, 0.7), (0.35, 0.3)):
        KP, KI = pole_placement_gains(wn, z, DP_DTHETA0, J_DT, OMEGA0, N_GEAR)
        wn2, z2 = closed_loop_drivetrain(KP, KI, DP_DTHETA0, J_DT, OMEGA0, N_GEAR)
        assert rel(wn2, wn) < 1e-12 and rel(z2, z) < 1e-12   # pure algebra: only rounding error
    # shipped gains -> design point, to the same 1e-4 as above
    for p, wn in ((oc3, 0.2), (onshore, 0.6)):
        wn2, z2 = closed_loop_drivetrain(p.KP, p.KI, DP_DTHETA0, J_DT, OMEGA0, N_GEAR)
        assert rel(wn2, wn) < 1e-4 and rel(z2, ZETA) < 1e-4
    with pytest.raises(ValueError):
        pole_placement_gains(0.2, 0.7, +1e6, J_DT, OMEGA0, N_GEAR)   # wrong sign of dP/dtheta


def test_nacelle_feedback_gain_value():
    # ∂P/∂v and ∂P/∂θ at 16 m/s from the shipped Cp table (see floating_feedback.py): k = 1.396/52.74
    assert abs(nacelle_feedback_gain(1.396e6, -52.74e6) - 0.0265) < 5e-5   # the default is rounded to 3 digits


# --------------------------------------------------------------------------------------------- parameters

def test_shipped_files_load_with_model_data_values(oc3, onshore):
    for p in (oc3, onshore):
        assert p.rated_gen_speed == 122.9096           # PC_RefSpd
        assert p.gearbox_ratio == 97.0
        assert p.dt == 0.05
        assert p.gain_corner_pitch == 0.1099965
        assert p.max_pitch_rate == 0.1396263 and p.max_pitch == 1.570796 and p.min_pitch == 0.0
        # 43 093.55 N·m in model_data (rounded to 0.01 N·m); VS_RtPwr/PC_RefSpd = 43 093.542, so 1e-6 relative
        assert rel(p.rated_torque, 43_093.55) < 1e-6
        assert abs(p.sync_speed - 110.6186) < 1e-4     # VS_SySp, given to 4 decimals
        assert abs(p.slope15 - 921.83) < 0.01          # region-1½ slope, given to 2 decimals
    assert oc3.region3_law == 'constant_torque' and onshore.region3_law == 'constant_power'
    assert oc3.KP == 0.006275604 and rel(oc3.KI, 0.0008965149) < 1e-6
    assert onshore.KP == 0.01882681 and onshore.KI == 0.008068634
    assert rel(oc3.Ti, 7.0) < 1e-12


def test_region2_to_2half_boundary(oc3, onshore):
    # model_data.md §1.3: 119.0138 rad/s (onshore), 119.113 rad/s (OC3), derived from the DISCON formulas;
    # tolerances are half a unit of the last quoted digit.
    assert abs(onshore.transition_speed - 119.0138) < 5e-5
    assert abs(oc3.transition_speed - 119.113) < 5e-4
    c = BaselineController(onshore)
    # "torque 33,035 N·m" at that boundary, quoted to 1 N·m
    assert abs(c.steady_torque(onshore.transition_speed) - 33_035.0) < 1.0


@pytest.mark.parametrize('which', ['oc3', 'onshore'])
def test_torque_law_regions_and_continuity(which, oc3, onshore):
    p = oc3 if which == 'oc3' else onshore
    c = BaselineController(p)
    T = c.steady_torque
    eps = 1e-7   # rad/s; steps either side of each boundary
    bounds = [(p.cut_in_speed, 1.0, 1.5), (p.region2_speed, 1.5, 2.0), (p.transition_speed, 2.0, 2.5),
              (p.vs_rated_speed, 2.5, 3.0)]
    max_slope = max(p.slope15, p.slope25, 2 * p.region2_k * p.vs_rated_speed, p.rated_power / 100.0 ** 2)
    for w, below, above in bounds:
        assert c.torque_region(w - eps) == below and c.torque_region(w + eps) == above
        # continuity: the jump across a boundary is no larger than the steepest slope times 2·eps (1e-3 N·m),
        # plus float rounding of ~1e-11 N·m
        assert abs(T(w + eps) - T(w - eps)) <= max_slope * 2 * eps + 1e-9
    # values inside each region, straight from the DISCON formulas
    assert T(50.0) == 0.0
    assert T(80.0) == pytest.approx(p.slope15 * (80.0 - p.cut_in_speed), rel=1e-15)
    assert T(100.0) == pytest.approx(p.region2_k * 100.0 ** 2, rel=1e-15)
    assert T(120.0) == pytest.approx(p.slope25 * (120.0 - p.sync_speed), rel=1e-15)
    if which == 'oc3':
        # constant torque at and above VS_RtGnSp, and when pitch >= VS_Rgn3MP whatever the speed
        for w in (p.vs_rated_speed, p.rated_gen_speed, 130.0):
            assert T(w) == p.rated_torque
        assert T(100.0, pitch=p.region3_min_pitch) == p.rated_torque
        assert rel(T(p.vs_rated_speed - eps), 43_093.55) < 1e-6
    else:
        for w in (p.vs_rated_speed, p.rated_gen_speed, 130.0):
            assert T(w) == pytest.approx(p.rated_power / w, rel=1e-15)
        # 5 296 610/100 = 52 966 N·m > VS_MaxTq, so the cap holds
        assert T(100.0, pitch=p.region3_min_pitch) == p.max_torque
        assert T(0.0, pitch=0.1) == p.max_torque   # no division by zero
    # region 3 is chosen below VS_Rgn3MP only by speed
    assert c.torque_region(100.0, pitch=0.999 * p.region3_min_pitch) == 2.0


# --------------------------------------------------------------------------------------------- dynamics

def run_const(c, gen_speed, pitch_meas=None, n=1, t0=0.0, nacelle_velocity=0.0):
    """n steps at a constant speed; the measured pitch follows the command (ideal actuator) unless given."""
    out = []
    pitch = c.state[2]
    for k in range(n):
        cmd = c.step(Measurement(t0 + k * c.dt, gen_speed, pitch if pitch_meas is None else pitch_meas,
                                 nacelle_velocity))
        pitch = cmd.pitch
        out.append(cmd)
    return out


@pytest.mark.parametrize('cls', [BaselineController, NacelleFeedbackController])
@pytest.mark.parametrize('which', ['oc3', 'onshore'])
def test_steady_state_is_kept(cls, which, oc3, onshore):
    p = oc3 if which == 'oc3' else onshore
    for theta0 in (0.0, 0.05, 0.2089, 0.4):
        c = cls(p)
        c.reset(p.rated_gen_speed, theta0, p.rated_torque)
        cmds = run_const(c, p.rated_gen_speed, n=2000)   # 100 s
        # The speed error is exactly zero and the integrator reproduces θ0 up to one rounding of
        # GK·KI·(θ0/(GK·KI)) (~1e-17 rad), so the pitch command stays within 1e-12 rad. The torque is the
        # rated torque up to one rounding of VS_RtPwr/ω (relative 1e-16), checked to 1e-12 relative.
        assert max(abs(cm.pitch - theta0) for cm in cmds) < 1e-12
        assert max(abs(cm.gen_torque - p.rated_torque) for cm in cmds) < 1e-12 * p.rated_torque


def test_first_call_initialises_like_discon(oc3):
    c = BaselineController(oc3)
    cmd = c.step(Measurement(0.0, oc3.rated_gen_speed, 0.15))
    assert abs(cmd.pitch - 0.15) < 1e-12
    assert cmd.gen_torque == oc3.rated_torque
    assert c.state[0] == oc3.rated_gen_speed


def test_filter_step_response_matches_exponential(oc3):
    for dt in (0.05, 0.0125):
        c = BaselineController(oc3, dt=dt)
        assert c.params.dt == dt
        w0, w1 = 100.0, 110.0
        c.reset(w0, 0.0, c.steady_torque(w0))
        wc = 2.0 * math.pi * 0.25   # 0.25 Hz corner (1.570796 rad/s in DISCON, 7 digits)
        for k in range(1, 400):
            c.step(Measurement(k * dt, w1, 0.0))
            expected = w1 + (w0 - w1) * math.exp(-1.570796 * k * dt)
            # the recursion is exact for sampled exp(−ω_c·t); accumulated rounding is < 1e-12 rad/s
            assert abs(c.state[0] - expected) < 1e-10
        # and the corner is the 0.25 Hz of the reference to DISCON's 7 digits
        assert rel(oc3.corner_freq, wc) < 1e-6


def test_integrator_antiwindup_below_rated(oc3):
    c = BaselineController(oc3)
    p = oc3
    w_low = 115.0   # region 2½, below PC_RefSpd: speed error −7.9 rad/s for 100 s
    c.reset(w_low, 0.0, c.steady_torque(w_low))
    cmds = run_const(c, w_low, n=2000)
    assert all(cm.pitch == 0.0 for cm in cmds)
    assert c.state[1] == 0.0          # held at PC_MinPit/(GK·KI) = 0, not wound to −790 rad·s
    # raise the speed above rated: pitch must move on the very sample the filtered error turns positive
    w_high = p.rated_gen_speed + 2.0
    for k in range(200):
        wf_before = c.state[0]
        cmd = c.step(Measurement(100.0 + k * p.dt, w_high, c.state[2]))
        wf = c.state[0]
        if wf > p.rated_gen_speed:
            e = wf - p.rated_gen_speed
            # integral restarts from 0; GK(0) = 1, so θ = KP·e + KI·e·dt (exact to rounding, 1e-15 rad)
            assert wf_before <= p.rated_gen_speed
            assert cmd.pitch == pytest.approx(p.KP * e + p.KI * e * p.dt, abs=1e-15)
            assert cmd.pitch > 0.0
            break
        assert cmd.pitch == 0.0
    else:
        pytest.fail('filtered speed never exceeded rated')


@pytest.mark.parametrize('ref', ['command', 'measured'])
def test_pitch_rate_and_position_limits(ref, oc3):
    p = BaselineParams.from_dict({**oc3.to_dict(), 'pitch_rate_reference': ref})
    c = BaselineController(p)
    dmax = p.max_pitch_rate * p.dt   # 8 deg/s · 0.05 s = 0.00698 rad per sample
    c.reset(p.rated_gen_speed, 0.1, p.rated_torque)
    prev = 0.1
    saturated = 0
    for k in range(400):
        w = p.rated_gen_speed + (30.0 if k < 200 else -60.0)   # large errors both ways
        meas = prev if ref == 'command' else 0.5 * prev         # 'measured': a lagging actuator
        cmd = c.step(Measurement(k * p.dt, w, meas))
        base = prev if ref == 'command' else meas
        # rate limit against the reference pitch, with 1e-15 rad for the float addition
        assert abs(cmd.pitch - base) <= dmax + 1e-15
        assert p.min_pitch <= cmd.pitch <= p.max_pitch
        saturated += abs(abs(cmd.pitch - base) - dmax) < 1e-15
        prev = cmd.pitch
    assert saturated >= 10   # the limit was actually active for several samples
    assert prev == p.min_pitch   # driven to the lower stop by the negative error


def test_torque_rate_limit(oc3):
    c = BaselineController(oc3)
    c.reset(oc3.rated_gen_speed, 0.1, 0.0)        # torque far from the rated 43 kN·m
    dmax = oc3.max_torque_rate * oc3.dt            # 750 N·m per sample
    last = 0.0
    for cmd in run_const(c, oc3.rated_gen_speed, n=50):
        # 1e-12 relative: one rounding of last + dmax per sample
        assert abs(cmd.gen_torque - last) <= dmax * (1 + 1e-12)
        last = cmd.gen_torque
    assert last == pytest.approx(50 * dmax, rel=1e-12)   # 37.5 kN·m: still ramping, limit active throughout
    cmds = run_const(c, oc3.rated_gen_speed, n=20)
    assert cmds[-1].gen_torque == oc3.rated_torque       # reaches the rated torque and stays


def test_gain_factor_and_small_signal_factor(oc3):
    c = BaselineController(oc3)
    assert c.gain_factor(0.0) == 1.0
    assert c.gain_factor(oc3.gain_corner_pitch) == pytest.approx(0.5, rel=1e-15)   # definition of θ_K
    assert c.small_signal_gain_factor(oc3.gain_corner_pitch) == pytest.approx(1 / 3, rel=1e-15)


# --------------------------------------------------------------------------------------------- closed loop

def simulate_rigid_rotor(c, p, theta0, dist_frac, T, dP_dtheta_at, sub=20):
    """J·dΩ/dt = N·Tg_rated + d + (∂P/∂θ(θ0)/Ω0)·(θ − θ0) − N·Tg, ideal pitch actuator.

    d = dist_frac·N·Tg_rated is a step in aerodynamic torque at t = 0 (a wind step). Returns [(t, Δω_gen)].
    """
    Om0 = p.rated_gen_speed / N_GEAR
    Tg = p.rated_torque
    d = dist_frac * N_GEAR * Tg
    slope = dP_dtheta_at / Om0
    c.reset(p.rated_gen_speed, theta0, Tg)
    Om, th, t, h = Om0, theta0, 0.0, p.dt / sub
    out = []
    for _ in range(int(round(T / p.dt))):
        cmd = c.step(Measurement(t, N_GEAR * Om, th))
        th = cmd.pitch
        for _ in range(sub):
            Om += h * (N_GEAR * Tg + d + slope * (th - theta0) - N_GEAR * cmd.gen_torque) / J_DT
        t += p.dt
        out.append((t, N_GEAR * (Om - Om0), th))
    return out


@pytest.mark.parametrize('which', ['oc3', 'onshore'])
def test_closed_loop_rigid_rotor_settles_to_rated(which, oc3, onshore):
    p = oc3 if which == 'oc3' else onshore
    theta0 = 0.2089   # trim pitch at 16 m/s
    dPdth = DP_DTHETA0 * (1.0 + theta0 / p.gain_corner_pitch)   # ∂P/∂θ grows like 1/GK (DISCON's premise)
    hist = simulate_rigid_rotor(BaselineController(p), p, theta0, 0.10, 300.0, dPdth)
    t_end, err_end, th_end = hist[-1]
    # after 300 s (about 25 time constants 1/(ζω_n) even at the reduced small-signal bandwidth) the speed is back at
    # rated: 1e-4 rad/s is 1e-6 of rated
    assert abs(err_end) < 1e-4
    # the pitch settles where the extra 10 % aerodynamic torque is cancelled (linear plant, exact),
    # to 1e-6 rad because the speed error is not yet exactly zero
    th_expected = theta0 + 0.10 * N_GEAR * p.rated_torque / (-dPdth / (p.rated_gen_speed / N_GEAR))
    assert abs(th_end - th_expected) < 1e-6
    assert max(abs(e) for _, e, _ in hist) < 0.1 * p.rated_gen_speed   # no runaway on the way


@pytest.mark.parametrize('which, theta0', [('oc3', 0.0), ('oc3', 0.2), ('onshore', 0.0), ('onshore', 0.2)])
def test_closed_loop_matches_pole_placement_design(which, theta0, oc3, onshore):
    """With the filter made negligible, the rigid-rotor response equals the 2nd-order design.

    ΔΩ(t) = d/(J·ω_d)·exp(−ζω_n t)·sin(ω_d t) for a torque step d, with (ω_n, ζ) from closed_loop_drivetrain
    reduced by √((1+x)/(1+2x)), x = θ0/θ_K (the DISCON small-signal scheduling; x = 0 at zero pitch).
    """
    p0 = oc3 if which == 'oc3' else onshore
    # 100 rad/s corner: at dt = 0.05 s the filter lag is ~0.3 ms; constant torque removes the torque feedback
    p = BaselineParams.from_dict({**p0.to_dict(), 'CornerFreq': 100.0, 'region3_law': 'constant_torque'})
    x = theta0 / p.gain_corner_pitch
    wn, z = closed_loop_drivetrain(p.KP, p.KI, DP_DTHETA0, J_DT, p.rated_gen_speed / N_GEAR, N_GEAR)
    f = math.sqrt((1 + x) / (1 + 2 * x))
    wn, z = wn * f, z * f
    wd = wn * math.sqrt(1 - z * z)
    dist = 0.001   # 0.1 % torque step: pitch moves < 2e-4 rad, so GK stays constant to < 0.5 %
    hist = simulate_rigid_rotor(BaselineController(p), p, theta0, dist, 10.0 / wn, DP_DTHETA0 * (1 + x))
    d = dist * N_GEAR * p.rated_torque
    amp = N_GEAR * d / (J_DT * wd)
    peak = max(abs(e) for _, e, _ in hist)
    dev = max(abs(e - amp * math.exp(-z * wn * t) * math.sin(wd * t)) for t, e, _ in hist)
    # The zero-order hold and the one-sample controller delay (0.05 s against time constants 1/(ζω_n) of
    # 2.4–12 s), plus the residual GK variation, give 0.15–1.1 % of the peak in trial runs. The largest value is
    # for the onshore gains, which have the shortest time constant. 2 % leaves margin. The unreduced design (f = 1)
    # misses by more than 50 % at θ0 = 0.2, so this also pins DISCON's scheduling behaviour.
    assert dev < 0.02 * peak


# --------------------------------------------------------------------------------------------- floating feedback

def test_nacelle_feedback_same_as_baseline_without_motion(oc3):
    a, b = BaselineController(oc3), NacelleFeedbackController(oc3)
    for c in (a, b):
        c.reset(oc3.rated_gen_speed, 0.2, oc3.rated_torque)
    for k in range(600):
        w = oc3.rated_gen_speed + 3.0 * math.sin(0.3 * k * oc3.dt)
        ca = a.step(Measurement(k * oc3.dt, w, a.state[2]))
        cb = b.step(Measurement(k * oc3.dt, w, b.state[2], 0.0))
        assert ca == cb   # bitwise: the extra term is exactly zero


def test_nacelle_feedback_sign_size_and_limits(oc3):
    c = NacelleFeedbackController(oc3)
    assert c.k_nv == 0.0265
    theta0 = 0.2
    c.reset(oc3.rated_gen_speed, theta0, oc3.rated_torque)
    cmd = c.step(Measurement(0.0, oc3.rated_gen_speed, theta0, 0.1))
    # moving downwind -> pitch towards feather by k_nv·ẋ (2.65e-3 rad < rate limit 6.98e-3 rad per sample)
    assert cmd.pitch == pytest.approx(theta0 + 0.0265 * 0.1, abs=1e-12)
    # override the gain; a large velocity hits the rate limit, never exceeds it
    c2 = NacelleFeedbackController(oc3, k_nv=0.1)
    c2.reset(oc3.rated_gen_speed, theta0, oc3.rated_torque)
    cmd2 = c2.step(Measurement(0.0, oc3.rated_gen_speed, theta0, 5.0))
    assert cmd2.pitch == pytest.approx(theta0 + oc3.max_pitch_rate * oc3.dt, abs=1e-15)
    with pytest.raises(ConfigError, match="k_nv"):
        NacelleFeedbackController(oc3, k_nv=5.0)
    # the YAML key is honoured, and the baseline ignores it
    p = load_controller_params(OC3, {'k_nv': 0.05})
    assert NacelleFeedbackController(p).k_nv == 0.05
    b = BaselineController(p)
    b.reset(p.rated_gen_speed, theta0, p.rated_torque)
    assert abs(b.step(Measurement(0.0, p.rated_gen_speed, theta0, 1.0)).pitch - theta0) < 1e-12


def simulate_platform(cls, params, T=400.0, x0=1.0):
    """Rotor + nacelle-surge model linearised at 16 m/s; returns (max |x| in 300–400 s, max |Δω_gen|).

    Aerodynamic derivatives at 16 m/s, rated speed, θ0 = 0.2089 rad, from the shipped Cp/Ct table (ρ = 1.225):
    ∂P/∂v = 1.396 MW/(m/s), ∂P/∂θ = −52.74 MW/rad, ∂Q/∂Ω = −7.31 MN·m/(rad/s), ∂T/∂v = 76.9 kN/(m/s),
    ∂T/∂θ = −3.895 MN/rad. Platform: equivalent hub mass 3.3e6 kg, mode 0.21 rad/s (OC3 pitch ≈ 0.034 Hz),
    1 % structural/hydro damping. Wind is steady; the motion starts from x = x0.
    """
    Om0 = params.rated_gen_speed / N_GEAR
    th0 = 0.2089
    dPdv, dPdth, dQdOm = 1.396e6, -52.74e6, -7.31e6
    dTdv, dTdth = 76.9e3, -3895e3
    M, wp = 3.3e6, 0.21
    K, C = M * wp * wp, 2 * 0.01 * M * wp
    c = cls(params)
    Tg = params.rated_torque
    c.reset(params.rated_gen_speed, th0, Tg)
    Om, x, xd, th, t = Om0, x0, 0.0, th0, 0.0
    sub = 10
    h = params.dt / sub
    xs, es = [], []
    for _ in range(int(T / params.dt)):
        cmd = c.step(Measurement(t, N_GEAR * Om, th, xd))
        th = cmd.pitch
        for _ in range(sub):
            vr = -xd
            Q = N_GEAR * Tg + dPdv / Om0 * vr + dPdth / Om0 * (th - th0) + dQdOm * (Om - Om0)
            F = dTdv * vr + dTdth * (th - th0)
            Om += h * (Q - N_GEAR * cmd.gen_torque) / J_DT
            xdd = (F - C * xd - K * x) / M
            x += h * xd
            xd += h * xdd
        t += params.dt
        xs.append(x)
        es.append(N_GEAR * (Om - Om0))
    late = max(abs(v) for v in xs[int(300 / params.dt):])
    return late, max(abs(e) for e in es)


def test_nacelle_feedback_damps_platform_mode(oc3):
    base_amp, base_err = simulate_platform(BaselineController, oc3)
    fb_amp, fb_err = simulate_platform(NacelleFeedbackController, oc3)
    # OC3 gains alone are (weakly) stable on this model: ~5 % of the initial offset left after 300 s
    assert base_amp < 0.1
    # trial runs: 0.73 % with the feedback, 4.9 % without; require at least a factor 2
    assert fb_amp < 0.5 * base_amp
    # price: larger rotor-speed excursion, but still a few percent of rated (trial run: 2.3 rad/s = 1.9 %)
    assert fb_err < 0.03 * oc3.rated_gen_speed


# --------------------------------------------------------------------------------------------- config errors

def write_variant(tmp_path, edit, src=OC3, name='bad.yaml'):
    text = open(src, encoding='utf-8').read()
    path = tmp_path / name
    path.write_text(edit(text), encoding='utf-8')
    return str(path)


def test_bad_value_names_file_key_and_range(tmp_path):
    path = write_variant(tmp_path, lambda s: re.sub(r'PC_RefSpd: [0-9.]+', 'PC_RefSpd: -5.0', s))
    with pytest.raises(ConfigError) as ei:
        load_controller_params(path)
    msg = str(ei.value)
    assert path in msg and "'PC_RefSpd'" in msg and '(0, 1000] rad/s' in msg


def test_bad_type_unknown_and_missing_keys(tmp_path):
    path = write_variant(tmp_path, lambda s: s.replace('VS_MaxRat: 15000.0', 'VS_MaxRat: fast'))
    with pytest.raises(ConfigError, match=r"'VS_MaxRat'.*not a number.*\(0, 1e\+09\] N\*m/s"):
        load_controller_params(path)
    path = write_variant(tmp_path, lambda s: s + 'PC_Kp: 0.1\n', name='unknown.yaml')
    with pytest.raises(ConfigError, match=r"'PC_Kp': unknown key; accepted keys here: .*PC_KK"):
        load_controller_params(path)
    path = write_variant(tmp_path, lambda s: re.sub(r'\nVS_SlPc:[^\n]*', '', s), name='missing.yaml')
    with pytest.raises(ConfigError, match=r"'VS_SlPc': missing; expected a number in \(0, 100\] %"):
        load_controller_params(path)
    path = write_variant(tmp_path, lambda s: s.replace('constant_torque\n', 'constant_speed\n'), name='law.yaml')
    with pytest.raises(ConfigError, match=r"'region3_law'.*'constant_torque', 'constant_power'"):
        load_controller_params(path)


def test_gain_block_needs_exactly_one_pair(tmp_path):
    both = write_variant(tmp_path, lambda s: s.replace('  Ti: 7.0', '  Ti: 7.0\n  KI: 0.001'), name='both.yaml')
    with pytest.raises(ConfigError, match=r"'gains': give exactly one complete pair"):
        load_controller_params(both)
    half = write_variant(tmp_path, lambda s: re.sub(r'\n  Ti:[^\n]*', '', s), name='half.yaml')
    with pytest.raises(ConfigError, match=r"'gains': give exactly one complete pair.*got kp"):
        load_controller_params(half)
    badti = write_variant(tmp_path, lambda s: s.replace('  Ti: 7.0', '  Ti: 0.0'), name='ti.yaml')
    with pytest.raises(ConfigError, match=r"'gains.Ti': 0 is out of range; expected a number in \[0.1, 1000\] s"):
        load_controller_params(badti)
    other = write_variant(tmp_path, lambda s: s.replace('  Ti: 7.0', '  Td: 7.0'), name='td.yaml')
    with pytest.raises(ConfigError, match=r"'gains.Td': unknown key"):
        load_controller_params(other)


def test_cross_checks_from_discon(tmp_path):
    path = write_variant(tmp_path, lambda s: re.sub(r'VS_Rgn2Sp: [0-9.]+', 'VS_Rgn2Sp: 60.0', s))
    with pytest.raises(ConfigError, match=r"'VS_Rgn2Sp', 'VS_CtInSp'.*must be greater than"):
        load_controller_params(path)
    path = write_variant(tmp_path, lambda s: re.sub(r'VS_MaxTq: [0-9.]+', 'VS_MaxTq: 40000.0', s), name='t.yaml')
    with pytest.raises(ConfigError, match=r"'VS_MaxTq'.*must not be less than"):
        load_controller_params(path)


def test_overrides(oc3):
    p = load_controller_params(OC3, {'kp': 0.01, 'Ti': 20.0})
    assert p.KP == 0.01 and p.KI == pytest.approx(0.0005, rel=1e-15)
    p = load_controller_params(OC3, {'KP': 0.02, 'KI': 0.004, 'dt': 0.1})
    assert (p.KP, p.KI, p.dt) == (0.02, 0.004, 0.1)
    # one member of a pair keeps the other member of its own pair
    p = load_controller_params(OC3, {'Ti': 14.0})
    assert p.KP == oc3.KP and p.Ti == pytest.approx(14.0, rel=1e-12)
    p = load_controller_params(ONSHORE, {'KP': 0.01})
    assert p.KP == 0.01 and p.KI == 0.008068634
    # same ranges as the file, and the message says where the value came from
    with pytest.raises(ConfigError, match=r"with overrides dt\): key 'dt': 5 is out of range; expected a number "
                                          r"in \[0.0001, 1\] s"):
        load_controller_params(OC3, {'dt': 5.0})
    with pytest.raises(ConfigError, match=r"'gains.kp': -0.01 is out of range"):
        load_controller_params(OC3, {'kp': -0.01, 'Ti': 5.0})
    with pytest.raises(ConfigError, match=r"mix notations"):
        load_controller_params(OC3, {'kp': 0.01, 'KI': 0.001})
    with pytest.raises(ConfigError, match=r"'bogus': unknown key"):
        load_controller_params(OC3, {'bogus': 1.0})
    with pytest.raises(ConfigError, match=r"'dt'"):
        BaselineController(oc3, dt=0.0)


def test_to_dict_roundtrip(oc3, onshore):
    for p in (oc3, onshore):
        q = BaselineParams.from_dict(p.to_dict(), source=p.source)
        assert q == p


# --------------------------------------------------------------------------------------------- code rules

def test_no_ros_imports_in_package():
    pkg = os.path.join(ROOT, 'fwt_controller')
    for fn in os.listdir(pkg):
        if fn.endswith('.py'):
            src = open(os.path.join(pkg, fn), encoding='utf-8').read()
            assert not re.search(r'^\s*(import|from)\s+(rclpy|rosidl|std_msgs|ament)', src, re.M), fn


def test_step_returns_a_command(oc3):
    # The cost per call is measured by bench/profile_step.py (Python-side calls), not by a timed test.
    c = NacelleFeedbackController(oc3)
    c.reset(122.9, 0.2, oc3.rated_torque)
    assert isinstance(c.step(Measurement(0.0, 122.9, 0.2, 0.0)), Command)


@pytest.mark.parametrize('kp_factor, ti_factor', [(1.004, 1.0), (1.0, 7.03 / 7.0), (0.012 / 0.006275604, 1.0)])
def test_gain_change_is_bumpless(kp_factor, ti_factor, oc3):
    """Issue 20.2: gains changed between two steps (BaselineController.retuned) keep the PI sum
    K_P·e + K_I·∫e at the last error (to 1e-12 relative: one rounding of the rescaling); the next pitch then
    differs from the unchanged controller's by GK·[ΔK_P·Δe + ΔK_I·e·dt] (the two terms the rescaling cannot
    know in advance), which for the issue's +0.4 % kp and 7.0 -> 7.03 s Ti is below 1e-4 rad (it used to be
    0.02 rad: the integrator was reset to zero error)."""
    from dataclasses import replace
    from fwt_controller.baseline import C_KI, C_KP, C_REF, S_INT, S_WF
    a, b = BaselineController(oc3), BaselineController(oc3)
    meas = [Measurement(0.05 * k, oc3.rated_gen_speed * (1.0 + 0.02 * math.sin(0.3 * k)), 0.1 + 0.001 * k)
            for k in range(40)]
    for m in meas[:30]:
        a.step(m)
        b.step(m)
    kp, ti = oc3.KP * kp_factor, oc3.Ti * ti_factor
    s, c = b.kernel_state, b.kernel_constants
    e = s[S_WF] - c[C_REF]
    before = c[C_KP] * e + c[C_KI] * s[S_INT]
    b = b.retuned(replace(oc3, KP=kp, KI=kp / ti))
    s, c = b.kernel_state, b.kernel_constants
    assert abs(c[C_KP] * e + c[C_KI] * s[S_INT] - before) <= 1e-12 * abs(before)
    pa, pb = a.step(meas[30]).pitch, b.step(meas[30]).pitch
    sa = a.kernel_state
    de = sa[S_WF] - e - c[C_REF]                     # error change over the step
    # GK <= 1 (pitch >= 0) and the limits only clip: the bound without GK holds
    bound = abs(kp - oc3.KP) * abs(de) + abs(kp / ti - oc3.KI) * abs(e + de) * oc3.dt
    assert abs(pb - pa) <= 1.01 * bound + 1e-12
    if kp_factor < 1.01:
        assert abs(pb - pa) < 1e-4
