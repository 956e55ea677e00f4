"""In-process time simulation of a scenario (``fwt simulate``).

Fixed-step RK4 for the plant, the controller called at its own sample time with a
zero-order hold on its output: the run is deterministic and repeats bit for bit.
The loop is the one of :mod:`fwt_sim.plant`; the ROS 2 node graph runs the same
steps over topics.
"""
from __future__ import annotations

import math
import os
import sys
import time as _time
from dataclasses import dataclass

import numpy as np

from fwt_config.schema import ConfigError
from fwt_sim.model import CHANNELS
from fwt_sim.plant import Plant, PlantError

from .scenario import Scenario, build_controller, build_model_for, build_waves, build_wind
from .wave_kinematics import strip_kinematics


@dataclass
class Result:
    """Time series of every channel: data[k, i] is channel channels[i] (the model's, Model.channels) at step k."""

    data: np.ndarray
    scenario: Scenario | None = None
    wall_time: float = 0.0
    stopped_early: str = ''
    channels: tuple = CHANNELS

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            i = self.names.index(name)
        except ValueError:
            raise KeyError(f'no channel {name!r} in this result; channels: {", ".join(self.names)}') from None
        return self.data[:, i]

    @property
    def names(self):
        return [c[0] for c in self.channels]


def initial_state(model, controller, wind0: float, mode: str, where: str = 'initial_wind'):
    """(x0, pitch0, torque0): steady state at wind0, or at rest with the rotor at rated speed.

    where: the file and key that set wind0, for the ConfigError when no steady state exists there.
    """
    if mode == 'steady':
        from fwt_config import diskcache
        name = diskcache.key('steady-state', ('fwt_sim', 'fwt_controller', 'fwt_compose'),
                             *_model_key(model), type(controller).__qualname__, controller.params,
                             getattr(controller, '_c', None), float(wind0))
        hit = diskcache.load(name)
        if hit is not None:       # the steady state of these numbers, solved before (fwt_config/diskcache.py)
            return hit['state'], float(hit['pitch_torque'][0]), float(hit['pitch_torque'][1])
        from fwt_sim.oppoint import NoEquilibriumError, operating_point  # here: scipy.optimize takes a quarter second
        try:
            op = operating_point(model, controller, wind0)
        except NoEquilibriumError as exc:  # the platform has none at any wind: name the physical cause
            raise ConfigError(f'{exc} (no steady initial state for {where}; initial: rest does not help, '
                              'the platform has no equilibrium to settle to)') from None
        except (ValueError, RuntimeError) as exc:  # out of range, or SteadyStateError
            raise ConfigError(f'{where}: no steady initial state at {wind0:g} m/s ({exc}); give a wind '
                              f"in the turbine's operating range (0.5 to about 30 m/s) for the first sample, "
                              f'or initial: rest') from None
        diskcache.store(name, {'state': np.array(op.state), 'pitch_torque': np.array([op.blade_pitch, op.gen_torque])})
        return np.array(op.state), op.blade_pitch, op.gen_torque
    x0 = np.zeros(model.n_state)
    x0[model.n_dof + model.dof('rotor_azimuth')] = controller.params.rated_gen_speed / model.gearbox_ratio
    return x0, 0.0, 0.0


def _model_key(model) -> tuple:
    """Every number of a built model the steady state depends on (the key of its cached value)."""
    t = model.turbine.table
    return (model.model, tuple(model.locked), model.variant, model.p, model.ap, tuple(model.strips), t.tsr, t.pitch,
            t.cp, t.ct, model.system_mass, model.system_cm_z, model.tower_damping, model.tower_fixed_base_omega,
            model.tower_damping_ss, model.tower_fixed_base_omega_ss, model.water_rho_g)


def initial_wind(scn: Scenario, wind) -> float:
    """The wind speed (m/s) of the initial state: the scenario's initial_wind, or the wind at t = 0."""
    return scn.data['initial_wind'] or float(wind.speed(np.array([0.0]))[0])


#: make_plant's default: build the wave vectors of the plant's sea
_BUILD = object()


def make_plant(scn: Scenario, model=None, controller=None, wind=None, sea=None, initial=None, waves=_BUILD):
    """Model, controller, wind and a Plant at t = 0 for a scenario; the controller is reset.

    The plant carries the scenario's sea state (``waves:``), if any. initial: (x0, pitch0, torque0) of
    :func:`initial_state` if already known (a sweep solves the steady state once per platform, not per run).
    waves: the plant's wave vectors (fwt_compose.wave_kinematics.strip_kinematics of this sea, model and
    controller.dt, or None for still water) if already built: a batch builds them once for its records.
    """
    model = model or build_model_for(scn)
    controller = controller or build_controller(scn)
    wind = wind or build_wind(scn)
    v0 = initial_wind(scn, wind)
    if initial is None:
        where = f"{scn.source}: key '{'initial_wind' if scn.data['initial_wind'] else 'wind'}'"
        initial = initial_state(model, controller, v0, scn.data['initial'], where)
    x0, p0, t0 = initial
    from fwt_sim.stepsize import check_step
    check_step(model, x0, v0, p0, t0, scn.dt / scn.data['substeps'],
               f"{scn.source}: keys 'controller.dt', 'substeps'", disk_parts=(*_model_key(model), model.still_water))
    controller.reset(gen_speed=x0[model.n_dof + model.dof('rotor_azimuth')] * model.gearbox_ratio, pitch=p0,
                     gen_torque=t0)
    if waves is _BUILD:
        waves = strip_kinematics(sea if sea is not None else build_waves(scn), model, 0.0, scn.dt)
    plant = Plant(model, scn.dt, scn.data['substeps'], x0, p0, t0, waves=waves)
    return model, controller, wind, plant


