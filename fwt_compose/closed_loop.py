"""The whole closed loop in compiled code: plant, baseline controller and output channels, step after step.

``fwt simulate`` and the studies run here; the ROS 2 node graph steps :class:`fwt_sim.plant.Plant` and the
Python controller object one control interval at a time. Both paths call the SAME compiled kernels in the same
order, so they give the same numbers bit for bit, for the 4-DOF and the 9-DOF model (test/test_closed_loop.py):

* the model: :func:`fwt_sim.model.advance` (RK4 over one control interval), :func:`fwt_sim.model.outputs`
  (the model's channel vector; the loop calls their bodies: advance_in on work arrays it allocates once per
  block, outputs_k on the kinematics its sensors computed at the same state), :func:`fwt_sim.model.nacelle_motion` (the nacelle velocity the controller
  sees) and the state check of :meth:`Plant.step` (``fwt_sim.plant._state_ok`` with the plant's own limits);
* the controller: :func:`fwt_controller.baseline.controller_step` over the controller object's own constants
  and state arrays (both controller kinds, both region-3 laws, both pitch-rate references);
* the wind: the samples ``wind.speed(t_k)`` on the control grid, from the same vectorised call as the
  step-at-a-time run and the environment node (a linear interpolation of a wind record per sample point,
  evaluated once per run);
* the waves: the wave vectors of the plant's :class:`fwt_compose.wave_kinematics.StripKinematics`, chunk by chunk as
  :meth:`~fwt_compose.wave_kinematics.StripKinematics.at` gives them.

One control step k is the sequence of fwt_sim.plant: measure at t_k (generator speed, applied pitch, nacelle
velocity), controller, record every channel with the new command and v_k, integrate to t_k+1 with the command
held and the wind linear from v_k to v_k+1, check the new state.

The compiled loop runs in blocks (4096 steps in still water, one wave chunk with waves): between blocks Python
gets control back, so Ctrl-C stops a long run and keeps what was computed, a progress line can be printed, and
the wave kinematics are evaluated one chunk at a time (memory independent of the duration, beyond the bounded
cache of fwt_compose.wave_kinematics that shares chunks between runs with the same sea). A step that leaves
the physical range stops the loop at that step; the message is the one of :class:`fwt_sim.plant.PlantError`,
obtained by replaying that one step through :meth:`Plant.step` (which must fail the same way: checked).

The model adapter below is the only place that knows the model's kernels: re-point it there when they change.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from fwt_controller.baseline import controller_step

from fwt_sim.borrowed import borrow, hold
from fwt_sim.model import advance_in, nacelle_motion, outputs_k, work_size
from fwt_sim.plant import Plant, PlantError, _state_ok

#: Steps per compiled block in still water (about 15 ms of work: Ctrl-C and progress stay responsive).
BLOCK = 4096

#: Status codes of :func:`run_steps`.
OK, BAD_COMMAND, NON_FINITE, OUT_OF_RANGE = 0, 1, 2, 3


# ------------------------------------------------------------------------------------------ model adapter
# Everything the loop needs from the model, in one place: its arrays, the integration of one control
# interval, the output channels, the sensors and the physical-range check of Plant.step. These helpers are not
# cached on their own: they are compiled into run_steps, whose cache key covers the kernels they call.

def model_arrays(model) -> tuple:
    """(p, ap, strips): the packed parameters the model kernels take."""
    return model.p, model.ap, model.strips


def plant_checks(plant: Plant) -> tuple:
    """(rotor-speed state index, state indices and limits of the range check): what Plant.step checks."""
    return plant._i_speed, plant._check_idx, plant._check_lim


@numba.njit
def _borrow_strips(strips):
    """The model's table and hydrodynamic arrays (model.STRIPS_FIELDS) as borrowed views (fwt_sim.borrowed)."""
    return (borrow(strips[0]), borrow(strips[1]), borrow(strips[2]), borrow(strips[3]), borrow(strips[4]),
            borrow(strips[5]))


@numba.njit
def _advance(x, p, ap, strips, dt, n_sub, v0, v1, pitch, torque, w0, w1, M, work, xn):
    """The state one control interval later into xn (Plant.step; model.advance's arithmetic on the loop's work
    arrays)."""
    advance_in(x, p, ap, strips, dt, n_sub, v0, v1, pitch, torque, w0, w1, M, work, xn)


@numba.njit
def _record(t, x, p, ap, strips, v, pitch, torque, w, out, kin):
    """Every output channel into ``out`` (Plant.record); kin: the output kinematics at x, from _sensors at the same
    state (model.outputs computes them with the same kernel, nacelle_motion)."""
    outputs_k(t, x, p, ap, strips, v, pitch, torque, w, out, kin)


