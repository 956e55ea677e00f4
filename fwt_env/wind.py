"""Wind inputs: the rotor-effective (hub) wind speed seen by the reduced-order model.

Every input is a WindInput: ``speed(t)`` gives the wind speed in m/s at times t (s),
vectorised and float64; ``mean`` is the nominal mean (m/s); ``description`` a line of
text for logs.  ``wind_from_config`` builds one from a scenario ``wind:`` block.
"""
from __future__ import annotations

import math
import re
from typing import Any, Mapping

import numpy as np

from fwt_config.schema import MAX_CSV_BYTES, ConfigError, Field, check_value, read_input, validate

from . import gust as _gust
from . import turbsim as _turbsim
from . import turbulence as _turb

V_MAX = 70.0   # m/s, upper end of accepted wind speeds (above any IEC V_ref)


class WindInput:
    """Base class.  speed(t) -> np.ndarray of float64 wind speed (m/s), shape of t (s)."""

    mean: float = 0.0
    description: str = ''

    def speed(self, t) -> np.ndarray:
        raise NotImplementedError

    def __repr__(self) -> str:
        return f'<{type(self).__name__}: {self.description}>'


class ConstantWind(WindInput):
    """Steady wind of v m/s."""

    def __init__(self, v: float):
        self.v = self.mean = float(v)
        self.description = f'constant {self.v:g} m/s'

    def speed(self, t) -> np.ndarray:
        return np.full(np.shape(t), self.v, dtype=float)


class StepWind(WindInput):
    """v0 (m/s) before t_step (s), v1 (m/s) from t_step on.  mean: v1, the level after the step."""

    def __init__(self, v0: float, v1: float, t_step: float):
        self.v0, self.v1, self.t_step = float(v0), float(v1), float(t_step)
        self.mean = self.v1
        self.description = f'step {self.v0:g} -> {self.v1:g} m/s at t = {self.t_step:g} s'

    def speed(self, t) -> np.ndarray:
        return np.where(np.asarray(t, dtype=float) < self.t_step, self.v0, self.v1).astype(float)


class RampWind(WindInput):
    """v0 (m/s) until t_start, linear to v1 (m/s) at t_end, then held (s).  mean: (v0 + v1)/2."""

    def __init__(self, v0: float, v1: float, t_start: float, t_end: float):
        if not t_end > t_start:
            raise ValueError(f'ramp end time {t_end:g} s must be after its start time {t_start:g} s')
        self.v0, self.v1 = float(v0), float(v1)
        self.t_start, self.t_end = float(t_start), float(t_end)
        self.mean = 0.5 * (self.v0 + self.v1)
        self.description = (f'ramp {self.v0:g} -> {self.v1:g} m/s over '
                            f't = {self.t_start:g} .. {self.t_end:g} s')

    def speed(self, t) -> np.ndarray:
        return np.interp(np.asarray(t, dtype=float), [self.t_start, self.t_end], [self.v0, self.v1])


class TabulatedWind(WindInput):
    """Wind speed tabulated at increasing times (s); linear in between, held outside
    (or, if `period` (s) is given, repeated with that period)."""

    def __init__(self, t, v, description: str | None = 'tabulated wind', period: float | None = None,
                 time_shift: float = 0.0):
        self.t = np.asarray(t, dtype=float)
        self.v = np.asarray(v, dtype=float)
        self.period = period
        self.time_shift = float(time_shift)
        if period is None:
            span = self.t[-1] - self.t[0]
            # trapezoid by hand: numpy < 2 (ROS distributions) has no np.trapezoid
            area = 0.5 * np.sum((self.v[1:] + self.v[:-1]) * np.diff(self.t))
            self.mean = float(area / span) if span > 0 else float(self.v[0])
            self._tt, self._vv = self.t, self.v
        else:
            self.mean = float(np.mean(self.v))
            # close the loop so the interpolation wraps continuously from the last sample to the first
            self._tt = np.append(self.t, self.t[0] + period)
            self._vv = np.append(self.v, self.v[0])
        if description is not None:       # None: the subclass composes its own (a property)
            self.description = description

    def speed(self, t) -> np.ndarray:
        tq = np.asarray(t, dtype=float) + self.time_shift
        if self.period is not None:
            tq = self.t[0] + np.mod(tq - self.t[0], self.period)
        return np.interp(tq, self._tt, self._vv)


#: the longest time a wind file may span (s): a year; longer times lose the 1-ms resolution of a double
T_MAX = 3.2e7

_SPLIT = re.compile(r'[,;\s]+')


