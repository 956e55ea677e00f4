"""A small policy file and the controller that runs it outside the environment (a ROS 2 node, examples/).

:class:`LinearPolicy`: a = tanh(W · (obs − mu)/sigma + b), one output per action entry, for the mode
'residual' (a in (−1, 1), times residual_limit rad on the baseline PI's pitch); saved as a .npz with its
options (mode, history, residual_limit, the scenario's controller file) so that a node runs it as the
environment did. :class:`PolicyController` is the environment's step outside it, for the graph: from the
measurement (generator speed, applied pitch and torque, nacelle velocity and acceleration) the observation
with its history, the policy's action, the baseline's command (the same compiled controller_step), the
actuators (fwt_compose.stepping.actuate) and the baseline's last pitch set to the applied one.
"""
from __future__ import annotations

import math
import os
import zipfile

import numpy as np

from fwt_compose.stepping import N_FEAT

FORMAT = 'fwt-linear-policy-1'


class PolicyError(ValueError):
    """A policy file that does not load: the message names the file, the entry and what was expected."""


class LinearPolicy:
    """a = tanh(W (obs - mu) / sigma + b): W (n_act, n_obs), b (n_act,), mu and sigma (n_obs,), sigma > 0."""

    def __init__(self, W, b, mu, sigma, mode='residual', history=0, residual_limit=math.radians(2.0),
                 controller='nrel5mw_oc3', note=''):
        self.W = np.atleast_2d(np.asarray(W, dtype=float))
        self.b = np.asarray(b, dtype=float).reshape(-1)
        self.mu = np.asarray(mu, dtype=float).reshape(-1)
        self.sigma = np.asarray(sigma, dtype=float).reshape(-1)
        self.mode, self.history, self.residual_limit = mode, int(history), float(residual_limit)
        self.controller, self.note = controller, note

    @property
    def n_obs(self) -> int:
        return (self.history + 1) * N_FEAT

    def act(self, obs) -> np.ndarray:
        """The action for one observation (n_obs,) or a batch (N, n_obs)."""
        z = (np.asarray(obs, dtype=float) - self.mu) / self.sigma
        return np.tanh(z @ self.W.T + self.b)

    def save(self, path: str) -> str:
        """Write the policy to ``path`` (.npz), atomically (a temp name, then renamed)."""
        from fwt_config.files import atomic_output
        path = os.path.abspath(path)
        if not path.endswith('.npz'):
            raise PolicyError(f'{path}: a policy file ends in .npz')
        with atomic_output(path) as tmp:
            np.savez(tmp, format=np.array(FORMAT), W=self.W, b=self.b, mu=self.mu, sigma=self.sigma,
                     mode=np.array(self.mode), history=np.array(self.history),
                     residual_limit=np.array(self.residual_limit), controller=np.array(self.controller),
                     note=np.array(self.note))
        return path

    @classmethod
    def load(cls, path: str) -> 'LinearPolicy':
        """Read and check a policy file; PolicyError naming the file and the entry otherwise."""
        try:
            with open(path, 'rb') as fh:
                magic = fh.read(4)
        except FileNotFoundError:
            raise PolicyError(f'{path}: no such policy file') from None
        except OSError as exc:
            raise PolicyError(f'{path}: cannot read the policy file: {exc.strerror}') from None
        if magic != b'PK\x03\x04':
            raise PolicyError(f'{path}: not a policy file (a .npz written by LinearPolicy.save is a zip archive)')
        try:
            z = np.load(path, allow_pickle=False)
        except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
            raise PolicyError(f'{path}: not a policy file (.npz written by LinearPolicy.save): {exc}') from None
        with z:
            need = ('format', 'W', 'b', 'mu', 'sigma', 'mode', 'history', 'residual_limit', 'controller')
            missing = [k for k in need if k not in z.files]
            if missing:
                raise PolicyError(f"{path}: entry '{missing[0]}' missing; a policy file holds {', '.join(need)}")
            if str(z['format']) != FORMAT:
                raise PolicyError(f"{path}: entry 'format' is {str(z['format'])!r}; expected {FORMAT!r}")
            mode = str(z['mode'])
            if mode != 'residual':
                raise PolicyError(f"{path}: entry 'mode' is {mode!r}; this loader runs 'residual' policies")
            history = int(z['history'])
            if not 0 <= history <= 100:
                raise PolicyError(f"{path}: entry 'history' = {history}; expected an integer in [0, 100]")
            rl = float(z['residual_limit'])
            if not (math.isfinite(rl) and 0.0 < rl <= 0.5):
                raise PolicyError(f"{path}: entry 'residual_limit' = {rl}; expected a number in (0, 0.5] rad")
            n_obs = (history + 1) * N_FEAT
            arrays = {k: np.asarray(z[k], dtype=float) for k in ('W', 'b', 'mu', 'sigma')}
            shapes = {'W': (1, n_obs), 'b': (1,), 'mu': (n_obs,), 'sigma': (n_obs,)}
            for k, shape in shapes.items():
                if arrays[k].shape != shape:
                    raise PolicyError(f"{path}: entry '{k}' has shape {arrays[k].shape}; expected {shape} "
                                      f'(history {history}: {n_obs} observation entries, one action)')
                if not np.all(np.isfinite(arrays[k])):
                    raise PolicyError(f"{path}: entry '{k}' holds a non-finite number")
            if np.any(arrays['sigma'] <= 0.0):
                raise PolicyError(f"{path}: entry 'sigma' must be > 0 everywhere")
            return cls(arrays['W'], arrays['b'], arrays['mu'], arrays['sigma'], mode, history, rl,
                       str(z['controller']), str(z['note']) if 'note' in z.files else '')


class PolicyController:
    """The environment's step in mode 'residual' outside it: :meth:`command` from one measurement.

    params: the baseline's BaselineParams (the controller file of the policy's scenario)."""

    def __init__(self, policy: LinearPolicy, params):
        from fwt_controller.baseline import BaselineController
        self.policy = policy
        self.baseline = BaselineController(params)
        self.obs = np.zeros(policy.n_obs)
        self.started = False

    def command(self, gen_speed: float, pitch: float, torque: float, nacelle_velocity: float,
                nacelle_acceleration: float) -> tuple[float, float]:
        """(pitch rad, torque N·m) demanded for this measurement (SI units, as on /fwt/measurement)."""
        from fwt_compose.stepping import actuate
        from fwt_controller.baseline import S_PITCH, controller_step
        m = np.array([gen_speed, pitch, torque, nacelle_velocity, nacelle_acceleration], dtype=float)
        if not self.started:
            self.baseline.reset(gen_speed=gen_speed, pitch=pitch, gen_torque=torque)
            self.obs[:] = np.tile(m, self.policy.history + 1)
            self.started = True
        else:
            self.obs[N_FEAT:] = self.obs[:-N_FEAT].copy()
            self.obs[:N_FEAT] = m
        a = float(self.policy.act(self.obs)[0])
        b = self.baseline
        bp, bt = controller_step(b.kernel_constants, b.kernel_state, float(gen_speed), float(pitch),
                                 float(nacelle_velocity))
        p_cmd, t_cmd = actuate(b.kernel_constants, float(pitch), float(torque), bp + a * self.policy.residual_limit,
                               bt)
        b.kernel_state[S_PITCH] = p_cmd
        return float(p_cmd), float(t_cmd)
