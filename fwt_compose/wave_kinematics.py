"""The wave vector of the model on the control grid: a sea state of the inputs (fwt_env.waves) evaluated
at the Morison strips and Froude-Krylov pressure points of a plant's hull (fwt_sim.model).

The composition layer's part: the sea knows nothing of the hull and the plant nothing of the sea.

A linear Airy sea is a fixed sum of components, so its wave vectors are synthesised a whole chunk of control
steps at a time by a non-uniform FFT (:func:`_chunk_nufft`, docs/model.md §2.1 "Wave kinematics by NUFFT"):
per step the loop reads a table row. The component frequencies of fwt_env's JONSWAP sea are random inside their
bins (a non-periodic record), so a plain inverse FFT on the control grid is not exact; a type-1 NUFFT with a
Gaussian kernel is, to a bound of a few 1e-13 of the sea's amplitude sum. Chunks start at multiples of the chunk
length on the record's own step grid, so a row does not depend on the order in which steps are asked for, and
computed chunks are kept in a process-wide cache (:data:`CACHE`) keyed on everything that enters them: the runs
of a study with the same sea state and seed (every design of a sweep) share one synthesis.
"""
from __future__ import annotations

import hashlib
import math
import threading
from collections import OrderedDict

import numba
import numpy as np

from fwt_env.waves import depth_factors

#: Oversampling of the NUFFT's fine grid (mr = SIGMA · chunk) and half-width of the Gaussian spreading in grid
#: points (2 K + 1 points per source): the aliasing and truncation errors are below 2 exp(-π K (σ-1)/(σ-1/2))
#: = 5.6e-15 of the amplitude sum; rounding in the FFT, amplified at most e^{α/4} = 66 times by the
#: deconvolution at the chunk's edges, adds a few 1e-14 (docs/model.md §2.1).
SIGMA = 2
K_SPREAD = 16
#: Steps per chunk: the FFT costs O(log chunk) per step, the spreading O(1/chunk); 4096 steps (3.4 min at 20 Hz)
#: is about the minimum of their sum and 2.7 MB of table.
CHUNK = 4096
#: Smallest transform: a short chunk (a test's 7 steps) is synthesised on this many points and cut.
_M_MIN = 32


@numba.njit(cache=True)
def _spread(xi, beta, K, h, inv4tau, mr, grid):
    """grid[j, l] = Σ_s beta[s, j] exp(−(l h − ξ_s)² / (4τ)) over the 2K + 1 grid points l nearest each ξ_s
    (mod mr), h = 2π/mr; grid entries outside the sources' band are left as they are (zero).

    xi: source positions ξ_s, rad per step (any real); beta: (n_sources, n_columns) complex weights; grid:
    (n_columns, mr) complex. The sums run first on a band buffer (contiguous, vectorized over the kernel's
    points), then fold into grid. Plain loops in a fixed order: the bits do not depend on threads.
    """
    nsrc, ncol = beta.shape
    nq = 2 * K + 1
    lo = 0
    hi = 0
    for s in range(nsrc):
        ls = int(math.floor(xi[s] / h + 0.5))
        if s == 0 or ls < lo:
            lo = ls
        if s == 0 or ls > hi:
            hi = ls
    lo -= K
    nb = hi + K + 1 - lo
    br = np.zeros((ncol, nb))
    bi = np.zeros((ncol, nb))
    wq = np.empty(nq)
    for s in range(nsrc):
        ls = int(math.floor(xi[s] / h + 0.5))
        for q in range(nq):
            d = (ls + q - K) * h - xi[s]
            wq[q] = math.exp(-d * d * inv4tau)
        o = ls - K - lo
        for j in range(ncol):
            b = beta[s, j]
            re, im = b.real, b.imag
            rr = br[j]
            ri = bi[j]
            for q in range(nq):
                rr[o + q] += re * wq[q]
                ri[o + q] += im * wq[q]
    if nb <= mr:
        for j in range(ncol):
            for i in range(nb):
                grid[j, (lo + i) % mr] = complex(br[j, i], bi[j, i])
    else:                                   # a short chunk: the band wraps onto itself
        for j in range(ncol):
            for i in range(mr):
                grid[j, i] = 0.0
            for i in range(nb):
                grid[j, (lo + i) % mr] += complex(br[j, i], bi[j, i])
    return lo, nb