def warm_up(scn: Scenario, model) -> None:
    """Compile (or load from numba's cache) every kernel one control step of ``scn``'s plant calls: measure with
    the nacelle acceleration, record, step, and the wave vectors of a sea state.

    The plant node calls it before it publishes anything: a first run after an install or a source change
    compiles for several seconds, and a node that falls silent that long mid-handshake looks dead to the others
    (their plant time-out is 3 s). A throw-away plant at rated rotor speed in still water (and one chunk of the
    scenario's sea, if it has one): nothing of the real run is touched.
    """
    x0 = np.zeros(model.n_state)
    x0[model.n_dof + model.dof('rotor_azimuth')] = 1.0           # rad/s: the aerodynamics need a turning rotor
    sea = build_waves(scn)
    plant = Plant(model, scn.dt, scn.data['substeps'], x0, 0.0, 0.0, waves=strip_kinematics(sea, model, 0.0, scn.dt))
    plant.wind = 11.0
    try:
        plant.measure(acceleration=True)
        plant.record(11.0, 0.0, 0.0)
        plant.step(11.0, 11.0, 0.0, 0.0)
    except PlantError:
        pass                                                      # compiled all the same


class Progress:
    """Prints simulated time and real-time factor to stderr about every ``every`` seconds of wall time."""

    def __init__(self, total: float, label: str = '', every: float = 1.0, stream=None):
        self.total, self.label, self.every = total, label, every
        self.stream = stream or sys.stderr
        self.t_start = _time.perf_counter()
        self.t_last = self.t_start

    def update(self, sim_time: float, force: bool = False) -> None:
        now = _time.perf_counter()
        if not force and now - self.t_last < self.every:
            return
        self.t_last = now
        wall = now - self.t_start
        rtf = sim_time / wall if wall > 0 else math.inf
        pct = 100.0 * sim_time / self.total if self.total else 100.0
        self.stream.write(f'\r{self.label}t = {sim_time:8.1f} / {self.total:.0f} s ({pct:5.1f} %), '
                          f'{rtf:7.0f}x real time')
        if force:
            self.stream.write('\n')
        self.stream.flush()


def run(scn: Scenario, progress: bool = False, model=None, controller=None, wind=None,
        engine: str = 'compiled', v=None, initial=None) -> Result:
    """Simulate a scenario in one process and return every channel at every control step.

    engine: 'compiled' (the whole closed loop in compiled code, fwt_compose.closed_loop; the default whenever
    the controller is a baseline one) or 'stepwise' (Plant and the controller object one step at a time, in
    Python, as the node graph runs them). Both give the same numbers bit for bit.
    v: the wind samples on the control grid t_k = k dt, k = 0 .. n, if already computed (a sweep computes
    them once per seed); otherwise wind.speed(t_k). initial: see :func:`make_plant`.
    """
    if engine not in ('compiled', 'stepwise'):
        raise ValueError(f"engine must be 'compiled' or 'stepwise', got {engine!r}")
    model, controller, wind, plant = make_plant(scn, model, controller, wind, initial=initial)
    n = int(round(scn.duration / scn.dt))
    if v is None:
        v = wind_samples(wind, plant.t0, scn.dt, n)
    prog = Progress(scn.duration, f'{scn.name}: ') if progress else None
    t_wall = _time.perf_counter()
    from . import closed_loop
    if engine == 'compiled' and closed_loop.supports(controller):
        data, stopped = closed_loop.simulate(plant, controller, v, n,
                                             progress=prog.update if prog is not None else None)
    else:
        data, stopped = _run_stepwise(plant, controller, v, n, prog)
    if prog is not None:
        prog.update(plant.time, force=True)
    return Result(data=data, scenario=scn, wall_time=_time.perf_counter() - t_wall,
                  stopped_early=stopped, channels=model.channels)


def wind_samples(wind, t0: float, dt: float, n: int) -> np.ndarray:
    """Wind speed (m/s) at t_k = t0 + k dt, k = 0 .. n: ONE vectorised call, as the environment node makes."""
    times = t0 + np.arange(n + 1) * dt
    return np.asarray(wind.speed(times), dtype=float)


