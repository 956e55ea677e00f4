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

import numpy as np

from .model import CHANNEL_INDEX, CHANNELS, N_STATE, Model


class PlantError(RuntimeError):
    """The simulation left its physical range (NaN, overspeed, capsizing)."""


class Plant:
    """State holder around a :class:`Model` with fixed-step integration.

    dt: control interval, s; substeps: RK4 steps per interval.
    x0: initial state [q, q̇]; pitch0/torque0: actuator values before the first command.
    """

    def __init__(self, model: Model, dt: float, substeps: int, x0, pitch0: float,
                 torque0: float, t0: float = 0.0):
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
        self._out = np.empty(len(CHANNELS))

    @property
    def time(self) -> float:
        """Current simulation time t_k, s (computed from the step count: no drift)."""
        return self.t0 + self.k * self.dt

    def measure(self) -> dict:
        """Sensor values at t_k: generator speed (rad/s), applied pitch (rad), nacelle velocity (m/s)."""
        m = self.model
        out = m.outputs(self.time, self.x, 0.0, self.pitch, self.gen_torque, self._out)
        return {'time': self.time, 'gen_speed': float(self.x[7] * m.gearbox_ratio),
                'pitch': self.pitch, 'nacelle_velocity': float(out[CHANNEL_INDEX['nacelle_velocity']]),
                'rotor_speed': float(self.x[7])}

    def record(self, wind: float, pitch: float, gen_torque: float) -> np.ndarray:
        """All output channels at t_k with command (pitch, gen_torque) and wind ``wind``."""
        return self.model.outputs(self.time, self.x, wind, pitch, gen_torque)

    def step(self, wind_now: float, wind_next: float, pitch: float, gen_torque: float) -> None:
        """Integrate from t_k to t_{k+1} with the command held."""
        if not (math.isfinite(pitch) and math.isfinite(gen_torque)):
            raise PlantError(f'non-finite command at t = {self.time:.3f} s: pitch {pitch}, '
                             f'torque {gen_torque}')
        x = self.model.advance(self.x, self.dt, self.substeps, wind_now, wind_next, pitch,
                               gen_torque)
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