def _read_csv(path: str):
    lines = read_input(path, 'a CSV file', MAX_CSV_BYTES).splitlines()
    times, speeds = [], []
    seen_row = False
    for n, line in enumerate(lines, start=1):
        text = line.strip()
        if not text or text.startswith('#'):
            continue
        fields = [f for f in _SPLIT.split(text) if f]
        try:
            values = [float(f) for f in fields]
        except ValueError:
            if not seen_row:   # the first non-comment line may be a header
                seen_row = True
                continue
            raise ConfigError(f'{path}: line {n}: {text!r} is not two numbers '
                              f'(time in s, wind speed in m/s)') from None
        seen_row = True
        if len(values) != 2:
            raise ConfigError(f'{path}: line {n}: expected 2 columns (time in s, wind speed in m/s), '
                              f'found {len(values)}')
        tv, vv = values
        if not (math.isfinite(tv) and math.isfinite(vv)):
            raise ConfigError(f'{path}: line {n}: {text!r} contains NaN or infinity')
        if not 0.0 <= vv <= V_MAX:
            raise ConfigError(f'{path}: line {n}: wind speed {vv:g} m/s is out of range; '
                              f'expected a number in [0, {V_MAX:g}] m/s')
        if not -T_MAX <= tv <= T_MAX:
            raise ConfigError(f'{path}: line {n}: time {tv:g} s is out of range; expected a number in '
                              f'[{-T_MAX:g}, {T_MAX:g}] s')
        if times and not tv > times[-1]:
            raise ConfigError(f'{path}: line {n}: time {tv:g} s is not after the previous time '
                              f'{times[-1]:g} s; times must increase strictly')
        times.append(tv)
        speeds.append(vv)
    if len(times) < 2:
        raise ConfigError(f'{path}: {len(times)} data row(s); at least 2 (time in s, wind speed '
                          f'in m/s) are needed')
    return np.array(times), np.array(speeds)


class CsvWind(TabulatedWind):
    """Wind speed from a CSV file: columns time (s), speed (m/s), separated by commas,
    semicolons or blanks; one header line and '#' comments allowed.  Linear interpolation,
    held constant outside the file's time span.  mean: time average over that span."""

    def __init__(self, path: str):
        t, v = _read_csv(path)
        self.path = path
        super().__init__(t, v, f'CSV file {path} ({t.size} rows, {t[0]:g} .. {t[-1]:g} s)')


class TurbulentWind(TabulatedWind):
    """Rotor-effective IEC NTM turbulent wind (see fwt_env.turbulence.generate).

    mean (m/s), turbulence_class 'A+'/'A'/'B'/'C', seed, duration (s), dt (s), hub_height (m),
    rotor_radius (m).  The record is periodic with period ~duration, so speed(t) is defined
    for every t and wraps continuously; its mean is exactly `mean`.
    """

    def __init__(self, mean: float, turbulence_class: str = 'A', seed: int = 0,
                 duration: float = 3600.0, dt: float = 0.05,
                 hub_height: float = _turb.DEFAULT_HUB_HEIGHT,
                 rotor_radius: float = _turb.DEFAULT_ROTOR_RADIUS):
        t, v = _turb.generate(mean, turbulence_class, duration, dt, seed, hub_height, rotor_radius)
        self.turbulence_class, self.seed = turbulence_class, seed
        self.sigma_point = _turb.ntm_sigma(mean, turbulence_class)
        self._spectrum_args = (mean, turbulence_class, hub_height, rotor_radius)
        self._record = (t.size, dt)
        super().__init__(t, v, period=t.size * dt, description=None)
        self.mean = float(mean)

    @property
    def sigma_target(self) -> float:
        """Standard deviation of the rotor-effective wind of the design spectrum, m/s.

        Computed on first use (a quadrature of about 0.2 s, cached per spectrum): only the description needs it,
        and a run should not wait for it."""
        return math.sqrt(_turb.effective_variance(*self._spectrum_args))

    @property
    def description(self) -> str:
        mean, turbulence_class = self._spectrum_args[:2]
        n, dt = self._record
        return (f'turbulent IEC class {turbulence_class}, mean {mean:g} m/s, '
                f'sigma_1 {self.sigma_point:.3g} m/s, rotor-effective sigma '
                f'{self.sigma_target:.3g} m/s, seed {self.seed}, '
                f'{n * dt:g} s at dt {dt:g} s')


