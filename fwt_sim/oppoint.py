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

Before solving, :func:`check_restoring` requires a positive restoring term (hydrostatics, gravity,
mooring, tower) for every coordinate solved for and a positive definite restoring matrix; after solving,
:func:`check_state` holds the state to the plant's range checks (fwt_sim.plant.range_limits) and the
sea bed.  Either raises :class:`NoEquilibriumError` naming the file, the key and the physical cause.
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


class NoEquilibriumError(SteadyStateError):
    """The platform (or tower) has no static equilibrium in the physical range, whatever the wind: a
    restoring term of the chosen model is missing or negative, or the equilibrium lies outside the range
    checks of the plant (fwt_sim.plant.range_limits) or below the sea bed.  The message names the file,
    the key and the physical cause."""


#: a restoring term below this fraction of the coordinate's typical stiffness (_SCALES: residual scale /
#: unknown scale, e.g. 1e5 N/m in surge, 1e9 N m/rad in pitch) counts as missing.  The central differences
#: of the static forces (<= ~1e10 N m, roundoff 1e-16) over h = 1e-4 carry noise <= 1e-9 of that scale,
#: and the softest physical term shipped (OC3 heave mooring K33 = 11,940 N/m) is 1e-1 of it: 1e-6 is far
#: from both.
RESTORING_RTOL = 1e-6

#: coordinate -> (its name, the platform keys that restore it, where its restoring comes from)
_RESTORING = {
    'platform_surge': ('surge', "'mooring.stiffness.K11'",
                       'a floating hull has no hydrostatic surge stiffness, only the mooring gives one'),
    'platform_sway': ('sway', "'mooring.stiffness.K22'",
                      'a floating hull has no hydrostatic sway stiffness, only the mooring gives one'),
    'platform_heave': ('heave', "'hull' (waterplane area) and 'mooring.stiffness.K33'",
                       'hydrostatic rho g A_wp plus the heave mooring'),
    'platform_roll': ('roll', "'mass_model' (centre of mass), 'hull' and 'mooring.stiffness.K44'",
                      'hydrostatic and gravity rho g I_wp + F_b z_B - m g z_G plus the roll mooring; '
                      'negative: the centre of mass is above the metacentre, the platform capsizes'),
    'platform_pitch': ('pitch', "'mass_model' (centre of mass), 'hull' and 'mooring.stiffness.K55'",
                       'hydrostatic and gravity rho g I_wp + F_b z_B - m g z_G plus the pitch mooring; '
                       'negative: the centre of mass is above the metacentre, the platform capsizes'),
    'platform_yaw': ('yaw', "'mooring.stiffness.K66'",
                     'an axisymmetric hull has no hydrostatic yaw stiffness, only the mooring gives one'),
    'tower_top_fore_aft': ('tower fore-aft', "'tower' (stiffness)", 'tower bending stiffness minus gravity'),
    'tower_top_side_side': ('tower side-side', "'tower' (stiffness)", 'tower bending stiffness minus gravity'),
}
_UNIT = {'platform_surge': 'N/m', 'platform_sway': 'N/m', 'platform_heave': 'N/m', 'platform_roll': 'N m/rad',
         'platform_pitch': 'N m/rad', 'platform_yaw': 'N m/rad', 'tower_top_fore_aft': 'N/m',
         'tower_top_side_side': 'N/m'}


def restoring_matrix(model: Model) -> np.ndarray:
    """Static stiffness -df/dq at q = 0 (hydrostatics, gravity, mooring, tower springs) over the coordinates
    a steady state solves for (:func:`_structural`), SI; central differences, h = 1e-4 m or rad."""
    idx = _structural(model)
    n = model.n_dof
    K = np.zeros((len(idx), len(idx)))
    for jj, j in enumerate(idx):
        q = np.zeros(n)
        q[j] = 1e-4
        fp = model.static_forces(q)
        q[j] = -1e-4
        fm = model.static_forces(q)
        K[:, jj] = -(fp - fm)[idx] / 2e-4
    return K


def _file_of(model: Model, dof: str) -> str:
    return model.turbine.source if dof.startswith('tower') else model.platform.source


