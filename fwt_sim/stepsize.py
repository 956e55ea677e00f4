"""The largest stable step of the classical RK4 integrator for a model at an operating point.

RK4 maps a mode e^{λt} over one step h to R(λh), R(z) = 1 + z + z²/2 + z³/6 + z⁴/24; the numerical
solution of a decaying mode stays bounded only while |R(λh)| ≤ 1 (on the imaginary axis up to
|λh| = 2√2, on the negative real axis to 2.785).  The modes are the eigenvalues of the Jacobian of the
state derivative at the initial state (central differences, the model as it is integrated); modes
that grow physically (Re λ > 0, e.g. a negatively damped platform) are left to the simulation itself.
A scenario whose step h = controller.dt / substeps exceeds the limit is refused before it runs
(fwt_compose.simulate.make_plant), instead of diverging into a PlantError after many steps.
"""
from __future__ import annotations

import math

import numpy as np


def check_whole_steps(duration: float, dt: float, where: str) -> None:
    """A run of ``duration`` s must be a whole number of control steps of ``dt`` s (the time grid t_k = k dt
    of the plant, the recorder and every study ends on it); ConfigError naming ``where`` otherwise."""
    from fwt_config.schema import ConfigError
    n = duration / dt
    if abs(n - round(n)) > 1e-9 * max(1.0, n):
        raise ConfigError(f'{where}: {duration:g} s is not a whole number of controller steps dt = {dt:g} s')


def rk4_amplification(z: complex) -> float:
    return abs(1 + z + z * z / 2 + z ** 3 / 6 + z ** 4 / 24)


def jacobian(model, x0, wind: float, pitch: float, gen_torque: float) -> np.ndarray:
    """∂ẋ/∂x at x0 (central differences with steps scaled to each state)."""
    x0 = np.asarray(x0, dtype=float)
    n = x0.size
    J = np.empty((n, n))
    for j in range(n):
        h = 1e-6 * max(1.0, abs(x0[j]))
        e = np.zeros(n)
        e[j] = h
        J[:, j] = (model.derivatives(x0 + e, wind, pitch, gen_torque)
                   - model.derivatives(x0 - e, wind, pitch, gen_torque)) / (2 * h)
    return J


def max_stable_step(eigenvalues) -> tuple[float, complex | None]:
    """(largest h with |R(λh)| ≤ 1 for every decaying eigenvalue, the limiting eigenvalue)."""
    best, which = math.inf, None
    for lam in eigenvalues:
        if lam.real > 0 or abs(lam) < 1e-12:
            continue
        lo, hi = 0.0, 3.0 / abs(lam)         # |λh| = 3 is outside the RK4 region everywhere
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if rk4_amplification(lam * mid) <= 1.0 + 1e-12:
                lo = mid
            else:
                hi = mid
        if lo < best:
            best, which = lo, complex(lam)
    return best, which


def stable_step(model, x0, wind: float, pitch: float, gen_torque: float, disk_parts=None) -> tuple:
    """(largest stable RK4 step h_max in s, the limiting eigenvalue or None) for the model at x0.

    Kept on the model: the runs of a study from one initial state (a batch, a sweep's gain grid) solve it once.
    disk_parts: every number of the model its state derivative depends on (fwt_compose.simulate._model_key):
    then the limit is also kept in fwt_config/diskcache.py, keyed by those numbers, the state and the sources of
    fwt_sim, and a later process takes it from there (the Jacobian's 2n derivative evaluations load a compiled
    kernel a run does not otherwise call: about 15 ms of a short ``fwt simulate``). A hit is the stored float64
    and complex128: bit for bit what the computation gives.
    """
    x0 = np.asarray(x0, dtype=float)
    key = ('max_stable_step', x0.tobytes(), float(wind), float(pitch), float(gen_torque))
    cache = getattr(model, '_cache', None)
    hit = cache.get(key) if cache is not None else None
    if hit is None:
        def solve():
            h_max, worst = max_stable_step(np.linalg.eigvals(jacobian(model, x0, wind, pitch, gen_torque)))
            return {'h_max': np.array([h_max]), 'eigenvalue': np.array([complex('nan') if worst is None else worst])}
        if disk_parts is not None:
            from fwt_config import diskcache
            got = diskcache.cached(diskcache.key('max-stable-step', ('fwt_sim',), *disk_parts, x0, *key[2:]), solve)
        else:
            got = solve()
        lam = complex(got['eigenvalue'][0])
        hit = float(got['h_max'][0]), (None if np.isnan(lam.real) else lam)
        if cache is not None:
            if len(cache) > 64:           # a long study of many initial states: keep the memory bounded
                cache.clear()
            cache[key] = hit
    return hit


def check_step(model, x0, wind: float, pitch: float, gen_torque: float, h: float, where: str,
               disk_parts=None) -> None:
    """ConfigError (naming ``where``) if the RK4 step h is not stable for the model at x0 (see
    :func:`stable_step` for ``disk_parts``)."""
    from fwt_config.schema import ConfigError
    h_max, worst = stable_step(model, x0, wind, pitch, gen_torque, disk_parts)
    if h > h_max:
        raise ConfigError(f'{where}: the RK4 step controller.dt / substeps = {h:g} s is unstable for the '
                          f"model's fastest mode (|lambda| = {abs(worst):.3g} rad/s, period "
                          f'{2 * math.pi / abs(worst):.3g} s); a stable step is at most {h_max:.3g} s: raise '
                          f'substeps to {math.ceil(h / (0.9 * h_max))} or more, or lower controller.dt')
