"""An episode stepped one command at a time from outside: the compiled step of a learning environment.

``fwt_learn`` (a Gymnasium environment) hands its action to :func:`episode_step` once per control interval;
:func:`batch_step` steps many episodes of one model in one compiled call (without the GIL: EpisodeBatch
runs slices of a batch in several threads). Both run the
sequence of :func:`fwt_compose.closed_loop.run_steps` through the same :func:`~fwt_compose.closed_loop.command_step`
(record row k with the command, RK4 over the interval, the plant's range check), with the command from the
action instead of from the baseline controller, so a policy that returns the baseline's command gives the bits
of ``fwt simulate`` (test/test_learn_env.py). Per step k, with the measurement of t_k already in ``obs``:

1. the command of the action (:data:`MODES`):
   ``pitch``: the pitch demand a[0] (rad), the generator torque of the baseline's torque law;
   ``pitch_torque``: pitch a[0] (rad) and torque a[1] (N·m);
   ``residual``: the baseline's command plus a[0] · residual scale (rad) on the pitch;
   the baseline controller (:func:`fwt_controller.baseline.controller_step`, its state array) runs in ``pitch``
   and ``residual`` on the same measurement; its last pitch command is then set to the applied pitch, so its
   torque-region choice and gain schedule follow what the blades do;
2. the actuators, as the baseline limits its own command (so they leave the baseline's command unchanged):
   pitch rate ±PC_MaxRat·dt from the applied pitch, then the pitch range [PC_MinPit, PC_MaxPit]; torque rate
   ±VS_MaxRat·dt from the applied torque, then [0, VS_MaxTq]. A step where they changed the command is counted
   (ist[I_LIMITED]);
3. :func:`~fwt_compose.closed_loop.command_step`: row k, the integration to t_k+1, the check;
4. row k+1 with the command held (the reward's channels at t_k+1; the next step records it again with its own
   command), the measurement of t_k+1 (generator speed, applied pitch and torque, nacelle fore-aft velocity and
   acceleration) into obs, shifting the past samples along;
5. the reward (:data:`REWARD_TERMS`), or the termination penalty when the step left the physical range.

The nacelle acceleration is Plant.nacelle_acceleration's central difference along the state derivative, compiled
(the same kernels, derivatives and nacelle_motion, in the same order).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from fwt_controller.baseline import (C_DPITCH_MAX, C_DTRQ_MAX, C_MAXTQ, C_PMAX, C_PMIN, S_PITCH,
                                     controller_step)
from fwt_sim.borrowed import borrow, hold
from fwt_sim.model import derivatives, nacelle_motion, work_size

from .closed_loop import OK, _borrow_strips, _record, _sensors, command_step

#: Action modes (ist[I_MODE]).
MODES = ('pitch', 'pitch_torque', 'residual')
MODE_PITCH, MODE_PITCH_TORQUE, MODE_RESIDUAL = range(3)

#: Entries of the integer state array of an episode.
I_K, I_N, I_NSUB, I_WK0, I_ISPEED, I_MODE, I_STATUS, I_LIMITED, I_HIST, I_CH_ROTOR, I_CH_PVEL, I_CH_TT, \
    I_CH_TBM = range(13)
N_IST = 13
#: Entries of the float state array of an episode.
F_T0, F_DT, F_RES, F_REWARD, F_OMEGA_REF, F_XT0, F_M0 = range(7)
N_FST = 7

#: Features of one measurement in the observation, with units (docs/learning.md).
FEATURES = (('gen_speed', 'rad/s'), ('pitch', 'rad'), ('gen_torque', 'N m'), ('nacelle_velocity', 'm/s'),
            ('nacelle_acceleration', 'm/s^2'))
N_FEAT = len(FEATURES)

#: Reward terms (the weights array, in this order) and the scale each quantity is divided by before squaring:
#: a typical magnitude in above-rated turbulence, so a weight of 1 gives terms of order 1.
REWARD_TERMS = ('rotor_speed', 'platform_pitch_rate', 'tower_base_moment', 'pitch_travel', 'paper_J',
                'termination')
#: rotor-speed error as a fraction of the rated rotor speed (10 %); platform pitch rate 0.01 rad/s (0.57 deg/s);
#: tower-base moment about its initial steady value, 10 MN m; pitch travel as a fraction of the largest
#: change per step (PC_MaxRat · dt, not squared).
SCALE_SPEED_FRACTION, SCALE_PITCH_RATE, SCALE_MOMENT = 0.1, 0.01, 1e7
#: eq. 15's weights k_φ (on the rotor speed, rad/s) and k_xt (on the tower-top displacement, m).
K_PHI, K_XT = 10.0, 1.0
#: Step of the central difference of the nacelle acceleration (s, as Plant.nacelle_acceleration).
H_ACC = 1e-3


@numba.njit
def acceleration(x, p, ap, strips, wind, pitch, torque, w, kin):
    """Absolute fore-aft acceleration of the tower top (m/s²) at state x: Plant.nacelle_acceleration compiled."""
    n = x.shape[0]
    dx = np.empty(n)
    derivatives(x, p, ap, strips, wind, pitch, torque, w, dx)
    xp = np.empty(n)
    xm = np.empty(n)
    for i in range(n):
        xp[i] = x[i] + H_ACC * dx[i]
        xm[i] = x[i] - H_ACC * dx[i]
    _, vp = nacelle_motion(xp, p, kin)
    _, vm = nacelle_motion(xm, p, kin)
    return (vp - vm) / (2.0 * H_ACC)


@numba.njit(cache=True)
def actuate(cc, pitch_applied, torque_applied, pitch, torque):
    """(pitch rad, torque N·m) after the actuators (step 2 of the module docstring): the pitch rate limit
    ±PC_MaxRat·dt about the applied pitch, then [PC_MinPit, PC_MaxPit]; the torque rate limit ±VS_MaxRat·dt about
    the applied torque, then [0, VS_MaxTq]. cc: the baseline controller's constants array (the limits of its file).
    The baseline applies the same limits to its own command, which they therefore leave as it is."""
    dmax = cc[C_DPITCH_MAX]
    if pitch - pitch_applied > dmax:
        pitch = pitch_applied + dmax
    elif pitch_applied - pitch > dmax:
        pitch = pitch_applied - dmax
    if pitch < cc[C_PMIN]:
        pitch = cc[C_PMIN]
    elif pitch > cc[C_PMAX]:
        pitch = cc[C_PMAX]
    tmax = cc[C_DTRQ_MAX]
    if torque - torque_applied > tmax:
        torque = torque_applied + tmax
    elif torque_applied - torque > tmax:
        torque = torque_applied - tmax
    if torque < 0.0:
        torque = 0.0
    elif torque > cc[C_MAXTQ]:
        torque = cc[C_MAXTQ]
    return pitch, torque


@numba.njit
def _measure(ist, x, act, v, w, i_w, p, ap, strips, kin, obs, shift):
    """The measurement of t_k (k = ist[I_K]) into obs[0:N_FEAT]; with shift the past samples move one slot on,
    else every slot gets it (the start of an episode)."""
    gen_speed, nv = _sensors(x, p, ap, kin, ist[I_ISPEED])
    acc = acceleration(x, p, ap, strips, v[ist[I_K]], act[0], act[1], w[i_w], kin)
    h = ist[I_HIST]
    if shift:
        for j in range(h, 0, -1):
            for f in range(N_FEAT):
                obs[j * N_FEAT + f] = obs[(j - 1) * N_FEAT + f]
    for j in range(1 if shift else h + 1):
        o = j * N_FEAT
        obs[o] = gen_speed
        obs[o + 1] = act[0]
        obs[o + 2] = act[1]
        obs[o + 3] = nv
        obs[o + 4] = acc


@numba.njit(cache=True)
def observe_start(ist, x, act, v, w, p, ap, strips, kin, obs):
    """The first observation of an episode (step ist[I_K]): the measurement of t_k in every history slot."""
    _measure(ist, x, act, v, w, 0 if ist[I_WK0] < 0 else ist[I_K] - ist[I_WK0], p, ap, strips, kin, obs, False)


@numba.njit
def _step_one(a0, a1, ist, fst, x, act, cc, cs, v, w, p, ap, strips, data, kin, check_idx, check_lim, rw, obs,
              M, work, xn):
    """One control step of one episode (the module docstring): ist, fst, x, act, cs, data, obs updated; M, work,
    xn: command_step's work arrays. Returns the status of command_step (OK: the episode goes on, or has reached
    its last row)."""
    _sensors(x, p, ap, kin, ist[I_ISPEED])          # kin: the kinematics at x_k, for row k (as in run_steps)
    k = ist[I_K]
    n = ist[I_N]
    mode = ist[I_MODE]
    # 1. the command
    if mode == MODE_PITCH_TORQUE:
        pitch, torque = a0, a1
    else:
        bp, bt = controller_step(cc, cs, obs[0], act[0], obs[3])
        torque = bt
        pitch = a0 if mode == MODE_PITCH else bp + a0 * fst[F_RES]
    # 2. the actuators
    cp, ct = pitch, torque
    pitch, torque = actuate(cc, act[0], act[1], pitch, torque)
    if pitch != cp or torque != ct:
        ist[I_LIMITED] += 1
    dmax = cc[C_DPITCH_MAX]
    if mode != MODE_PITCH_TORQUE:
        cs[S_PITCH] = pitch
    # 3. record row k, integrate, check
    still = ist[I_WK0] < 0
    i0 = 0 if still else k - ist[I_WK0]
    i1 = 0 if still else i0 + 1
    nrow = data.shape[0]
    dt = fst[F_DT]
    t0 = fst[F_T0]
    p_before = act[0]
    code = command_step(k, n, t0, dt, ist[I_NSUB], x, act, pitch, torque, v, w, i0, i1, p, ap, strips,
                        data[k % nrow], kin, M, work, xn, ist[I_ISPEED], check_idx, check_lim)
    ist[I_STATUS] = code
    if code != OK:
        fst[F_REWARD] = -rw[5] * (n - k)
        return code
    k += 1
    ist[I_K] = k
    # 4. row k+1 with the command held, the new measurement
    row = data[k % nrow]
    _sensors(x, p, ap, kin, ist[I_ISPEED])
    _record(t0 + k * dt, x, p, ap, strips, v[k], act[0], act[1], w[i1], row, kin)
    _measure(ist, x, act, v, w, i1, p, ap, strips, kin, obs, True)
    # 5. the reward
    om_ref = fst[F_OMEGA_REF]
    d_om = row[ist[I_CH_ROTOR]] - om_ref
    e = d_om / (SCALE_SPEED_FRACTION * om_ref)
    r = rw[0] * e * e
    e = row[ist[I_CH_PVEL]] / SCALE_PITCH_RATE
    r += rw[1] * e * e
    e = (row[ist[I_CH_TBM]] - fst[F_M0]) / SCALE_MOMENT
    r += rw[2] * e * e
    r += rw[3] * abs(act[0] - p_before) / dmax
    d_xt = row[ist[I_CH_TT]] - fst[F_XT0]
    r += rw[4] * (K_PHI * K_PHI * d_om * d_om + K_XT * K_XT * d_xt * d_xt)
    fst[F_REWARD] = -r
    return OK


@numba.njit(cache=True)
def episode_step(a0, a1, ist, fst, x, act, cc, cs, v, w, p, ap, strips, data, kin, check_idx, check_lim, rw, obs):
    """One control step of one episode with the action (a0, a1): see the module docstring. Returns the status
    (closed_loop.OK, BAD_COMMAND, NON_FINITE, OUT_OF_RANGE); the reward is fst[F_REWARD]."""
    nx = x.shape[0]
    M_ = np.empty((nx // 2, nx // 2))
    work_ = np.empty(work_size(nx, strips[5][5]))
    xn_ = np.empty(nx)
    code = _step_one(a0, a1, ist, fst, borrow(x), borrow(act), borrow(cc), borrow(cs), borrow(v), borrow(w),
                     borrow(p), borrow(ap), _borrow_strips(strips), borrow(data), borrow(kin), borrow(check_idx),
                     borrow(check_lim), borrow(rw), borrow(obs), borrow(M_), borrow(work_), borrow(xn_))
    hold(M_, work_, xn_)                      # their views were borrowed: they live until here
    return code


@numba.njit
def _batch_one(i, A, IST, FST, X, ACT, CC, CS, V, W, p, ap, strips, DATA, KIN, check_idx, check_lim, RW, OBS,
               M, work, xn):
    if IST[i, I_K] >= IST[i, I_N] or IST[i, I_STATUS] != OK:
        return                                              # over: the caller resets it
    _step_one(A[i, 0], A[i, 1], IST[i], FST[i], X[i], ACT[i], CC[i], CS[i], V[i], W[i], p, ap, strips, DATA[i],
              KIN[i], check_idx, check_lim, RW, OBS[i], M, work, xn)


@numba.njit(cache=True, nogil=True)
def batch_step(A, IST, FST, X, ACT, CC, CS, V, W, p, ap, strips, DATA, KIN, check_idx, check_lim, RW, OBS):
    """episode_step for every episode i of a batch of one model (row i of each array); an episode that is over
    (its last row reached, or stopped) is left as it is. Without the GIL: EpisodeBatch runs slices of a batch in
    several threads at once (each row is touched by one call only)."""
    # borrowed views (fwt_sim.borrowed): no reference counting of the rows in the loop
    A, IST, FST, X, ACT, CC, CS, V, W, p, ap, DATA, KIN, check_idx, check_lim, RW, OBS = (
        borrow(A), borrow(IST), borrow(FST), borrow(X), borrow(ACT), borrow(CC), borrow(CS), borrow(V), borrow(W),
        borrow(p), borrow(ap), borrow(DATA), borrow(KIN), borrow(check_idx), borrow(check_lim), borrow(RW),
        borrow(OBS))
    strips = _borrow_strips(strips)
    nx = X.shape[1]
    M_ = np.empty((nx // 2, nx // 2))
    work_ = np.empty(work_size(nx, strips[5][5]))
    xn_ = np.empty(nx)
    M, work, xn = borrow(M_), borrow(work_), borrow(xn_)
    for i in range(A.shape[0]):
        _batch_one(i, A, IST, FST, X, ACT, CC, CS, V, W, p, ap, strips, DATA, KIN, check_idx, check_lim, RW, OBS,
                   M, work, xn)
    hold(M_, work_, xn_)


def reward_weights(terms: dict | None, source: str = 'reward') -> np.ndarray:
    """The weights array of a reward mapping {term: weight} (REWARD_TERMS; missing terms 0); ValueError naming
    the term for an unknown name or a weight that is not a finite number >= 0."""
    w = np.zeros(len(REWARD_TERMS))
    for name, value in (terms or {}).items():
        if name not in REWARD_TERMS:
            raise ValueError(f"{source}: unknown reward term {name!r}; accepted: {', '.join(REWARD_TERMS)}")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
            raise ValueError(f'{source}.{name}: expected a finite weight >= 0, got {value!r}')
        w[REWARD_TERMS.index(name)] = float(value)
    return w


# ------------------------------------------------------------------------------------------ episodes

class Episode:
    """One episode of a scenario, ready for :func:`episode_step`: the plant at step 0 as ``fwt simulate`` starts it
    (fwt_compose.simulate.make_plant: steady state, controller reset, the scenario's sea at the hull), the wind
    samples of the whole run and the arrays of the kernel.

    mode: one of MODES; history: past measurements in the observation (0: the current one only);
    residual_scale: rad per unit of action in mode 'residual'; weights: reward_weights(...); keep_rows: keep every
    output row (rows 0 .. n, for the rollout's record) or only the last two.
    """

    def __init__(self, scn, model=None, mode: str = 'pitch', history: int = 0, residual_scale: float = 0.0,
                 weights=None, keep_rows: bool = True):
        from .closed_loop import model_arrays, plant_checks
        from .simulate import make_plant, wind_samples
        if mode not in MODES:
            raise ValueError(f"mode: {mode!r}; accepted: {', '.join(MODES)}")
        self.scenario = scn
        model, controller, wind, plant = make_plant(scn, model)
        self.model, self.controller, self.wind, self.plant = model, controller, wind, plant
        n = int(round(scn.duration / scn.dt))
        self.n = n
        self.v = np.ascontiguousarray(wind_samples(wind, plant.t0, scn.dt, n), dtype=float)
        self.p, self.ap, self.strips = model_arrays(model)
        i_speed, self.check_idx, self.check_lim = plant_checks(plant)
        self.x = plant.x.copy()
        self.act = np.array([plant.pitch, plant.gen_torque])
        self.cc = controller.kernel_constants
        self.cs = controller.kernel_state
        self.kin = np.empty(plant._kin.shape[0])
        nch = len(model.channels)
        self.data = np.empty((n + 1 if keep_rows else 2, nch))
        ci = model.channel_index
        ist = np.zeros(N_IST, np.int64)
        ist[I_N], ist[I_NSUB], ist[I_ISPEED] = n, plant.substeps, i_speed
        ist[I_MODE], ist[I_STATUS], ist[I_HIST] = MODES.index(mode), OK, int(history)
        ist[I_CH_ROTOR], ist[I_CH_PVEL] = ci['rotor_speed'], ci['pitch_velocity']
        ist[I_CH_TT], ist[I_CH_TBM] = ci['tower_top'], ci['tower_base_moment']
        self.ist = ist
        start = plant.record(self.v[0], plant.pitch, plant.gen_torque)    # the initial steady channels
        fst = np.zeros(N_FST)
        fst[F_T0], fst[F_DT], fst[F_RES] = plant.t0, plant.dt, residual_scale
        fst[F_OMEGA_REF] = controller.params.rated_gen_speed / model.gearbox_ratio
        fst[F_XT0], fst[F_M0] = start[ci['tower_top']], start[ci['tower_base_moment']]
        self.fst = fst
        self.weights = np.zeros(len(REWARD_TERMS)) if weights is None else np.asarray(weights, dtype=float)
        self.still = np.ascontiguousarray(model.still_water[None, :])
        self.wave_stop = n + 1
        self.w = self.still
        ist[I_WK0] = -1
        if plant.waves is not None:
            self.refill_waves()
        self.obs = np.empty((int(history) + 1) * N_FEAT)
        observe_start(ist, self.x, self.act, self.v, self.w, self.p, self.ap, self.strips, self.kin, self.obs)

    @property
    def k(self) -> int:
        """The current step (the observation is the measurement of t_k)."""
        return int(self.ist[I_K])

    def needs_waves(self) -> bool:
        """Whether the next step needs wave vectors beyond the buffer (call refill_waves first)."""
        return self.ist[I_K] >= self.wave_stop

    def refill_waves(self) -> np.ndarray:
        """The wave vectors of steps k .. the end of the plant's wave chunk that holds k (and the row after it),
        as closed_loop.simulate takes them; returns the new buffer (self.w)."""
        from .closed_loop import _wave_block
        k = int(self.ist[I_K])
        self.w, self.wave_stop = _wave_block(self.plant, k, self.n)
        self.ist[I_WK0] = k
        return self.w

    def step(self, a0: float, a1: float = 0.0) -> int:
        """One control step with the action (a0, a1); the status (closed_loop.OK, ...); reward: fst[F_REWARD]."""
        if self.ist[I_K] >= self.wave_stop:
            self.refill_waves()
        return episode_step(a0, a1, self.ist, self.fst, self.x, self.act, self.cc, self.cs, self.v, self.w, self.p,
                            self.ap, self.strips, self.data, self.kin, self.check_idx, self.check_lim,
                            self.weights, self.obs)

    def rows(self) -> np.ndarray:
        """The output rows computed so far (keep_rows): rows 0 .. k-1 with their commands, row k with the last
        command held."""
        return self.data[:self.k + 1]

    def stop_message(self) -> str:
        """The PlantError message of the failed step k, replayed through Plant.step (as closed_loop.simulate)."""
        from .closed_loop import _replay_failure
        k = self.k
        return _replay_failure(self.plant, self.x, self.act, k, self.v, self.data[k % self.data.shape[0]])


class EpisodeBatch:
    """Many episodes of one model and one length stepped by one compiled call (:func:`batch_step`).

    The episodes' arrays become rows of the batch's arrays (each Episode then works on views of its row), so
    :meth:`load` puts a new episode into a slot without touching the others. threads: the batch is cut into this
    many slices, stepped at once in as many threads (None or 1: one call in the calling thread).
    """

    def __init__(self, episodes, threads: int | None = None):
        e0 = episodes[0]
        N = len(episodes)
        self.threads = threads
        self.model, self.n = e0.model, e0.n
        self.p, self.ap, self.strips = e0.p, e0.ap, e0.strips
        self.check_idx, self.check_lim = e0.check_idx, e0.check_lim
        self.weights = e0.weights
        self.waves = e0.plant.waves is not None
        from .wave_kinematics import CHUNK
        rows = CHUNK + 1 if self.waves else 1
        self.IST = np.zeros((N, N_IST), np.int64)
        self.FST = np.zeros((N, N_FST))
        self.X = np.zeros((N, e0.x.shape[0]))
        self.ACT = np.zeros((N, 2))
        self.CC = np.zeros((N, e0.cc.shape[0]))
        self.CS = np.zeros((N, e0.cs.shape[0]))
        self.V = np.zeros((N, e0.n + 1))
        self.W = np.zeros((N, rows, e0.still.shape[1]))
        self.DATA = np.zeros((N, e0.data.shape[0], e0.data.shape[1]))
        self.KIN = np.zeros((N, e0.kin.shape[0]))
        self.OBS = np.zeros((N, e0.obs.shape[0]))
        self.A = np.zeros((N, 2))
        self.episodes = [None] * N
        # threads > 1: that many slices of the batch, each stepped by the compiled kernel (without the GIL) in a
        # thread of a pool; a thread that waits sleeps (numba's parallel launch spins, which on a shared machine
        # cost 5x the CPU time of the work)
        t = 1 if threads is None else max(1, min(int(threads), N))
        self._slices = None if t == 1 else [slice(j * N // t, (j + 1) * N // t) for j in range(t)]
        if self._slices is not None:
            from concurrent.futures import ThreadPoolExecutor
            self._pool = ThreadPoolExecutor(t, thread_name_prefix='fwt-batch')
        for i, ep in enumerate(episodes):
            self.load(i, ep)

    def load(self, i: int, ep: Episode) -> None:
        """Episode ep (at its step 0, same model, length and observation) into slot i."""
        if ep.model is not self.model or ep.n != self.n or ep.obs.shape != self.OBS.shape[1:] or \
                ep.data.shape != self.DATA.shape[1:]:
            raise ValueError('EpisodeBatch.load: the episode differs from the batch in model, length or arrays')
        for name, arr in (('ist', self.IST), ('fst', self.FST), ('x', self.X), ('act', self.ACT), ('cc', self.CC),
                          ('cs', self.CS), ('v', self.V), ('data', self.DATA), ('kin', self.KIN),
                          ('obs', self.OBS)):
            arr[i] = getattr(ep, name)
            setattr(ep, name, arr[i])
        self._put_waves(i, ep.w)
        ep.w = self.W[i]
        self.episodes[i] = ep

    def _put_waves(self, i: int, w) -> None:
        self.W[i, :w.shape[0]] = w

    def step(self, A) -> None:
        """One control step of every running episode with the actions A (N, 2); statuses: IST[:, I_STATUS],
        rewards FST[:, F_REWARD]."""
        if self.waves:
            for i in np.flatnonzero(self.IST[:, I_K] >= np.array([e.wave_stop for e in self.episodes])):
                ep = self.episodes[i]
                self._put_waves(i, ep.refill_waves())
                ep.w = self.W[i]
        self.A[:] = A
        if self._slices is None:
            self._kernel(slice(0, self.A.shape[0]))
        else:
            for f in [self._pool.submit(self._kernel, sl) for sl in self._slices]:
                f.result()

    def _kernel(self, sl) -> None:
        batch_step(self.A[sl], self.IST[sl], self.FST[sl], self.X[sl], self.ACT[sl], self.CC[sl], self.CS[sl],
                   self.V[sl], self.W[sl], self.p, self.ap, self.strips, self.DATA[sl], self.KIN[sl],
                   self.check_idx, self.check_lim, self.weights, self.OBS[sl])
