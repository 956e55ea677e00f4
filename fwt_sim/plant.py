"""The plant as a stepping object: one control interval at a time.

Both the in-process simulation (fwt_sim/simulate.py) and the ROS 2 ``plant`` node
drive the model through this class, so that they compute the same numbers.

The sequence of one control step k (t_k = t0 + k·dt):

1. :meth:`Plant.measure` gives the measurement at t_k (state x_k and the blade pitch
   applied during the previous interval);
2. the controller computes the command u_k = (θ_k, T_g,k) from it;
3. :meth:`Plant.record` evaluates all output channels at t_k with u_k and the wind v_k;
4. :meth:`Plant.step` integrates to t_{k+1} with u_k held and the wind varying
   linearly from v_k to v_{k+1}.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .model import Model, advance, derivatives, nacelle_motion, outputs


@numba.njit(cache=True)
def _state_ok(x, idx, lim, i_speed):
    """0: the state is finite and inside its range; 1: not finite; 2: out of range (PlantError)."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return 1
    for j in range(idx.shape[0]):
        if abs(x[idx[j]]) > lim[j]:
            return 2
    w = x[i_speed]
    if w < -1.0 or w > 5.0:
        return 2
    return 0


class PlantError(RuntimeError):
    """The simulation left its physical range (NaN, overspeed, capsizing)."""


@numba.njit(cache=True)
def _airy_wave_vectors(t0, dt, omega, phase, coef_c, coef_s, out):
    """Wave vectors of a linear Airy sea at t_i = t0 + i dt (i < out.shape[0]), columns 2.. of ``out``.

    With θ_n(t) = φ_n − ω_n t: velocity u_j = Σ_n coef_c[n, j] cos θ_n (j < n_s), dynamic pressure
    p_k = Σ_n coef_c[n, n_s + k] cos θ_n, acceleration a_j = Σ_n coef_s[n, j] sin θ_n.  cos and sin of
    θ_n are computed once at t0 and then advanced by the rotation through −ω_n dt (angle addition;
    over a chunk of 1200 steps the rounding stays below 1e-13), the sums run in blocks of 16 times,
    each over n in increasing order, vectorized across the columns.  Plain loops in a fixed order: the
    result does not depend on BLAS threads, so the plant node and the in-process run compute the
    same bits.  Columns 0 and 1 (the heading) are left to the caller.
    """
    nt, nc = out.shape[0], omega.shape[0]
    nzc, ns = coef_c.shape[1], coef_s.shape[1]
    npk = nzc - ns
    c = np.empty(nc)
    s = np.empty(nc)
    cd = np.empty(nc)
    sd = np.empty(nc)
    for n in range(nc):
        th = phase[n] - omega[n] * t0
        c[n] = math.cos(th)
        s[n] = math.sin(th)
        cd[n] = math.cos(omega[n] * dt)
        sd[n] = math.sin(omega[n] * dt)
    B = 16
    tc = np.empty((B, nc))
    ts = np.empty((B, nc))
    accc = np.empty((B, nzc))
    accs = np.empty((B, ns))
    for i0 in range(0, nt, B):
        nb = min(B, nt - i0)
        for i in range(nb):
            for n in range(nc):
                tc[i, n] = c[n]
                ts[i, n] = s[n]
                cn = c[n] * cd[n] + s[n] * sd[n]          # cos(θ − ω dt)
                s[n] = s[n] * cd[n] - c[n] * sd[n]        # sin(θ − ω dt)
                c[n] = cn
            for j in range(nzc):
                accc[i, j] = 0.0
            for j in range(ns):
                accs[i, j] = 0.0
        for n in range(nc):
            cc = coef_c[n]
            cs = coef_s[n]
            for i in range(nb):
                t = tc[i, n]
                row = accc[i]
                for j in range(nzc):
                    row[j] += cc[j] * t
                t = ts[i, n]
                row = accs[i]
                for j in range(ns):
                    row[j] += cs[j] * t
        for i in range(nb):
            w = out[i0 + i]
            for j in range(ns):
                w[2 + j] = accc[i, j]
                w[2 + ns + j] = accs[i, j]
            for j in range(npk):
                w[2 + 2 * ns + j] = accc[i, ns + j]


