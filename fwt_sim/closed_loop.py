"""The whole closed loop in compiled code: plant, baseline controller and output channels, step after step.

``fwt simulate`` and the studies run here; the ROS 2 node graph steps :class:`fwt_sim.plant.Plant` and the
Python controller object one control interval at a time. Both paths call the SAME compiled kernels in the same
order, so they give the same numbers bit for bit (test/test_closed_loop.py):

* the model: :func:`fwt_sim.model.advance` (RK4 over one control interval), :func:`fwt_sim.model.outputs`
  (the CHANNELS vector) and the kinematics of the generated equations of motion (nacelle velocity);
* the controller: :func:`fwt_controller.baseline.controller_step` over the controller object's own constants
  and state arrays (both controller kinds, both region-3 laws, both pitch-rate references);
* the wind: the samples ``wind.speed(t_k)`` on the control grid, from the same vectorised call as the
  step-at-a-time run and the environment node (a linear interpolation of a wind record per sample point,
  evaluated once per run or, in a sweep, once per seed);
* the waves: the strip kinematics of :meth:`fwt_sim.plant.StripKinematics.block`.

One control step k is the sequence of fwt_sim.plant: measure at t_k (generator speed, applied pitch, nacelle
velocity), controller, record every channel with the new command and v_k, integrate to t_k+1 with the command
held and the wind linear from v_k to v_k+1, check the new state (the conditions of :meth:`Plant.step`).

The compiled loop runs in blocks of ``block`` steps: between blocks Python gets control back, so Ctrl-C stops a
long run and keeps what was computed, a progress line can be printed, and the wave kinematics are evaluated
one block at a time (memory independent of the duration). A step that leaves the physical range stops the loop
at that step; the message is the one of :class:`fwt_sim.plant.PlantError`, obtained by replaying that one step
through :meth:`Plant.step` (which must fail the same way: checked).

The model adapter below is the only place that knows the model's kernels and state layout: re-point it there
when the model changes (issue 9).
"""
from __future__ import annotations

import math

import numba
import numpy as np

from fwt_controller.baseline import controller_step

from . import _eom4 as eom
from .borrowed import borrow
from .model import CHANNEL_INDEX, CHANNELS, DOF_NAMES, N_DOF, advance, outputs
from .plant import Plant, PlantError

#: Steps per compiled block (about 15 ms of work in still water: Ctrl-C and progress stay responsive).
BLOCK = 4096

#: Status codes of :func:`run_steps`.
OK, BAD_COMMAND, NON_FINITE, OUT_OF_RANGE = 0, 1, 2, 3

N_CHANNELS = len(CHANNELS)


# ------------------------------------------------------------------------------------------ model adapter
# Everything the loop needs from the model, in one place: its arrays, the integration of one control
# interval, the output channels, the sensors and the physical-range check of Plant.step.

def model_arrays(model) -> tuple:
    """(p, ap, strips): the packed parameters the model kernels take."""
    return model.p, model.ap, model.strips


N_KIN = len(eom.KIN_NAMES)
# Where the loop finds what it needs in the state x = [q, q̇], the kinematics and the parameters.
_PITCH = DOF_NAMES.index('platform_pitch')
_TOWER = DOF_NAMES.index('tower_top_fore_aft')
_ROTOR_SPEED = N_DOF + DOF_NAMES.index('rotor_azimuth')
_Q = N_DOF
_NACELLE_VELOCITY = eom.KIN_NAMES.index('xd_top')
_L_T = eom.PARAM_NAMES.index('L_t')
_GEARBOX = 2                     # model.ap = [R, rho_air, gearbox ratio, c_t, generator efficiency]


@numba.njit(cache=True)
def _borrow_strips(strips):
    """The model's strip and table arrays as borrowed views (fwt_sim.borrowed)."""
    return (borrow(strips[0]), borrow(strips[1]), borrow(strips[2]), borrow(strips[3]), borrow(strips[4]),
            borrow(strips[5]), borrow(strips[6]))


@numba.njit(cache=True)
def _advance(x, p, ap, strips, dt, n_sub, v0, v1, pitch, torque, uw0, uw1, aw0, aw1):
    """The state one control interval later (Plant.step: Model.advance)."""
    return advance(x, p, ap, strips, dt, n_sub, v0, v1, pitch, torque, uw0, uw1, aw0, aw1)


@numba.njit(cache=True)
def _record(t, x, p, ap, strips, v, pitch, torque, uw, aw, out):
    """Every output channel into ``out`` (Plant.record: Model.outputs)."""
    outputs(t, x, p, ap, strips, v, pitch, torque, uw, aw, out)


@numba.njit(cache=True)
def _sensors(x, p, ap, kin):
    """(generator speed rad/s, nacelle fore-aft velocity m/s): Plant.measure() (Model.nacelle_motion)."""
    eom.kinematics(x[:_Q], x[_Q:], p, kin)
    return x[_ROTOR_SPEED] * ap[_GEARBOX], kin[_NACELLE_VELOCITY]


@numba.njit(cache=True)
def _check(x, p):
    """OK, NON_FINITE or OUT_OF_RANGE for a new state: the conditions of Plant.step, in its order."""
    for i in range(x.shape[0]):
        if not math.isfinite(x[i]):
            return NON_FINITE
    if (abs(x[_PITCH]) > 1.2 or abs(x[_TOWER]) > 0.5 * p[_L_T] or x[_ROTOR_SPEED] < -1.0
            or x[_ROTOR_SPEED] > 5.0):
        return OUT_OF_RANGE
    return OK


# ------------------------------------------------------------------------------------------ the loop