@numba.njit(cache=True)
def _unpack(f, m, c, tau, mr, out):
    """out[i, 2 + 2t] + i out[i, 3 + 2t] = S_t(i − c) for i < m: the FFT f of the spread grid at m' = i − c,
    deconvolved by sqrt(π/τ) e^{τ m'²} / mr; a last column without a partner takes the real part only."""
    ncol = out.shape[1] - 2
    nt = f.shape[0]
    g = math.sqrt(math.pi / tau) / mr
    for i in range(m):
        mp = i - c
        d = g * math.exp(tau * mp * mp)
        l = mp % mr
        row = out[i]
        for t in range(nt):
            v = f[t, l]
            row[2 + 2 * t] = v.real * d
            if 2 * t + 1 < ncol:
                row[3 + 2 * t] = v.imag * d


def _gauss_params(m_eff: int):
    """(mr, h, τ) of the NUFFT for m_eff outputs: τ = α/m_eff², α = π K / (σ (σ − 1/2)) (Greengard & Lee 2004)."""
    mr = SIGMA * m_eff
    alpha = math.pi * K_SPREAD / (SIGMA * (SIGMA - 0.5))
    return mr, 2.0 * math.pi / mr, alpha / m_eff**2


#: FFT input and output buffers by shape, with the band the last spreading wrote: (grid, f, lo, nb), per thread
#: (a multi-threaded Dask worker may synthesise two seas at once). Reusing them spares the page faults of two
#: fresh arrays of several MB per chunk.
_LOCAL = threading.local()


def _chunk_nufft(omega, phase, half_p, half_m, t_first, dt, m, out):
    """Columns 2.. of the wave vectors at t_first + i dt, i < m, into out[:m, 2:].

    The real columns c = Σ_n CC[n, c] cos θ_n + SS[n, c] sin θ_n with θ_n = φ_n − ω_n t are taken two at a time
    as the real and imaginary part of one complex sum S(i) = Σ_n P_n e^{iθ_n} + Q_n e^{−iθ_n} (half_p = P,
    half_m = Q, see StripKinematics). With the centre t_c = t_first + c dt (c = m_eff / 2) and
    θ_n = ψ_n − ω_n dt (i − c), S is a type-1 non-uniform DFT of 2N sources at ξ = ±ω_n dt: Gaussian spreading
    onto SIGMA·m_eff points, one FFT per complex column, deconvolution by the Gaussian's Fourier coefficients
    sqrt(τ/π) e^{−τ (i−c)²} (docs/model.md §2.1).
    """
    m_eff = max(_M_MIN, m + (m & 1))
    c = m_eff // 2
    mr, h, tau = _gauss_params(m_eff)
    psi = phase - omega * (t_first + c * dt)
    e = np.exp(1j * psi)[:, None]
    beta = np.ascontiguousarray(np.concatenate([half_p * e, half_m * np.conj(e)]))
    x = omega * dt
    xi = np.concatenate([x, -x])
    shape = (beta.shape[1], mr)
    buffers = getattr(_LOCAL, 'buffers', None)
    if buffers is None:
        buffers = _LOCAL.buffers = {}
    buf = buffers.get(shape)
    if buf is None:
        buf = buffers[shape] = [np.zeros(shape, dtype=complex), np.empty(shape, dtype=complex), 0, 0]
    grid, f, lo0, nb0 = buf
    if nb0:                                  # clear what the last chunk of another band wrote
        grid[:, np.arange(lo0, lo0 + nb0) % mr] = 0.0
    buf[2], buf[3] = _spread(xi, beta, K_SPREAD, h, 1.0 / (4.0 * tau), mr, grid)
    np.fft.fft(grid, axis=1, out=f)
    _unpack(f, m, c, tau, mr, out)