class GustWind(WindInput):
    """IEC extreme operating gust on top of a steady mean (m/s), starting at start_time (s)."""

    def __init__(self, mean: float, turbulence_class: str = 'A', turbine_class: str = 'I',
                 start_time: float = 0.0,
                 rotor_diameter: float = _gust.DEFAULT_ROTOR_DIAMETER,
                 hub_height: float = _turb.DEFAULT_HUB_HEIGHT):
        self.mean = float(mean)
        self.start_time = float(start_time)
        self.v_gust = _gust.eog_amplitude(mean, turbulence_class, turbine_class,
                                          rotor_diameter, hub_height)
        self.description = (f'EOG class {turbine_class}{turbulence_class}, mean {mean:g} m/s, '
                            f'V_gust {self.v_gust:.3g} m/s from t = {self.start_time:g} s '
                            f'for {_gust.EOG_PERIOD:g} s')

    def speed(self, t) -> np.ndarray:
        tau = np.asarray(t, dtype=float) - self.start_time
        return self.mean + self.v_gust * _gust.eog_shape(tau)


class TurbSimWind(TabulatedWind):
    """Rotor-averaged longitudinal wind from a TurbSim .bts file.

    radius (m): rotor radius; hub_y, hub_z (m): disc centre (default: y = 0 and the file's
    hub height).  Time convention as in OpenFAST InflowWind: a periodic file (ID 8) repeats;
    for a non-periodic file (ID 7) the turbine at t = 0 sees file time (ny-1) dy / 2 / uhub,
    i.e. the grid starts half its width upstream, and values are held outside the file.
    """

    def __init__(self, path: str, radius: float = _turb.DEFAULT_ROTOR_RADIUS,
                 hub_y: float = 0.0, hub_z: float | None = None):
        data = _turbsim.read_bts(path)
        hz = data.zhub if hub_z is None else float(hub_z)
        try:
            v = _turbsim.rotor_average(data.u, data.y, data.z, hub_y, hz, radius)
        except ValueError as exc:
            raise ConfigError(f'{path}: {exc}') from None
        nt = data.t.size
        if nt < 2:
            raise ConfigError(f'{path}: only {nt} time step; at least 2 are needed')
        if not np.all(np.isfinite(v)) or v.min() < 0.0 or v.max() > V_MAX:
            raise ConfigError(f'{path}: the rotor-averaged wind spans {float(np.nanmin(v)):g} .. '
                              f'{float(np.nanmax(v)):g} m/s; expected values in [0, {V_MAX:g}] m/s')
        half_width = 0.5 * (data.y[-1] - data.y[0])
        shift = 0.0 if data.periodic or data.uhub <= 0 else half_width / data.uhub
        self.data = data
        super().__init__(data.t, v, period=nt * data.dt if data.periodic else None,
                         time_shift=shift,
                         description=(f'TurbSim {path}: {nt} steps of {data.dt:g} s, '
                                      f'{data.y.size} x {data.z.size} grid, uhub {data.uhub:.3g} m/s, '
                                      f'rotor average R = {radius:g} m at z = {hz:g} m'
                                      f'{", periodic" if data.periodic else ""}'))


# --------------------------------------------------------------------------- configuration

WIND_TYPES = ('constant', 'step', 'ramp', 'csv', 'turbulent', 'eog', 'turbsim')

_SPEED = dict(lo=0.0, hi=V_MAX, unit='m/s')
_TIME = dict(lo=0.0, hi=1.0e6, unit='s')
_TYPE = Field('choice', choices=WIND_TYPES)
_TURB_CLASS = Field('choice', choices=tuple(_turb.I_REF), default='A')
_HUB = Field('float', 1.0, 500.0, 'm', 'hub height', default=_turb.DEFAULT_HUB_HEIGHT)
_RADIUS = Field('float', 1.0, 250.0, 'm', 'rotor radius', default=_turb.DEFAULT_ROTOR_RADIUS)

