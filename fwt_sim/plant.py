"""The plant as a stepping object: one control interval at a time.

Both the in-process simulation (fwt_compose/simulate.py) and the ROS 2 ``plant`` node
drive the model through this class, so that they compute the same numbers.  The wave vectors come from
the composition layer (fwt_compose.wave_kinematics), which evaluates a sea state of the inputs at the
model's strips: the plant knows the hull, not the sea.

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


def range_limits(model: Model) -> list[tuple[int, float, str]]:
    """(state index, limit, label) of the plant's range checks |x_i| <= limit (m or rad) on the model's
    coordinates: platform tilt, tower top, heave (the steady state of fwt_sim.oppoint is held to the same)."""
    names = model.dof_names
    return [(names.index(c), lim, lab) for c, lim, lab in (
        ('platform_pitch', 1.2, 'platform pitch'), ('platform_roll', 1.2, 'platform roll'),
        ('tower_top_fore_aft', 0.5 * model.param('L_t'), 'tower top fore-aft'),
        ('tower_top_side_side', 0.5 * model.param('L_t'), 'tower top side-side'),
        ('platform_heave', 0.5 * model.platform.draft, 'platform heave')) if c in names]


class PlantError(RuntimeError):
    """The simulation left its physical range (NaN, overspeed, capsizing)."""


class Plant:
    """State holder around a :class:`Model` with fixed-step integration.

    dt: control interval, s; substeps: RK4 steps per interval.
    x0: initial state [q, q̇]; pitch0/torque0: actuator values before the first command.
    waves: the wave vectors of the model on the control grid (an object whose ``at(k)`` gives the vector at
    t0 + k·dt and ``rows(k)`` those of the chunk that holds k, fwt_compose.wave_kinematics.StripKinematics) or
    None for still water.
    """

    def __init__(self, model: Model, dt: float, substeps: int, x0, pitch0: float,
                 torque0: float, t0: float = 0.0, waves=None):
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
        self.waves = waves
        n = model.n_dof
        self._i_speed = n + model.dof('rotor_azimuth')
        self._checks = range_limits(model)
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