class WaveCache:
    """Computed wave chunks of this process, least recently used first out beyond ``max_bytes``.

    Key: a digest of the sea's components, the hull's depths, ρg, t0, dt, the chunk length and the chunk's
    index, so two plants with the same sea state and seed at the same strips share every chunk (common random
    numbers across the designs of a study). The arrays are shared: callers must not write into them.
    """

    def __init__(self, max_bytes: int = 128 * 2**20):
        self.max_bytes = int(max_bytes)
        self._d: OrderedDict = OrderedDict()
        self._lock = threading.Lock()
        self.bytes = 0
        self.hits = self.misses = 0

    def get(self, key):
        with self._lock:
            w = self._d.get(key)
            if w is None:
                self.misses += 1
                return None
            self._d.move_to_end(key)
            self.hits += 1
            return w

    def put(self, key, w) -> None:
        with self._lock:
            if key in self._d or w.nbytes > self.max_bytes:
                return
            self._d[key] = w
            self.bytes += w.nbytes
            while self.bytes > self.max_bytes:
                _, old = self._d.popitem(last=False)
                self.bytes -= old.nbytes

    def clear(self) -> None:
        with self._lock:
            self._d.clear()
            self.bytes = 0


#: The process's wave chunks (see WaveCache). ``CACHE.max_bytes = 0`` turns sharing off.
CACHE = WaveCache()


