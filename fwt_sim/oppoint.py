"""Steady operating point at constant wind (the set point x0, θ0 of paper eq. 8-9).

The steady state solves q̈ = 0 and q̇ = 0 (rotor speed constant) together with the
controller's steady law:

* below rated: blade pitch at its minimum and generator torque from the torque
  law T_g(Ω_g) (regions 1-2½); unknowns: the structural coordinates (4-DOF: x_p, β_p, x_t;
  9-DOF: all but the azimuth) and Ω;
* above rated: the PI integrator forces the generator speed to its reference, the
  torque is the region-3 torque; unknowns: the structural coordinates and θ.

The region is chosen by solving below rated first: if that needs a generator speed
above the reference, the turbine is above rated.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import brentq, fsolve

from .model import Model

#: (scale of the unknown, scale of its residual) by coordinate: m or rad, N or N m
_SCALES = {'platform_surge': (10.0, 1e6), 'platform_sway': (10.0, 1e6), 'platform_heave': (1.0, 1e6),
           'platform_roll': (0.1, 1e8), 'platform_pitch': (0.1, 1e8), 'platform_yaw': (0.1, 1e8),
           'tower_top_fore_aft': (1.0, 1e5), 'tower_top_side_side': (1.0, 1e5)}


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


def _structural(model: Model) -> list[int]:
    """Indices of the coordinates a steady state solves for (all but the azimuth and locked ones)."""
    return [i for i, c in enumerate(model.dof_names) if c != 'rotor_azimuth' and c not in model.locked]


def _structure_guess(model: Model, thrust: float, torque: float) -> np.ndarray:
    """Small-angle estimate of the structural coordinates under the rotor thrust and torque."""
    idx = _structural(model)
    n = model.n_dof
    x = np.zeros(model.n_state)
    K = np.zeros((len(idx), len(idx)))
    base = model.derivatives(x, 0.0, 0.0, 0.0)
    M = model.mass_matrix(np.zeros(n))
    Ms = M[np.ix_(idx, idx)]
    for jj, j in enumerate(idx):
        h = 1e-5 if model.dof_names[j] in ('platform_roll', 'platform_pitch', 'platform_yaw') else 1e-4
        xp = x.copy()
        xp[j] = h
        d = model.derivatives(xp, 0.0, 0.0, 0.0)
        K[:, jj] = -Ms @ (d[n:][idx] - base[n:][idx]) / h
    f0 = Ms @ base[n:][idx]
    G, H = model.rotor_coefficients(x)
    H = H * model.ap[6]                      # the torque reaction on the structure (AP 'torque_reaction')
    load = thrust * G[idx] + torque * H[idx] + f0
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
    n = model.n_dof
    sidx = _structural(model)
    i_w = n + model.dof('rotor_azimuth')
    scale = np.array([_SCALES[model.dof_names[i]][0] for i in sidx])
    rscale = np.array([_SCALES[model.dof_names[i]][1] for i in sidx])
    cache = {'z': None}

    def structure(omega, pitch, tg):
        """(state, residual rotor torque N m) at the structural equilibrium."""
        x = np.zeros(model.n_state)
        x[i_w] = omega

        def res(z):
            x[sidx] = z * scale
            d = model.derivatives(x, wind, pitch, tg)
            M = model.mass_matrix(x[:n])
            return (M @ d[n:])[sidx] / rscale

        if cache['z'] is None:
            cp, ct = table.coefficients(omega * R / wind, pitch)
            q_dyn = 0.5 * model.ap[1] * math.pi * R**2 * wind**2
            cache['z'] = _structure_guess(model, q_dyn * ct, q_dyn * wind * cp / max(omega, 1e-3)) / scale
        z, info, ier, msg = fsolve(res, cache['z'], full_output=True, xtol=1e-13)
        if np.max(np.abs(res(z))) > 1e-7:
            raise SteadyStateError(f'no structural equilibrium at {wind:g} m/s: {msg}')
        cache['z'] = z
        x[sidx] = z * scale
        d = model.derivatives(x, wind, pitch, tg)
        return x, (model.mass_matrix(x[:n]) @ d[n:])[i_w - n]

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
    c = model.channel_index
    return OperatingPoint(
        wind=wind, region='above rated' if mode == 'above' else 'below rated',
        blade_pitch=float(pitch), rotor_speed=float(omega), gen_speed=float(omega * N),
        gen_torque=float(tg), thrust=float(out[c['thrust']]), aero_torque=float(out[c['aero_torque']]),
        aero_power=float(out[c['aero_power']]), gen_power=float(out[c['gen_power']]),
        surge=float(x[model.dof('platform_surge')]), platform_pitch=float(x[model.dof('platform_pitch')]),
        tower_top=float(x[model.dof('tower_top_fore_aft')]),
        tower_base_moment=float(out[c['tower_base_moment']]), tsr=float(out[c['tsr']]),
        state=tuple(float(v) for v in x))
