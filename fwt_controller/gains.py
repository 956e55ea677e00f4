"""Gain conversions and the bandwidth (pole-placement) design of the collective pitch PI.

Two notations for the same PI on the generator-speed error e = ω_g,filt − ω_ref (rad/s):

* DISCON / NREL report:  θ = GK·(K_P·e + K_I·∫e dt), K_P in s, K_I dimensionless (rad of pitch per rad
  of generator azimuth error).
* Sandner et al. (OMAE 2014) eq. 14:  k_p in s and the integral time T_i in s, K_P = k_p, K_I = k_p/T_i
  (see :mod:`fwt_controller.baseline` for the dimension check).

Bandwidth design (Jonkman et al. 2009, NREL/TP-500-38060 §7.2; also ROSCO): the rigid drivetrain on the LSS,
J·dΔΩ/dt = (∂P/∂θ)/Ω₀·Δθ (region 3, constant generator torque, aerodynamic speed damping neglected),
closed with the PI on the generator speed N·ΔΩ, gives

    J·Δφ̈ + (N·K_P·(−∂P/∂θ)/Ω₀)·Δφ̇ + (N·K_I·(−∂P/∂θ)/Ω₀)·Δφ = 0,

so ω_n² = N·K_I·(−∂P/∂θ)/(J·Ω₀) and 2ζω_n = N·K_P·(−∂P/∂θ)/(J·Ω₀), i.e.

    K_P = 2·J·Ω₀·ζ·ω_n / (N·(−∂P/∂θ)),   K_I = J·Ω₀·ω_n² / (N·(−∂P/∂θ)).

With ζ = 0.7, J = 43 784 725 kg·m², Ω₀ = 12.1 rpm, N = 97, ∂P/∂θ(0) = −25.52 MW/rad this gives the onshore
DISCON gains for ω_n = 0.6 rad/s and the OC3-Hywind gains for ω_n = 0.2 rad/s (model_data.md §1.3, §2.5, §7).

These (ω_n, ζ) hold at zero pitch. At a steady pitch θ0, DISCON's way of scheduling (GK times the stored
integral) lowers both by √((1+x)/(1+2x)), x = θ0/θ_K; see :mod:`fwt_controller.baseline`.
"""
from __future__ import annotations

import math

__all__ = ['kp_ti_to_kp_ki', 'kp_ki_to_kp_ti', 'pole_placement_gains', 'closed_loop_drivetrain',
           'nacelle_feedback_gain']


def kp_ti_to_kp_ki(kp: float, Ti: float) -> tuple[float, float]:
    """Paper notation → DISCON notation.

    kp: proportional gain on the generator-speed error, s.  Ti: integral time constant, s (> 0).
    Returns (KP in s, KI dimensionless) with KP = kp and KI = kp/Ti.
    """
    if not Ti > 0.0:
        raise ValueError(f'Ti must be > 0 s, got {Ti!r}')
    return float(kp), float(kp) / float(Ti)


def kp_ki_to_kp_ti(KP: float, KI: float) -> tuple[float, float]:
    """DISCON notation → paper notation: returns (kp in s, Ti in s) with kp = KP, Ti = KP/KI (KI > 0)."""
    if not KI > 0.0:
        raise ValueError(f'KI must be > 0, got {KI!r}')
    return float(KP), float(KP) / float(KI)


def _check_plant(dP_dtheta, J, rotor_speed, gearbox_ratio):
    # ∂P/∂θ must be negative (pitching to feather sheds power); otherwise the PI sign is wrong.
    if not dP_dtheta < 0.0:
        raise ValueError(f'dP_dtheta must be < 0 W/rad (power falls when pitching to feather), got {dP_dtheta!r}')
    for name, v in (('J', J), ('rotor_speed', rotor_speed), ('gearbox_ratio', gearbox_ratio)):
        if not v > 0.0:
            raise ValueError(f'{name} must be > 0, got {v!r}')


def pole_placement_gains(omega_n: float, zeta: float, dP_dtheta: float, J: float,
                         rotor_speed: float, gearbox_ratio: float) -> tuple[float, float]:
    """PI gains (KP in s, KI dimensionless) that place the rigid-drivetrain closed loop at (ω_n, ζ).

    omega_n: closed-loop natural frequency, rad/s.  zeta: damping ratio, -.
    dP_dtheta: sensitivity of aerodynamic power to pitch at the design point, W/rad (negative).
    J: drivetrain inertia on the LSS (rotor + N²·generator), kg·m².  rotor_speed: Ω₀, rad/s (LSS).
    gearbox_ratio: N = ω_gen/Ω_rotor, -.
    These are the gains at the design pitch; DISCON applies them at zero pitch and scales them by GK(θ).
    """
    _check_plant(dP_dtheta, J, rotor_speed, gearbox_ratio)
    den = gearbox_ratio * (-dP_dtheta)
    KP = 2.0 * J * rotor_speed * zeta * omega_n / den
    KI = J * rotor_speed * omega_n * omega_n / den
    return KP, KI


def closed_loop_drivetrain(KP: float, KI: float, dP_dtheta: float, J: float,
                           rotor_speed: float, gearbox_ratio: float) -> tuple[float, float]:
    """Inverse of :func:`pole_placement_gains`: (ω_n in rad/s, ζ) of the rigid-drivetrain closed loop.

    Units as in :func:`pole_placement_gains`; KI must be > 0.
    """
    _check_plant(dP_dtheta, J, rotor_speed, gearbox_ratio)
    if not KI > 0.0:
        raise ValueError(f'KI must be > 0, got {KI!r}')
    a = gearbox_ratio * (-dP_dtheta) / (J * rotor_speed)
    omega_n = math.sqrt(KI * a)
    zeta = KP * a / (2.0 * omega_n)
    return omega_n, zeta


def nacelle_feedback_gain(dP_dv: float, dP_dtheta: float) -> float:
    """Nacelle-velocity feedback gain k_nv (rad/(m/s)) that cancels the PI's quasi-static reaction.

    dP_dv: ∂P/∂v at fixed pitch and rotor speed, W/(m/s) (positive).  dP_dtheta: ∂P/∂θ, W/rad (negative).
    A nacelle moving downwind at ẋ lowers the relative wind by ẋ; a speed-regulating PI answers with
    Δθ = −k·ẋ, k = (∂P/∂v)/(−∂P/∂θ), which raises thrust as the nacelle moves downwind (the negative
    damping of the platform mode).  Feeding back +k·ẋ restores the fixed-pitch thrust damping ∂T/∂v
    at that operating point (the idea behind ROSCO's automatic Fl_Kp tuning).
    """
    if not dP_dtheta < 0.0:
        raise ValueError(f'dP_dtheta must be < 0 W/rad, got {dP_dtheta!r}')
    return dP_dv / (-dP_dtheta)