class StripKinematics:
    """The wave vector of the model (fwt_sim.model: heading, horizontal water velocity and acceleration
    at the Morison strips, dynamic pressure at the Froude-Krylov pressure points) on the control grid.

    Evaluated from a fwt_env sea state (linear Airy waves at x = 0, the undisplaced hull; the sea's
    ``heading``, rad from +x, default 0) in chunks of ``chunk`` steps, chunk j holding steps j·chunk ..
    (j+1)·chunk − 1, so that a long run never holds more than one chunk (plus what the shared CACHE keeps).
    rho_g: ρ g of the water, for the dynamic pressure ρ g Σ a cosh(k(z+h))/cosh(kh) cos θ.
    """

    def __init__(self, sea, strip_z, t0: float, dt: float, chunk: int = CHUNK, pressure_z=(),
                 rho_g: float = 1025.0 * 9.80665, cache: WaveCache | None = None):
        self.sea, self.z = sea, np.asarray(strip_z, dtype=float)
        self.zp = np.asarray(pressure_z, dtype=float)
        self.t0, self.dt, self.chunk = float(t0), float(dt), int(chunk)
        self.heading = float(getattr(sea, 'heading', 0.0))
        self.rho_g = float(rho_g)
        self.cache = CACHE if cache is None else cache
        self._k0 = None
        self._w = None
        self._airy = None
        self._key = None
        if all(hasattr(sea, n) for n in ('amplitude', 'omega', 'phase', 'k', 'depth')):
            cc, ss = self.coefficients()
            # the real columns two at a time as one complex column: A = CC[2t] + i CC[2t+1], B likewise of SS;
            # A cos θ + B sin θ = P e^{iθ} + Q e^{−iθ} with P = (A − iB)/2, Q = (A + iB)/2
            if cc.shape[1] % 2:
                cc = np.concatenate([cc, np.zeros((cc.shape[0], 1))], axis=1)
                ss = np.concatenate([ss, np.zeros((ss.shape[0], 1))], axis=1)
            a = cc[:, 0::2] + 1j * cc[:, 1::2]
            b = ss[:, 0::2] + 1j * ss[:, 1::2]
            self._airy = (np.ascontiguousarray(sea.omega, dtype=float), np.ascontiguousarray(sea.phase, dtype=float),
                          0.5 * (a - 1j * b), 0.5 * (a + 1j * b))
            h = hashlib.sha1()
            for arr in (sea.omega, sea.phase, sea.amplitude, sea.k, self.z, self.zp):
                h.update(np.ascontiguousarray(arr, dtype=float).tobytes())
            h.update(np.array([sea.depth, self.heading, self.rho_g, self.t0, self.dt]).tobytes())
            self._key = h.hexdigest()

    def coefficients(self):
        """(CC, SS), each (components, size − 2): column c of the wave vector (after the heading) is
        Σ_n CC[n, c] cos θ_n + SS[n, c] sin θ_n, θ_n = φ_n − ω_n t (linear Airy sea at x = 0).

        u = Σ a ω C cos θ and du/dt = Σ a ω² C sin θ with C = cosh(k(z+h))/sinh(kh) (depth_factors);
        p = ρ g Σ a C tanh(kh) cos θ.
        """
        sea = self.sea
        c, _ = depth_factors(sea.k, self.z, sea.depth)
        cp, _ = depth_factors(sea.k, self.zp, sea.depth)
        a, w = sea.amplitude[:, None], sea.omega[:, None]
        kh = sea.k[:, None] * sea.depth
        th = np.tanh(kh) if math.isfinite(sea.depth) else np.ones_like(kh)
        ns, npk = self.z.size, self.zp.size
        cc = np.zeros((a.shape[0], 2 * ns + npk))
        ss = np.zeros_like(cc)
        cc[:, :ns] = a * w * c
        ss[:, ns:2 * ns] = a * w**2 * c
        cc[:, 2 * ns:] = self.rho_g * a * cp * th
        return cc, ss

    def direct(self, k0: int, m: int) -> np.ndarray:
        """The wave vectors of steps k0 .. k0 + m − 1 by the direct sum over components (the reference of the
        NUFFT: numpy and BLAS, not bit-reproducible across thread counts; tests only)."""
        cc, ss = self.coefficients()
        t = self.t0 + (k0 + np.arange(m)) * self.dt
        th = self.sea.phase[None, :] - np.outer(t, self.sea.omega)
        w = np.empty((m, self.size))
        w[:, 0], w[:, 1] = math.cos(self.heading), math.sin(self.heading)
        w[:, 2:] = np.cos(th) @ cc + np.sin(th) @ ss
        return w

    def error_bound(self, k0: int, m: int) -> np.ndarray:
        """Bound on |NUFFT − exact sum| of each column (after the heading) over steps k0 .. k0 + m − 1, in the
        column's unit (docs/model.md §2.1): B1 (2 e^{−E} + ε (log2 mr + 2) e^{α/4} + 2 ε ω_max |t|_max) with B1
        = Σ_n (|CC[n, c]| + |SS[n, c]|) the column's amplitude sum, E = π K (σ − 1)/(σ − 1/2) (aliasing and
        truncation of the Gaussian), α = π K / (σ (σ − 1/2)) (the deconvolution's largest gain is e^{α/4}), the
        last term the rounding of the phase ω t, in the direct sum as here."""
        cc, ss = self.coefficients()
        b1 = np.sum(np.abs(cc) + np.abs(ss), axis=0)
        m_eff = max(_M_MIN, self.chunk + (self.chunk & 1))
        mr = SIGMA * m_eff
        alpha = math.pi * K_SPREAD / (SIGMA * (SIGMA - 0.5))
        e = alpha * SIGMA * (SIGMA - 1.0)
        eps = np.finfo(float).eps
        t_max = max(abs(self.t0 + k0 * self.dt), abs(self.t0 + (k0 + m) * self.dt)) + self.chunk * self.dt
        return b1 * (2.0 * math.exp(-e) + eps * (math.log2(mr) + 2.0) * math.exp(alpha / 4.0)
                     + 2.0 * eps * float(np.max(self.sea.omega)) * t_max)

    @property
    def size(self) -> int:
        return 2 + 2 * self.z.size + self.zp.size

    def _compute(self, k0: int) -> np.ndarray:
        w = np.empty((self.chunk, self.size))
        w[:, 0] = math.cos(self.heading)
        w[:, 1] = math.sin(self.heading)
        if self._airy is not None:
            om, ph, hp, hm = self._airy
            _chunk_nufft(om, ph, hp, hm, self.t0 + k0 * self.dt, self.dt, self.chunk, w)
        else:
            t = self.t0 + (k0 + np.arange(self.chunk)) * self.dt
            u, _, a, _ = self.sea.kinematics(t, self.z)
            ns = self.z.size
            w[:, 2:2 + ns] = u
            w[:, 2 + ns:2 + 2 * ns] = a
            w[:, 2 + 2 * ns:] = 0.0   # no pressure model for a non-Airy sea
        return w

    def at(self, k: int) -> np.ndarray:
        """The wave vector at t0 + k·dt (see fwt_sim.model)."""
        if self._w is None or self._w.shape[0] != self.chunk or not (self._k0 <= k < self._k0 + self.chunk):
            k0 = (k // self.chunk) * self.chunk
            key = None if self._key is None else (self._key, self.chunk, k0)
            w = None if key is None else self.cache.get(key)
            if w is None:
                w = self._compute(k0)
                if key is not None:
                    self.cache.put(key, w)
            self._k0, self._w = k0, w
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
