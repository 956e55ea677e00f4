"""Steady operating point at constant wind (the set point x0, θ0 of paper eq. 8-9).

The steady state solves q̈ = 0 and q̇ = 0 (rotor speed constant) together with the
controller's steady law:

* below rated: blade pitch at its minimum and generator torque from the torque
  law T_g(Ω_g) (regions 1-2½); unknowns x_p, β_p, x_t, Ω;
* above rated: the PI integrator forces the generator speed to its reference, the
  torque is the region-3 torque; unknowns x_p, β_p, x_t, θ.

The region is chosen by solving below rated first: if that needs a generator speed
above the reference, the turbine is above rated.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq, fsolve

from .model import CHANNEL_INDEX, N_STATE, Model


@dataclass(frozen=True)
class OperatingPoint:
    """Steady state at constant wind (SI; angles in rad)."""

    wind: float
    region: str
    blade_pitch: float
    rotor_speed: float
    gen_speed: float
    gen_torque: float
    thrust: float
    aero_torque: float
    aero_power: float
    gen_power: float
    surge: float
    platform_pitch: float
    tower_top: float
    tower_base_moment: float
    tsr: float
    state: tuple

    def as_dict(self) -> dict:
        d = asdict(self)
        d['state'] = list(self.state)
        return d


class SteadyStateError(RuntimeError):
    pass


def _structure_guess(model: Model, thrust: float) -> np.ndarray:
    """Small-angle estimate of (x_p, β_p, x_t) under a thrust at hub height."""
    x = np.zeros(N_STATE)
    # Stiffnesses from finite differences of the static forces.
    K = np.zeros((3, 3))
    h = [1e-3, 1e-5, 1e-4]
    base = model.derivatives(x, 0.0, 0.0, 0.0)
    M = model.mass_matrix(np.zeros(4))[:3, :3]
    for j in range(3):
        xp = x.copy()
        xp[j] = h[j]
        d = model.derivatives(xp, 0.0, 0.0, 0.0)
        K[:, j] = -M @ (d[4:7] - base[4:7]) / h[j]
    f0 = M @ base[4:7]
    hub = model.param('z_tb') + model.param('L_t') + model.param('z_h')
    load = np.array([thrust, thrust * hub, thrust]) + f0
    return np.linalg.solve(K, load)


def operating_point(model: Model, controller, wind: float) -> OperatingPoint:
    """Steady state of ``model`` under ``controller``'s steady law at wind speed ``wind`` (m/s).

    Nested solution: for a trial rotor speed (below rated) or blade pitch (above rated)
    the static structural equilibrium (x_p, β_p, x_t) is solved with fsolve; the
    remaining rotor torque balance is a scalar equation solved by bracketing (brentq),
    robust across the kinks of the torque law and of the bilinear tables.
    """
    if not (0.5 <= wind <= 70.0):
        raise ValueError(f'wind speed {wind} m/s out of range [0.5, 70]')
    params = controller.params
    N = model.gearbox_ratio
    ref = params.rated_gen_speed
    pitch_min = params.min_pitch
    R = model.ap[0]
    table = model.turbine.table
    scale = np.array([10.0, 0.1, 1.0])
    cache = {'z': None}

    def structure(omega, pitch, tg):
        """(state, residual rotor torque N m) at the structural equilibrium."""
        x = np.zeros(N_STATE)
        x[7] = omega

        def res(z):
            x[0:3] = z * scale
            d = model.derivatives(x, wind, pitch, tg)
            M = model.mass_matrix(x[:4])
            return (M @ d[4:])[:3] / np.array([1e6, 1e8, 1e5])

        if cache['z'] is None:
            cp, ct = table.coefficients(omega * R / wind, pitch)
            thr = 0.5 * model.ap[1] * math.pi * R**2 * wind**2 * ct
            cache['z'] = _structure_guess(model, thr) / scale
        z, info, ier, msg = fsolve(res, cache['z'], full_output=True, xtol=1e-13)
        if np.max(np.abs(res(z))) > 1e-7:
            raise SteadyStateError(f'no structural equilibrium at {wind:g} m/s: {msg}')
        cache['z'] = z
        x[0:3] = z * scale
        d = model.derivatives(x, wind, pitch, tg)
        return x, d[7] * model.param('J_r')

    def torque_below(omega):
        return structure(omega, pitch_min, controller.steady_torque(omega * N))[1]

    lo, hi = 0.2 * ref / N, ref / N
    mode = 'below'
    if torque_below(hi) > 0.0:
        mode = 'above'   # at minimum pitch the rotor would run faster than the reference
    if mode == 'below':
        grid = np.linspace(lo, hi, 25)
        vals = [torque_below(w) for w in grid]
        # The highest speed with a sign change from accelerating to decelerating is the stable one.
        idx = [i for i in range(len(grid) - 1) if vals[i] >= 0.0 >= vals[i + 1]]
        if not idx:
            raise SteadyStateError(f'no torque balance below rated at {wind:g} m/s')
        i = idx[-1]
        omega = brentq(torque_below, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-15)
        pitch = pitch_min
        tg = controller.steady_torque(omega * N)
    else:
        omega = ref / N
        tg = params.rated_torque

        def torque_above(th):
            return structure(omega, th, tg)[1]
        hi_p = math.radians(45.0)
        if torque_above(hi_p) > 0.0:
            raise SteadyStateError(f'the rotor overspeeds at {wind:g} m/s even at 45 deg pitch')
        pitch = brentq(torque_above, pitch_min, hi_p, xtol=1e-14, rtol=1e-15)
    x, _ = structure(omega, pitch, tg)
    out = model.outputs(0.0, x, wind, pitch, tg)
    c = CHANNEL_INDEX
    return OperatingPoint(
        wind=wind, region='above rated' if mode == 'above' else 'below rated',
        blade_pitch=float(pitch), rotor_speed=float(omega), gen_speed=float(omega * N),
        gen_torque=float(tg), thrust=float(out[c['thrust']]), aero_torque=float(out[c['aero_torque']]),
        aero_power=float(out[c['aero_power']]), gen_power=float(out[c['gen_power']]),
        surge=float(x[0]), platform_pitch=float(x[1]), tower_top=float(x[2]),
        tower_base_moment=float(out[c['tower_base_moment']]), tsr=float(out[c['tsr']]),
        state=tuple(float(v) for v in x))