@numba.njit(cache=True)
def run_steps(k_start, k_stop, n, t0, dt, n_sub, x, act, cc, cs, v, uw, aw, wave_k0, p, ap, strips, data,
              kin):
    """Control steps k = k_start .. k_stop-1 of a run of n intervals (rows k = 0 .. n).

    x: state at t_k_start, updated in place to the state of the last completed step; act: [pitch, torque] applied
    during the previous interval (the measured pitch), updated likewise; cc, cs: controller constants and state
    (cs updated); v: wind at every t_k of the run, m/s; uw, aw: strip water velocity and acceleration, row
    k - wave_k0 for step k, or wave_k0 < 0 for still water (row 0, zeros, for every k); data: (n + 1, channels)
    output rows; kin: work array of the kinematics.

    Returns (status, k): (OK, k_stop) when every step ran; otherwise the step k whose integration failed (row k
    is recorded, x is still the state at t_k) and the reason (BAD_COMMAND, NON_FINITE, OUT_OF_RANGE).
    """
    x, act, cc, cs, v, uw, aw, p, ap, data, kin = (
        borrow(x), borrow(act), borrow(cc), borrow(cs), borrow(v), borrow(uw), borrow(aw), borrow(p),
        borrow(ap), borrow(data), borrow(kin))
    strips = _borrow_strips(strips)
    still = wave_k0 < 0
    for k in range(k_start, k_stop):
        gen_speed, nacelle_velocity = _sensors(x, p, ap, kin)
        pitch, torque = controller_step(cc, cs, gen_speed, act[0], nacelle_velocity)
        i0 = 0 if still else k - wave_k0
        _record(t0 + k * dt, x, p, ap, strips, v[k], pitch, torque, uw[i0], aw[i0], data[k])
        if k == n:
            return OK, k + 1
        if not (math.isfinite(pitch) and math.isfinite(torque)):
            return BAD_COMMAND, k
        i1 = 0 if still else i0 + 1
        xn = _advance(x, p, ap, strips, dt, n_sub, v[k], v[k + 1], pitch, torque, uw[i0], uw[i1], aw[i0],
                      aw[i1])
        code = _check(xn, p)
        if code != OK:
            return code, k
        for i in range(x.shape[0]):
            x[i] = xn[i]
        act[0] = pitch
        act[1] = torque
    return OK, k_stop


def supports(controller) -> bool:
    """Whether the compiled loop can run this controller (the baseline kernels: both shipped kinds)."""
    return hasattr(controller, 'kernel_constants') and hasattr(controller, 'kernel_state')


def simulate(plant: Plant, controller, v, n: int, progress=None, block: int = BLOCK):
    """Run the n control intervals of ``plant`` (at its step 0) under ``controller`` with wind samples v[0..n].

    The plant and the controller objects are left in the state the run ended with, as the step-at-a-time loop
    leaves them. progress: callable(sim_time) called after every block but the last. Returns (data, stopped):
    the rows computed and '' or the reason the run stopped early (the PlantError message, or 'interrupted at
    ...').
    """
    if plant.k != 0:
        raise ValueError('the compiled loop starts at step 0 of a plant')
    from fwt_controller.baseline import Measurement
    m = plant.measure()
    controller.start(Measurement(m['time'], m['gen_speed'], m['pitch'], m['nacelle_velocity']))
    v = np.ascontiguousarray(v, dtype=float)
    if v.shape != (n + 1,):
        raise ValueError(f'expected {n + 1} wind samples, got {v.shape}')
    p, ap, strips = model_arrays(plant.model)
    data = np.empty((n + 1, N_CHANNELS))
    x = plant.x.copy()
    act = np.array([plant.pitch, plant.gen_torque])
    cc, cs = controller.kernel_constants, controller.kernel_state
    kin = np.empty(N_KIN)
    ns = plant.model.n_strips
    still = np.zeros((1, ns))
    k = 0
    try:
        while k <= n:
            stop = min(k + block, n + 1)
            if plant.waves is None:
                uw = aw = still
                wk0 = -1
            else:
                uw, aw = plant.waves.block(k, min(stop, n) - k + 1)
                wk0 = k
            status, k_next = run_steps(k, stop, n, plant.t0, plant.dt, plant.substeps, x, act, cc, cs, v, uw,
                                       aw, wk0, p, ap, strips, data, kin)
            if status != OK:
                return data[:k_next + 1], _replay_failure(plant, x, act, k_next, v, data[k_next])
            k = k_next
            plant.x = x.copy()
            plant.k = min(k, n)
            plant.pitch, plant.gen_torque = float(act[0]), float(act[1])
            if progress is not None and k <= n:     # the caller reports the end itself
                progress(plant.time)
    except KeyboardInterrupt:
        return data[:k], f'interrupted at t = {plant.time:.2f} s'
    return data, ''


def _replay_failure(plant: Plant, x, act, k: int, v, row) -> str:
    """The PlantError message of the failed step k: the same step again through Plant.step."""
    plant.x = x.copy()
    plant.k = k
    plant.pitch, plant.gen_torque = float(act[0]), float(act[1])
    pitch = float(row[CHANNEL_INDEX['blade_pitch']])
    torque = float(row[CHANNEL_INDEX['gen_torque']])
    try:
        plant.step(v[k], v[k + 1], pitch, torque)
    except PlantError as exc:
        return str(exc)
    raise AssertionError(f'the compiled loop stopped at step {k} but Plant.step accepts it: the two paths '
                         f'disagree (fwt_sim.closed_loop._check against fwt_sim.plant.Plant.step)')