class StripKinematics:
    """The wave vector of the model (fwt_sim.model: heading, horizontal water velocity and acceleration
    at the Morison strips, dynamic pressure at the Froude-Krylov pressure points) on the control grid.

    Evaluated from a fwt_env sea state (linear Airy waves at x = 0, the undisplaced hull; the sea's
    ``heading``, rad from +x, default 0) in chunks of ``chunk`` steps, so that a long run never
    holds more than one chunk.  rho_g: ρ g of the water, for the dynamic pressure ρ g Σ a cosh(k(z+h))/cosh(kh) cos θ.
    """

    def __init__(self, sea, strip_z, t0: float, dt: float, chunk: int = 1200, pressure_z=(),
                 rho_g: float = 1025.0 * 9.80665):
        self.sea, self.z = sea, np.asarray(strip_z, dtype=float)
        self.zp = np.asarray(pressure_z, dtype=float)
        self.t0, self.dt, self.chunk = float(t0), float(dt), int(chunk)
        self.heading = float(getattr(sea, 'heading', 0.0))
        self.rho_g = float(rho_g)
        self._k0 = None
        self._w = None
        self._airy = None
        if all(hasattr(sea, n) for n in ('amplitude', 'omega', 'phase', 'k', 'depth')):
            # Linear Airy sea at x = 0 (fwt_env.waves.LinearSea): u = Σ a ω C cos θ and
            # du/dt = Σ a ω² C sin θ, θ = φ − ω t, C = cosh(k(z+h))/sinh(kh) (depth_factors);
            # p = ρ g Σ a C tanh(kh) cos θ.
            from fwt_env.waves import depth_factors
            c, _ = depth_factors(sea.k, self.z, sea.depth)
            cp, _ = depth_factors(sea.k, self.zp, sea.depth)
            a, w = sea.amplitude[:, None], sea.omega[:, None]
            kh = sea.k[:, None] * sea.depth
            th = np.tanh(kh) if math.isfinite(sea.depth) else np.ones_like(kh)
            coef_c = np.concatenate([a * w * c, self.rho_g * a * cp * th], axis=1)
            self._airy = (np.ascontiguousarray(sea.omega, dtype=float),
                          np.ascontiguousarray(sea.phase, dtype=float), np.ascontiguousarray(coef_c),
                          np.ascontiguousarray(a * w**2 * c))

    @property
    def size(self) -> int:
        return 2 + 2 * self.z.size + self.zp.size

    def at(self, k: int) -> np.ndarray:
        """The wave vector at t0 + k·dt (see fwt_sim.model)."""
        if self._k0 is None or not (self._k0 <= k < self._k0 + self.chunk):
            self._k0 = k
            t = self.t0 + (k + np.arange(self.chunk)) * self.dt
            self._w = np.empty((t.size, self.size))
            self._w[:, 0] = math.cos(self.heading)
            self._w[:, 1] = math.sin(self.heading)
            if self._airy is not None:
                _airy_wave_vectors(self.t0 + k * self.dt, self.dt, *self._airy, self._w)
            else:
                u, _, a, _ = self.sea.kinematics(t, self.z)
                ns = self.z.size
                self._w[:, 2:2 + ns] = u
                self._w[:, 2 + ns:2 + 2 * ns] = a
                self._w[:, 2 + 2 * ns:] = 0.0   # no pressure model for a non-Airy sea
        return self._w[k - self._k0]

    def rows(self, k: int) -> np.ndarray:
        """The wave vectors of steps k .. the last step of the chunk that holds k, one per row, exactly as
        :meth:`at` gives them (the compiled closed loop, fwt_sim.closed_loop, takes its waves from here)."""
        self.at(k)
        return self._w[k - self._k0:]


