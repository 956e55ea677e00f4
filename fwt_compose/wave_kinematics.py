"""The wave vector of the model on the control grid: a sea state of the inputs (fwt_env.waves) evaluated
at the Morison strips and Froude-Krylov pressure points of a plant's hull (fwt_sim.model).

The composition layer's part: the sea knows nothing of the hull and the plant nothing of the sea.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from fwt_env.waves import depth_factors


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
        :meth:`at` gives them (the compiled closed loop, fwt_compose.closed_loop, takes its waves from here)."""
        self.at(k)
        return self._w[k - self._k0:]


def strip_kinematics(sea, model, t0: float, dt: float):
    """The wave vectors of ``model`` under ``sea`` from t0 on the grid of dt, or None in still water (no sea
    or a significant height of 0)."""
    if sea is None or getattr(sea, 'Hs', 0.0) == 0.0:
        return None
    return StripKinematics(sea, model.strip_z, t0, dt, pressure_z=model.pressure_z, rho_g=model.water_rho_g)
