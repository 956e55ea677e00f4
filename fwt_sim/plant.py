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

from .model import N_STATE, Model


class PlantError(RuntimeError):
    """The simulation left its physical range (NaN, overspeed, capsizing)."""


@numba.njit(cache=True)
def _airy_u_and_a(t, omega, phase, cu, ca, u, a):
    """u[i, j] = Σ_n cu[n, j] cos(φ_n − ω_n t_i), a[i, j] = Σ_n ca[n, j] sin(φ_n − ω_n t_i).

    Plain loops in a fixed order: the result does not depend on BLAS threads, so the plant
    node and the in-process run compute the same bits.
    """
    nt, nc, nz = t.shape[0], omega.shape[0], cu.shape[1]
    for i in range(nt):
        for j in range(nz):
            u[i, j] = 0.0
            a[i, j] = 0.0
        for n in range(nc):
            th = phase[n] - omega[n] * t[i]
            c = math.cos(th)
            s = math.sin(th)
            for j in range(nz):
                u[i, j] += cu[n, j] * c
                a[i, j] += ca[n, j] * s


class StripKinematics:
    """Horizontal water velocity and acceleration at the Morison strips on the control grid.

    Evaluated from a fwt_env sea state (linear Airy waves at x = 0, the undisplaced hull)
    in chunks of ``chunk`` steps, so that a long run never holds more than one chunk.
    """

    def __init__(self, sea, strip_z, t0: float, dt: float, chunk: int = 1200):
        self.sea, self.z = sea, np.asarray(strip_z, dtype=float)
        self.t0, self.dt, self.chunk = float(t0), float(dt), int(chunk)
        self._k0 = None
        self._u = self._a = None
        self._airy = None
        if all(hasattr(sea, n) for n in ('amplitude', 'omega', 'phase', 'k', 'depth')):
            # Linear Airy sea at x = 0 (fwt_env.waves.LinearSea): u = Σ a ω C cos θ and
            # du/dt = Σ a ω² C sin θ, θ = φ − ω t, C = cosh(k(z+h))/sinh(kh) (depth_factors).
            from fwt_env.waves import depth_factors
            c, _ = depth_factors(sea.k, self.z, sea.depth)
            a, w = sea.amplitude[:, None], sea.omega[:, None]
            self._airy = (np.ascontiguousarray(sea.omega, dtype=float),
                          np.ascontiguousarray(sea.phase, dtype=float),
                          np.ascontiguousarray(a * w * c), np.ascontiguousarray(a * w**2 * c))

    def at(self, k: int):
        """(u, du/dt) at the strips at t0 + k·dt, m/s and m/s²."""
        if self._k0 is None or not (self._k0 <= k < self._k0 + self.chunk):
            self._k0 = k
            t = self.t0 + (k + np.arange(self.chunk)) * self.dt
            if self._airy is not None:
                self._u = np.empty((t.size, self.z.size))
                self._a = np.empty((t.size, self.z.size))
                _airy_u_and_a(t, *self._airy, self._u, self._a)
            else:
                u, _, a, _ = self.sea.kinematics(t, self.z)
                self._u, self._a = np.ascontiguousarray(u), np.ascontiguousarray(a)
        i = k - self._k0
        return self._u[i], self._a[i]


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
        if self.x.shape != (N_STATE,):
            raise ValueError(f'initial state must have {N_STATE} entries')
        self.t0 = float(t0)
        self.k = 0
        self.pitch = float(pitch0)
        self.gen_torque = float(torque0)
        #: wind speed at t_k (m/s): set by :meth:`step`; before the first step the caller may set it
        #: (only :meth:`measure` with ``acceleration=True`` needs it)
        self.wind = None
        still = sea is None or getattr(sea, 'Hs', 0.0) == 0.0
        self.waves = None if still else StripKinematics(sea, model.strips[4], self.t0, self.dt)

    @property
    def time(self) -> float:
        """Current simulation time t_k, s (computed from the step count: no drift)."""
        return self.t0 + self.k * self.dt

    def measure(self, acceleration: bool = False) -> dict:
        """Sensor values at t_k: generator speed (rad/s), applied pitch (rad), nacelle position (m)
        and velocity (m/s), rotor speed (rad/s); with ``acceleration`` also the nacelle fore-aft
        acceleration (m/s², what a nacelle accelerometer reads, e.g. for ROSCO's floating feedback)."""
        m = self.model
        pos, vel = m.nacelle_motion(self.x)
        out = {'time': self.time, 'gen_speed': float(self.x[7] * m.gearbox_ratio),
               'pitch': self.pitch, 'nacelle_position': pos, 'nacelle_velocity': vel,
               'rotor_speed': float(self.x[7])}
        if acceleration:
            out['nacelle_acceleration'] = self.nacelle_acceleration()
        return out

    def nacelle_acceleration(self, h: float = 1e-3) -> float:
        """Absolute fore-aft acceleration of the tower top at t_k, m/s².

        d/dt of the nacelle velocity along the motion: the velocity v(x) of :meth:`Model.nacelle_motion`
        evaluated at x ± h·ẋ, ẋ = Model.derivatives(x) with the wind at t_k and the actuator values
        applied during the last interval (what an accelerometer reads just before the new command), by a
        central difference: error O(h²·v'''), below 1e-8 m/s² for h = 1 ms here.
        """
        if self.wind is None:
            raise RuntimeError('Plant.nacelle_acceleration: the wind at t_k is unknown (set Plant.wind)')
        uw = aw = None
        if self.waves is not None:
            uw, aw = self.waves.at(self.k)
        dx = self.model.derivatives(self.x, self.wind, self.pitch, self.gen_torque, uw, aw)
        _, vp = self.model.nacelle_motion(self.x + h * dx)
        _, vm = self.model.nacelle_motion(self.x - h * dx)
        return (vp - vm) / (2.0 * h)

    def record(self, wind: float, pitch: float, gen_torque: float) -> np.ndarray:
        """All output channels at t_k with command (pitch, gen_torque) and wind ``wind``."""
        if self.waves is None:
            return self.model.outputs(self.time, self.x, wind, pitch, gen_torque)
        uw, aw = self.waves.at(self.k)
        return self.model.outputs(self.time, self.x, wind, pitch, gen_torque, uw=uw, aw=aw)

    def step(self, wind_now: float, wind_next: float, pitch: float, gen_torque: float) -> None:
        """Integrate from t_k to t_{k+1} with the command held."""
        if not (math.isfinite(pitch) and math.isfinite(gen_torque)):
            raise PlantError(f'non-finite command at t = {self.time:.3f} s: pitch {pitch}, '
                             f'torque {gen_torque}')
        waves = None
        if self.waves is not None:
            uw0, aw0 = self.waves.at(self.k)
            uw1, aw1 = self.waves.at(self.k + 1)
            waves = (uw0, uw1, aw0, aw1)
        x = self.model.advance(self.x, self.dt, self.substeps, wind_now, wind_next, pitch,
                               gen_torque, waves)
        if not np.all(np.isfinite(x)):
            raise PlantError(f'the state became non-finite after t = {self.time:.3f} s')
        if abs(x[1]) > 1.2 or abs(x[2]) > 0.5 * self.model.param('L_t') or x[7] < -1.0 or x[7] > 5.0:
            raise PlantError(f'the system left its physical range after t = {self.time:.3f} s '
                             f'(platform pitch {math.degrees(x[1]):.1f} deg, tower top {x[2]:.2f} m, '
                             f'rotor speed {x[7] * 30 / math.pi:.1f} rpm)')
        self.x = x
        self.k += 1
        self.pitch = float(pitch)
        self.gen_torque = float(gen_torque)
        self.wind = float(wind_next)