class Plant:
    """State holder around a :class:`Model` with fixed-step integration.

    dt: control interval, s; substeps: RK4 steps per interval.
    x0: initial state [q, q̇]; pitch0/torque0: actuator values before the first command.
    sea: a fwt_env sea state (waves) or None for still water.
    """

    def __init__(self, model: Model, dt: float, substeps: int, x0, pitch0: float,
                 torque0: float, t0: float = 0.0, sea=None):
        self.model = model
        self.dt = float(dt)
        self.substeps = int(substeps)
        self.x = np.array(x0, dtype=float)
        if self.x.shape != (model.n_state,):
            raise ValueError(f'initial state must have {model.n_state} entries ({model.model} model)')
        self.t0 = float(t0)
        self.k = 0
        self.pitch = float(pitch0)
        self.gen_torque = float(torque0)
        #: wind speed at t_k (m/s): set by :meth:`step`; before the first step the caller may set it
        #: (only :meth:`measure` with ``acceleration=True`` needs it)
        self.wind = None
        still = sea is None or getattr(sea, 'Hs', 0.0) == 0.0
        self.waves = None if still else StripKinematics(sea, model.strip_z, self.t0, self.dt,
                                                        pressure_z=model.pressure_z, rho_g=model.water_rho_g)
        n = model.n_dof
        self._i_speed = n + model.dof('rotor_azimuth')
        names = model.dof_names
        # (state index, limit, label) of the range checks: platform tilt, tower top, heave
        self._checks = [(names.index(c), lim, lab) for c, lim, lab in (
            ('platform_pitch', 1.2, 'platform pitch'), ('platform_roll', 1.2, 'platform roll'),
            ('tower_top_fore_aft', 0.5 * model.param('L_t'), 'tower top fore-aft'),
            ('tower_top_side_side', 0.5 * model.param('L_t'), 'tower top side-side'),
            ('platform_heave', 0.5 * model.platform.draft, 'platform heave')) if c in names]
        self._check_idx = np.array([c[0] for c in self._checks], dtype=np.int64)
        self._check_lim = np.array([c[1] for c in self._checks], dtype=float)
        # the kernels are called directly (fwt_sim.model): one dispatch per call, nothing repacked
        self._args = (model.p, model.ap, model.strips)
        self._nout = len(model.channels)
        self._kin = np.empty(model._kin.shape[0])

    @property
    def time(self) -> float:
        """Current simulation time t_k, s (computed from the step count: no drift)."""
        return self.t0 + self.k * self.dt

    def measure(self, acceleration: bool = False) -> dict:
        """Sensor values at t_k: generator speed (rad/s), applied pitch (rad), nacelle position (m)
        and velocity (m/s), rotor speed (rad/s); with ``acceleration`` also the nacelle fore-aft
        acceleration (m/s², what a nacelle accelerometer reads, e.g. for ROSCO's floating feedback)."""
        pos, vel = nacelle_motion(self.x, self._args[0], self._kin)
        w = float(self.x[self._i_speed])
        out = {'time': self.time, 'gen_speed': float(w * self.model.gearbox_ratio),
               'pitch': self.pitch, 'nacelle_position': float(pos), 'nacelle_velocity': float(vel),
               'rotor_speed': w}
        if acceleration:
            out['nacelle_acceleration'] = self.nacelle_acceleration()
        return out

    def nacelle_acceleration(self, h: float = 1e-3) -> float:
        """Absolute fore-aft acceleration of the tower top at t_k, m/s².

        d/dt of the nacelle velocity along the motion: the velocity v(x) of the model's nacelle
        kinematics evaluated at x ± h·ẋ, ẋ the state derivative with the wind at t_k (:attr:`wind`) and
        the actuator values applied during the last interval (what an accelerometer reads just before
        the new command), by a central difference: error O(h²·v'''), below 1e-8 m/s² for h = 1 ms.
        """
        if self.wind is None:
            raise RuntimeError('Plant.nacelle_acceleration: the wind at t_k is unknown (set Plant.wind)')
        w = self.model.still_water if self.waves is None else self.waves.at(self.k)
        p, ap, strips = self._args
        dx = np.empty(self.x.shape[0])
        derivatives(self.x, p, ap, strips, float(self.wind), self.pitch, self.gen_torque, w, dx)
        _, vp = nacelle_motion(self.x + h * dx, p, self._kin)
        _, vm = nacelle_motion(self.x - h * dx, p, self._kin)
        return float((vp - vm) / (2.0 * h))

    def record(self, wind: float, pitch: float, gen_torque: float) -> np.ndarray:
        """All output channels at t_k with command (pitch, gen_torque) and wind ``wind``."""
        out = np.empty(self._nout)
        w = self.model.still_water if self.waves is None else self.waves.at(self.k)
        p, ap, strips = self._args
        outputs(self.time, self.x, p, ap, strips, float(wind), float(pitch), float(gen_torque), w, out)
        return out

    def step(self, wind_now: float, wind_next: float, pitch: float, gen_torque: float) -> None:
        """Integrate from t_k to t_{k+1} with the command held."""
        if not (math.isfinite(pitch) and math.isfinite(gen_torque)):
            raise PlantError(f'non-finite command at t = {self.time:.3f} s: pitch {pitch}, '
                             f'torque {gen_torque}')
        if self.waves is None:
            w0 = w1 = self.model.still_water
        else:
            w0 = self.waves.at(self.k)
            w1 = self.waves.at(self.k + 1)
        p, ap, strips = self._args
        x = advance(self.x, p, ap, strips, self.dt, self.substeps, float(wind_now), float(wind_next),
                    float(pitch), float(gen_torque), w0, w1)
        ok = _state_ok(x, self._check_idx, self._check_lim, self._i_speed)
        if ok == 1:
            raise PlantError(f'the state became non-finite after t = {self.time:.3f} s')
        if ok == 2:
            w = x[self._i_speed]
            bad = [(i, lim, lab) for i, lim, lab in self._checks if abs(x[i]) > lim]
            what = ', '.join(f'{lab} {x[i]:.3g} (limit {lim:.3g})' for i, lim, lab in bad) or \
                f'rotor speed {w * 30 / math.pi:.1f} rpm (range -9.5 to 47.7)'
            raise PlantError(f'the system left its physical range after t = {self.time:.3f} s ({what}; '
                             f'm and rad)')
        self.x = x
        self.k += 1
        self.pitch = float(pitch)
        self.gen_torque = float(gen_torque)
        self.wind = float(wind_next)