_SPECS = {
    'constant': {'type': _TYPE, 'speed': Field('float', **_SPEED)},
    'step': {'type': _TYPE, 'speed': Field('float', **_SPEED, doc='speed before the step'),
             'step': Field('float', -V_MAX, V_MAX, 'm/s', 'step size'),
             'time': Field('float', **_TIME, doc='step time')},
    'ramp': {'type': _TYPE, 'start_speed': Field('float', **_SPEED),
             'end_speed': Field('float', **_SPEED),
             'start_time': Field('float', **_TIME), 'end_time': Field('float', **_TIME)},
    'csv': {'type': _TYPE, 'file': Field('path')},
    'turbulent': {'type': _TYPE,
                  # the Kaimal length L/V diverges at V -> 0; IEC NTM is meant for V_in..V_out
                  'mean': Field('float', 1.0, V_MAX, 'm/s'),
                  'class': _TURB_CLASS,
                  'seed': Field('int', 0, 2**63 - 1, default=0),
                  'duration': Field('float', 1.0, 1.0e6, 's', default=3600.0),
                  'dt': Field('float', 0.0, 1.0, 's', lo_open=True, default=0.05),
                  'hub_height': _HUB, 'rotor_radius': _RADIUS},
    'eog': {'type': _TYPE, 'mean': Field('float', **_SPEED), 'class': _TURB_CLASS,
            'turbine_class': Field('choice', choices=tuple(_gust.V_REF), default='I'),
            'start_time': Field('float', **_TIME, default=0.0),
            'rotor_diameter': Field('float', 2.0, 500.0, 'm', default=_gust.DEFAULT_ROTOR_DIAMETER),
            'hub_height': _HUB},
    'turbsim': {'type': _TYPE, 'file': Field('path'), 'rotor_radius': _RADIUS,
                'hub_y': Field('float', -1000.0, 1000.0, 'm', default=0.0),
                'hub_z': Field('float', 0.0, 1000.0, 'm', default=None)},
}

_MAX_SAMPLES = 20_000_000   # 160 MB of float64; beyond that a typo in dt is more likely than intent


def wind_from_config(section: Any, source: str, key: str = 'wind', base_dir: str = '.') -> WindInput:
    """Build a WindInput from a scenario ``wind:`` block (see docs/inputs.md for all types).

    Relative file paths resolve against base_dir.  A bad block raises ConfigError naming
    `source`, the dotted key and the accepted range.
    """
    if not isinstance(section, Mapping):
        raise ConfigError(f"{source}: key '{key}': expected a mapping with a 'type' "
                          f"({_TYPE.describe()}), got {type(section).__name__}")
    if 'type' not in section:
        raise ConfigError(f"{source}: key '{key}.type': missing; expected {_TYPE.describe()}")
    kind = check_value(source, f'{key}.type', section['type'], _TYPE)
    c = validate(section, _SPECS[kind], source, prefix=f'{key}.', base_dir=base_dir)

    def fail(sub: str, msg: str):
        raise ConfigError(f"{source}: key '{key}.{sub}': {msg}")

    if kind == 'constant':
        return ConstantWind(c['speed'])
    if kind == 'step':
        v1 = c['speed'] + c['step']
        if not 0.0 <= v1 <= V_MAX:
            fail('step', f"speed + step = {v1:g} m/s is out of range; expected the speed after "
                         f"the step in [0, {V_MAX:g}] m/s")
        return StepWind(c['speed'], v1, c['time'])
    if kind == 'ramp':
        if not c['end_time'] > c['start_time']:
            fail('end_time', f"{c['end_time']:g} s is not after start_time {c['start_time']:g} s; "
                             f"expected a number in ({c['start_time']:g}, 1e+06] s")
        return RampWind(c['start_speed'], c['end_speed'], c['start_time'], c['end_time'])
    if kind == 'csv':
        try:
            return CsvWind(c['file'])
        except ConfigError as exc:
            fail('file', str(exc))
    if kind == 'turbulent':
        n = c['duration'] / c['dt']
        if n > _MAX_SAMPLES:
            fail('dt', f"{c['dt']:g} s gives {n:.3g} samples over {c['duration']:g} s; "
                       f"at most {_MAX_SAMPLES:.0e} are accepted")
        if c['rotor_radius'] >= c['hub_height']:
            fail('rotor_radius', f"{c['rotor_radius']:g} m reaches below the sea surface from a hub "
                                 f"{c['hub_height']:g} m high; expected a radius below the hub height")
        return TurbulentWind(c['mean'], c['class'], c['seed'], c['duration'], c['dt'],
                             c['hub_height'], c['rotor_radius'])
    if kind == 'eog':
        ve1 = _gust.v_e1(c['turbine_class'])
        if c['mean'] > ve1:
            fail('mean', f"{c['mean']:g} m/s is above V_e1 = {ve1:g} m/s of turbine class "
                         f"{c['turbine_class']}; expected a number in [0, {ve1:g}] m/s")
        return GustWind(c['mean'], c['class'], c['turbine_class'], c['start_time'],
                        c['rotor_diameter'], c['hub_height'])
    # turbsim
    try:
        return TurbSimWind(c['file'], c['rotor_radius'], c['hub_y'], c['hub_z'])
    except ConfigError as exc:
        fail('file', str(exc))
    raise AssertionError('unreachable')  # pragma: no cover