@numba.njit
def _sensors(x, p, ap, kin, i_speed):
    """(generator speed rad/s, nacelle fore-aft velocity m/s): Plant.measure()."""
    pos, vel = nacelle_motion(x, p, kin)
    return x[i_speed] * ap[2], vel


@numba.njit
def _check(x, idx, lim, i_speed):
    """OK, NON_FINITE or OUT_OF_RANGE for a new state: Plant.step's own check."""
    r = _state_ok(x, idx, lim, i_speed)
    return OK if r == 0 else (NON_FINITE if r == 1 else OUT_OF_RANGE)


# ------------------------------------------------------------------------------------------ one command

@numba.njit
def command_step(k, n, t0, dt, n_sub, x, act, pitch, torque, v, w, i0, i1, p, ap, strips, row, kin, M, work, xn,
                 i_speed, check_idx, check_lim):
    """Steps 3 and 4 of control step k, once the command (pitch rad, torque N·m) is known: every output channel
    of t_k into ``row`` (Plant.record; kin: the kinematics at x, from _sensors at x), then, unless k == n, the
    integration to t_k+1 with the command held and the wind linear from v[k] to v[k+1], waves w[i0] .. w[i1]
    (Plant.step; M, work, xn: the work arrays of _advance), and the state check.

    On OK (k < n) x and act become the state and the applied [pitch, torque] of t_k+1; otherwise they are left
    at t_k. Returns OK, BAD_COMMAND, NON_FINITE or OUT_OF_RANGE. :func:`run_steps` calls it with the baseline's
    command, fwt_compose.stepping with a command from outside (a learning environment's action): the same
    kernels in the same order, so a command equal to the baseline's gives the same bits.
    """
    _record(t0 + k * dt, x, p, ap, strips, v[k], pitch, torque, w[i0], row, kin)
    if k == n:
        return OK
    if not (math.isfinite(pitch) and math.isfinite(torque)):
        return BAD_COMMAND
    _advance(x, p, ap, strips, dt, n_sub, v[k], v[k + 1], pitch, torque, w[i0], w[i1], M, work, xn)
    code = _check(xn, check_idx, check_lim, i_speed)
    if code != OK:
        return code
    for i in range(x.shape[0]):
        x[i] = xn[i]
    act[0] = pitch
    act[1] = torque
    return OK


# ------------------------------------------------------------------------------------------ the loop