def _run_stepwise(plant, controller, v, n: int, prog):
    """The step-at-a-time loop (the sequence of fwt_sim.plant): (data, stopped)."""
    from fwt_controller.baseline import Measurement
    data = np.empty((n + 1, len(plant.model.channels)))
    stopped = ''
    k = 0
    try:
        for k in range(n + 1):
            m = plant.measure()
            cmd = controller.step(Measurement(m['time'], m['gen_speed'], m['pitch'],
                                              m['nacelle_velocity']))
            data[k] = plant.record(v[k], cmd.pitch, cmd.gen_torque)
            if k == n:
                break
            plant.step(v[k], v[k + 1], cmd.pitch, cmd.gen_torque)
            if prog is not None and k % 200 == 0:
                prog.update(plant.time)
    except KeyboardInterrupt:
        stopped = f'interrupted at t = {plant.time:.2f} s'
        data = data[:k]
    except RuntimeError as exc:  # PlantError and friends: keep what was computed
        stopped = str(exc)
        data = data[:k + 1]
    return data, stopped


def write_result(result: Result, path: str) -> str:
    """Write all channels to ``path``: CSV (header ``name[unit]``) or .npz; atomic (temp file + rename).

    CSV values are the shortest decimals that read back as the same float64 (Python's repr digits; see
    :func:`csv_rows`): the file round-trips bit for bit.
    """
    from fwt_config.files import atomic_output
    path = os.path.abspath(path)
    with atomic_output(path) as tmp:      # tmp ends in the same extension: np.savez adds none
        if path.endswith('.npz'):
            np.savez(tmp, **{name: result.data[:, i] for i, (name, _, _) in enumerate(result.channels)})
        else:
            header = ','.join(f'{name}[{unit}]' for name, unit, _ in result.channels)
            with open(tmp, 'wb') as fh:
                fh.write(header.encode() + b'\n')
                fh.write(csv_rows(result.data))
    return path


def csv_rows(data: np.ndarray) -> bytes:
    """The rows of a 2-D float array as CSV lines (each ending in a newline), every value the shortest decimal
    that reads back as the same float64 ('nan', 'inf', '-inf' for the non-finite ones).

    orjson writes the digits (Ryu-type shortest round trip, in compiled code: 20 ms for the 288 000 values of
    a 600 s run, where np.savetxt's '%.17g' took 0.15 s of the start-up); it spells exponents 1e-5, not 1e-05,
    and non-finite values as null: those rows are written with repr.
    """
    import orjson                          # here: only a CSV result needs it
    data = np.ascontiguousarray(data, dtype=np.float64)
    if data.ndim != 2:
        raise ValueError(f'expected a 2-D array of rows, got shape {data.shape}')
    if data.shape[0] == 0 or data.shape[1] == 0:
        return b'\n' * data.shape[0]
    # the values as ONE flat list, then every m-th comma made the end of a row: the digits of the rows' own lists
    # (orjson spells a float alike wherever it stands; a number has no comma), without a bytes.replace of
    # '],[' over the text (5 MB for a 600 s run: as long as orjson's dumps, 13 ms)
    m = data.shape[1]
    text = bytearray(orjson.dumps(data.reshape(-1), option=orjson.OPT_SERIALIZE_NUMPY))
    chars = np.frombuffer(text, dtype=np.uint8)
    chars[np.flatnonzero(chars == ord(','))[m - 1::m]] = ord('\n')
    text[-1] = ord('\n')                  # the closing bracket: the end of the last row
    body = bytes(memoryview(text)[1:])
    del chars                              # (a view of text)
    bad = np.flatnonzero(~np.isfinite(data).all(axis=1))
    if bad.size:
        lines = body[:-1].split(b'\n')
        for i in bad.tolist():
            lines[i] = ','.join(map(repr, data[i].tolist())).encode()
        body = b'\n'.join(lines) + b'\n'
    return body


def read_result(path: str) -> dict:
    """Read a result file back as {channel name: array}."""
    if path.endswith('.npz'):
        with np.load(path) as z:
            return {k: z[k] for k in z.files}
    with open(path, encoding='utf-8') as fh:
        header = fh.readline().strip().split(',')
    data = np.loadtxt(path, delimiter=',', skiprows=1, ndmin=2)
    return {h.split('[')[0]: data[:, i] for i, h in enumerate(header)}


def summary(result: Result) -> list[tuple[str, str, float, float, float, float]]:
    """Rows (label, unit, mean, std, min, max) of the main channels, degrees and rpm at the edge."""
    conv = {
        'wind': ('wind speed', 'm/s', 1.0),
        'rotor_speed': ('rotor speed', 'rpm', 30 / math.pi),
        'gen_speed': ('generator speed', 'rpm', 30 / math.pi),
        'blade_pitch': ('blade pitch', 'deg', 180 / math.pi),
        'gen_power': ('electrical power', 'MW', 1e-6),
        'thrust': ('thrust', 'kN', 1e-3),
        'surge': ('platform surge', 'm', 1.0),
        'pitch': ('platform pitch', 'deg', 180 / math.pi),
        'tower_top': ('tower-top displacement', 'm', 1.0),
        'tower_base_moment': ('tower-base moment', 'MN m', 1e-6),
    }
    rows = []
    for key, (label, unit, f) in conv.items():
        x = result[key] * f
        rows.append((label, unit, float(np.mean(x)), float(np.std(x)), float(np.min(x)),
                     float(np.max(x))))
    return rows