def check_restoring(model: Model) -> None:
    """NoEquilibriumError unless every coordinate of the steady state has a positive restoring term and the
    restoring matrix (hydrostatic + gravity + mooring + tower) is positive definite: without it the static
    equilibrium does not exist (zero: e.g. no yaw mooring on a spar) or is unstable (negative)."""
    idx = _structural(model)
    names = [model.dof_names[i] for i in idx]
    K = restoring_matrix(model)
    typical = np.array([_SCALES[c][1] / _SCALES[c][0] for c in names])
    bad = []
    for i, c in enumerate(names):
        k, floor = K[i, i], RESTORING_RTOL * typical[i]
        if k > floor:
            continue
        what, keys, why = _RESTORING[c]
        kind = f'no {what} restoring' if abs(k) <= floor else f'negative {what} restoring'
        bad.append((c, f"key {keys}: {kind} ({k + 0.0:.4g} {_UNIT[c]}; {why}; expected above {floor:g} "
                       f"{_UNIT[c]})"))
    if bad:                       # every missing term at once, each with its file and key
        files = {}
        for c, text in bad:
            files.setdefault(_file_of(model, c), []).append(text)
        where = '; '.join(f'{f}: ' + '; '.join(t) for f, t in files.items())
        raise NoEquilibriumError(f"{where}: the {model.model} model has no stable equilibrium in "
                                 f"{', '.join(_RESTORING[c][0] for c, _ in bad)}")
    # Coupled terms: the matrix scaled to a unit diagonal must be positive definite.
    d = 1.0 / np.sqrt(np.diag(K))
    S = 0.5 * (K + K.T) * np.outer(d, d)
    lam, vec = np.linalg.eigh(S)
    if lam[0] <= RESTORING_RTOL:
        v = np.abs(vec[:, 0])
        top = [names[i] for i in np.argsort(-v)[:2]]
        what = ' and '.join(_RESTORING[c][0] for c in top)
        hull = [c for c in top if c.startswith('platform')]
        keys = ', '.join(_RESTORING[c][1] for c in hull) or _RESTORING[top[0]][1]
        where = f"{model.platform.source if hull else model.turbine.source}: key {keys}"
        if hull and len(hull) < len(top):
            where += f" (with {model.turbine.source}: key 'tower')"
        raise NoEquilibriumError(
            f"{where}: the coupled {what} restoring is not positive "
            f"definite (eigenvalue {lam[0]:.3g} of the restoring matrix scaled to a unit diagonal; expected > "
            f"{RESTORING_RTOL:g}): the couplings outweigh the direct stiffnesses, no stable equilibrium")


def check_state(model: Model, x, wind: float, what: str = 'the steady state') -> None:
    """NoEquilibriumError if the steady state x lies outside the plant's range checks
    (fwt_sim.plant.range_limits, the limits a simulation stops at), puts the keel below the sea bed, or
    turns the platform by more than half a turn in yaw (beyond any linear yaw mooring)."""
    from .plant import range_limits
    p = model.platform
    src = p.source
    causes = {'platform heave': "'mass_model' (mass) and 'mooring.vertical_pretension' against the buoyancy "
                                'of the hull: weight minus buoyancy over the heave stiffness',
              'platform pitch': "'mass_model', 'mooring.stiffness.K55': pitch restoring too soft for the "
                                'rotor thrust',
              'platform roll': "'mass_model', 'mooring.stiffness.K44': roll restoring too soft for the "
                               'rotor torque',
              'tower top fore-aft': "'tower': the tower is too soft for the rotor thrust",
              'tower top side-side': "'tower': the tower is too soft for the rotor torque"}
    for i, lim, lab in range_limits(model):
        if abs(x[i]) > lim:
            f = model.turbine.source if lab.startswith('tower') else src
            unit = 'rad' if lab in ('platform pitch', 'platform roll') else 'm'
            raise NoEquilibriumError(
                f"{f}: {what} at {wind:g} m/s has a {lab} of {x[i]:.4g} {unit}, beyond the plant's range "
                f"check |{lab}| <= {lim:.4g} {unit}: no equilibrium in the physical range (key {causes[lab]})")
    names = model.dof_names
    depth = model.turbine.env['water_depth']
    heave = x[names.index('platform_heave')] if 'platform_heave' in names else 0.0
    tilt_c = math.cos(x[names.index('platform_pitch')]) * (
        math.cos(x[names.index('platform_roll')]) if 'platform_roll' in names else 1.0)
    keel = heave - p.draft * tilt_c
    if keel < -depth:
        raise NoEquilibriumError(
            f"{src}: {what} at {wind:g} m/s puts the keel at z = {keel:.4g} m, below the sea bed "
            f"(water depth {depth:g} m of {model.turbine.source}): heave {heave:.4g} m with a draft of "
            f"{p.draft:g} m (key 'mass_model' and 'mooring.vertical_pretension' against the buoyancy, or "
            f"'hull.draft'); expected the keel above z = {-depth:g} m")
    if 'platform_yaw' in names and abs(x[names.index('platform_yaw')]) > math.pi:
        raise NoEquilibriumError(
            f"{src}: key 'mooring.stiffness.K66': {what} at {wind:g} m/s turns the platform by "
            f"{math.degrees(x[names.index('platform_yaw')]):.4g} deg in yaw, beyond half a turn: the yaw "
            'restoring is far too soft for the rotor torque; expected |yaw| <= 180 deg')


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
    check_restoring(model)        # before solving: a missing restoring term is named, not a singular matrix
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
            # a solver lost outside the range, or a small-angle estimate already beyond it: say so
            for zz, what in ((z, 'the last iterate of the steady state'),
                             (cache['z'], 'the small-angle estimate of the steady state')):
                x[sidx] = zz * scale
                check_state(model, x, wind, what)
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
    check_state(model, x, wind)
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