def _compile_run_steps():
    # numba's cache of this loop and of the kernels it links in is keyed on all their sources by
    # fwt_config/jitcache.py (numba itself keys a function on its own file only)
    @numba.njit(cache=True)
    def run_steps(k_start, k_stop, n, t0, dt, n_sub, x, act, cc, cs, v, w, wave_k0, p, ap, strips, data, kin,
                  i_speed, check_idx, check_lim):
        """Control steps k = k_start .. k_stop-1 of a run of n intervals (rows k = 0 .. n).

        x: state at t_k_start, updated in place to the state of the last completed step; act: [pitch, torque]
        applied during the previous interval (the measured pitch), updated likewise; cc, cs: controller constants
        and state (cs updated); v: wind at every t_k of the run, m/s; w: wave vectors, row k - wave_k0 for step k,
        or wave_k0 < 0 for still water (row 0 for every k); data: (n + 1, channels) output rows; kin: work array
        of the kinematics; i_speed, check_idx, check_lim: see plant_checks.

        Returns (status, k): (OK, k_stop) when every step ran; otherwise the step k whose integration failed
        (row k is recorded, x is still the state at t_k) and the reason (BAD_COMMAND, NON_FINITE, OUT_OF_RANGE).
        """
        nx = x.shape[0]
        M_ = np.empty((nx // 2, nx // 2))        # the kernels' work arrays: once per block, not per step
        work_ = np.empty(work_size(nx, strips[5][5]))
        xn_ = np.empty(nx)
        M, work, xn = borrow(M_), borrow(work_), borrow(xn_)
        x, act, cc, cs, v, w, p, ap, data, kin, check_idx, check_lim = (
            borrow(x), borrow(act), borrow(cc), borrow(cs), borrow(v), borrow(w), borrow(p), borrow(ap),
            borrow(data), borrow(kin), borrow(check_idx), borrow(check_lim))
        strips = _borrow_strips(strips)
        still = wave_k0 < 0
        status, k_end = OK, k_stop
        for k in range(k_start, k_stop):
            gen_speed, nacelle_velocity = _sensors(x, p, ap, kin, i_speed)
            pitch, torque = controller_step(cc, cs, gen_speed, act[0], nacelle_velocity)
            i0 = 0 if still else k - wave_k0
            i1 = 0 if still else i0 + 1
            code = command_step(k, n, t0, dt, n_sub, x, act, pitch, torque, v, w, i0, i1, p, ap, strips, data[k],
                                kin, M, work, xn, i_speed, check_idx, check_lim)
            if code != OK:
                status, k_end = code, k
                break
            if k == n:
                k_end = k + 1
                break
        hold(M_, work_, xn_)                      # their views were borrowed: they live until here
        return status, k_end

    return run_steps


run_steps = _compile_run_steps()


def supports(controller) -> bool:
    """Whether the compiled loop can run this controller (the baseline kernels: both shipped kinds)."""
    return hasattr(controller, 'kernel_constants') and hasattr(controller, 'kernel_state')


def _wave_block(plant: Plant, k: int, n: int):
    """(w, k_stop): the wave vectors of steps k .. k_stop (k_stop: the end of the plant's wave chunk that holds
    k, at most n + 1), each as StripKinematics.at gives it, the row of k_stop included."""
    sk = plant.waves
    rows = sk.rows(k)
    stop = min(k + rows.shape[0], n + 1)
    m = stop - k
    w = np.empty((m + 1, rows.shape[1]))
    w[:m] = rows[:m]
    w[m] = sk.at(stop) if stop <= n else rows[m - 1]    # the row after the last step of the run is never used
    return w, stop


def simulate(plant: Plant, controller, v, n: int, progress=None, block: int = BLOCK):
    """Run the n control intervals of ``plant`` (at its step 0) under ``controller`` with wind samples v[0..n].

    The plant and the controller objects are left in the state the run ended with, as the step-at-a-time loop
    leaves them. progress: callable(sim_time) called after every block but the last. block: steps per block in
    still water (with waves a block is one wave chunk of the plant). Returns (data, stopped): the rows computed
    and '' or the reason the run stopped early (the PlantError message, or 'interrupted at ...').
    """
    if plant.k != 0:
        raise ValueError('the compiled loop starts at step 0 of a plant')
    from fwt_controller.baseline import Measurement
    m = plant.measure()
    controller.start(Measurement(m['time'], m['gen_speed'], m['pitch'], m['nacelle_velocity']))
    v = np.ascontiguousarray(v, dtype=float)
    if v.shape != (n + 1,):
        raise ValueError(f'expected {n + 1} wind samples, got {v.shape}')
    model = plant.model
    p, ap, strips = model_arrays(model)
    i_speed, check_idx, check_lim = plant_checks(plant)
    data = np.empty((n + 1, len(model.channels)))
    x = plant.x.copy()
    act = np.array([plant.pitch, plant.gen_torque])
    cc, cs = controller.kernel_constants, controller.kernel_state
    kin = np.empty(plant._kin.shape[0])
    still = np.ascontiguousarray(model.still_water[None, :])
    k = 0
    try:
        while k <= n:
            if plant.waves is None:
                w, wk0, stop = still, -1, min(k + block, n + 1)
            else:
                (w, stop), wk0 = _wave_block(plant, k, n), k
            status, k_next = run_steps(k, stop, n, plant.t0, plant.dt, plant.substeps, x, act, cc, cs, v, w,
                                       wk0, p, ap, strips, data, kin, i_speed, check_idx, check_lim)
            if status != OK:
                return data[:k_next + 1], _replay_failure(plant, x, act, k_next, v, data[k_next])
            k = k_next
            _sync(plant, x, act, min(k, n), v)
            if progress is not None and k <= n:     # the caller reports the end itself
                progress(plant.time)
    except KeyboardInterrupt:
        return data[:k], f'interrupted at t = {plant.time:.2f} s'
    return data, ''


def _sync(plant: Plant, x, act, k: int, v) -> None:
    """Leave the Plant object at step k as Plant.step leaves it: state, step, applied command, wind at t_k."""
    plant.x = x.copy()
    plant.k = k
    plant.pitch, plant.gen_torque = float(act[0]), float(act[1])
    if k > 0:
        plant.wind = float(v[k])


def _replay_failure(plant: Plant, x, act, k: int, v, row) -> str:
    """The PlantError message of the failed step k: the same step again through Plant.step."""
    _sync(plant, x, act, k, v)
    ci = plant.model.channel_index
    pitch = float(row[ci['blade_pitch']])
    torque = float(row[ci['gen_torque']])
    try:
        plant.step(v[k], v[k + 1], pitch, torque)
    except PlantError as exc:
        return str(exc)
    raise AssertionError(f'the compiled loop stopped at step {k} but Plant.step accepts it: the two paths '
                         f'disagree (fwt_compose.closed_loop._check against fwt_sim.plant.Plant.step)')
