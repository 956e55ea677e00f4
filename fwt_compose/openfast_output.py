"""OpenFAST output files (``.outb`` binary, ``.out`` text) of an fwt run: ``fwt simulate --output X.outb``,
``fwt export BAG X.outb``.

The channels are renamed and converted by the one table config/openfast/channels.yaml: OpenFAST's name and
unit where OpenFAST has the quantity (``PtfmPitch`` in deg, ``GenPwr`` in kW, ``TwrBsMyt`` in kN-m, ...),
fwt's own name and SI unit for the rest; the wave elevation of the run's sea state is written as
``Wave1Elev`` (m) beside them when the run has waves.

* ``.outb``: OpenFAST's compressed binary format (FileID 4, long channel names) written by ``weio``
  (writeBinary, the OpenFAST team's format as in OpenFAST's own writer): every channel packed to int16
  over its min-max range with a float32 scale and offset, so the values come back to within one count,
  (max - min) / 65535 (1.5e-5 of the channel's range), plus the float32 rounding of the offset (2^-24 of
  the channel's magnitude); time as start and increment (float64), so a constant time step is exact.
* ``.out``: OpenFAST's text layout (six header lines, the names, the units in parentheses, then one
  tab-separated row per step), time with 4 decimals (more when the step needs them), every other value
  with 8 significant digits (``%.7E``; OpenFAST's default OutFmt ES10.3E2 has 4).  Written here, not by
  weio's text writer: that formats row by row through pandas (5 s per 12,000 x 40 values, half a minute
  for a 1-h record) and pads the units in a way pCrunch's text reader misreads.

Both are written to a temporary name and renamed (fwt_config/files.py, rule 2).  weio is imported only
when a ``.outb`` is written (it pulls in pandas: a second of start-up ``fwt simulate`` does not pay for
a CSV).
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from fwt_config.schema import ConfigError

#: the file extensions fwt writes in OpenFAST format
SUFFIXES = ('.outb', '.out')

#: (fwt unit, OpenFAST unit) -> factor: OpenFAST value = factor * fwt value (SI -> OpenFAST's units)
UNIT_FACTORS = {
    ('rad', 'deg'): 180.0 / math.pi,
    ('rad/s', 'rpm'): 30.0 / math.pi,
    ('rad/s', 'deg/s'): 180.0 / math.pi,
    ('N', 'kN'): 1e-3,
    ('N m', 'kN-m'): 1e-3,
    ('N m', 'N-m'): 1.0,
    ('W', 'kW'): 1e-3,
}


@dataclass(frozen=True)
class Channel:
    """One column of an OpenFAST file: fwt's channel ``fwt`` (unit ``fwt_unit``) as ``name`` [``unit``],
    value = factor * fwt value (wrapped into [0, wrap) when wrap), ``note`` where the quantities differ."""

    fwt: str
    fwt_unit: str
    name: str
    unit: str
    factor: float = 1.0
    wrap: float | None = None
    note: str = ''

    def convert(self, x: np.ndarray) -> np.ndarray:
        y = self.factor * np.asarray(x, dtype=float)
        return np.mod(y, self.wrap) if self.wrap else y


def _factor(fwt_unit: str, unit: str, where: str) -> float:
    if fwt_unit == unit:
        return 1.0
    try:
        return UNIT_FACTORS[(fwt_unit, unit)]
    except KeyError:
        raise ConfigError(f"{where}: no conversion from fwt's unit {fwt_unit!r} to {unit!r}; expected one of "
                          f"{sorted(set(u for _, u in UNIT_FACTORS))} or the fwt unit itself") from None


def file_unit(unit: str) -> str:
    """A unit as the OpenFAST readers take it: no blanks (they split the unit line on white space)."""
    return unit.replace(' ', '-') or '-'


def channel_map(path: str | None = None) -> dict[str, Channel]:
    """{fwt channel or input name: Channel} of config/openfast/channels.yaml (``channels`` and ``inputs``);
    ConfigError naming the file and key for an entry that does not fit fwt's channels."""
    from fwt_config.schema import config_path, load_mapping
    from fwt_sim.model import CHANNELS_9DOF
    path = path or config_path('openfast', 'channels.yaml')
    raw = load_mapping(path)
    units = {name: unit for name, unit, _ in CHANNELS_9DOF}
    out: dict[str, Channel] = {}
    seen: dict[str, str] = {}
    for block in ('channels', 'inputs'):
        entries = raw.get(block) or {}
        if not isinstance(entries, dict):
            raise ConfigError(f"{path}: key '{block}': expected a mapping of fwt names to OpenFAST channels")
        for key, e in entries.items():
            where = f"{path}: key '{block}.{key}'"
            if not isinstance(e, dict) or not isinstance(e.get('name'), str) or not isinstance(e.get('unit'), str):
                raise ConfigError(f'{where}: expected {{name: OpenFAST channel, unit: its unit}}')
            if block == 'channels':
                if key not in units:
                    raise ConfigError(f"{where}: {key!r} is not an fwt output channel; expected one of "
                                      f"{', '.join(units)}")
                fwt_unit = units[key]
            else:
                fwt_unit = str(e.get('fwt_unit', e['unit']))
            if e['name'] in seen:
                raise ConfigError(f"{where}: OpenFAST channel {e['name']} is already the one of {seen[e['name']]}")
            seen[e['name']] = key
            sign = e.get('sign', 1)
            if sign not in (1, -1):
                raise ConfigError(f'{where}: sign {sign!r}; expected 1 or -1')
            wrap = e.get('wrap')
            if wrap is not None and not (isinstance(wrap, (int, float)) and wrap > 0):
                raise ConfigError(f'{where}: wrap {wrap!r}; expected a positive number (360 for degrees)')
            out[key] = Channel(key, fwt_unit, e['name'], e['unit'], sign * _factor(fwt_unit, e['unit'], where),
                               float(wrap) if wrap else None, str(e.get('note', '')))
    return out


def columns(data: dict, units: dict, wave_elevation=None, cmap: dict | None = None) -> list[tuple[Channel, np.ndarray]]:
    """The columns of the OpenFAST file of a run: [(Channel, values in its unit)], ``Time`` first, then fwt's
    channels in their order (renamed where the table has them), then ``Wave1Elev`` if ``wave_elevation``.

    data: {fwt channel: array over the steps} with 'time' (s), in fwt's order; units: {fwt channel: unit}.
    """
    cmap = cmap if cmap is not None else channel_map()
    if 'time' not in data:
        raise ConfigError("no 'time' channel: an OpenFAST file needs the time first")
    cols = []
    for name in ['time'] + [n for n in data if n != 'time']:
        ch = cmap.get(name)
        if ch is None or ch.fwt_unit != units.get(name, ch.fwt_unit):
            ch = Channel(name, units.get(name, ''), name, file_unit(units.get(name, '')))
        cols.append((ch, ch.convert(data[name])))
    if wave_elevation is not None:
        ch = cmap['wave_elevation']
        cols.append((ch, ch.convert(wave_elevation)))
    return cols


def _description(text: str) -> str:
    """ASCII on one line (both formats store the description as single bytes)."""
    return ' '.join(str(text).encode('ascii', 'replace').decode('ascii').split())


def write_openfast(path: str, cols: list[tuple[Channel, np.ndarray]], description: str = '') -> str:
    """Write ``cols`` (see :func:`columns`) to ``path`` (.outb or .out); atomic (temp file + rename)."""
    from fwt_config.files import atomic_output
    path = os.path.abspath(path)
    ext = os.path.splitext(path)[1].lower()
    if ext not in SUFFIXES:
        raise ConfigError(f"{path}: expected a file ending in {' or '.join(SUFFIXES)}")
    data = np.column_stack([v for _, v in cols])
    if data.shape[0] < 2:
        raise ConfigError(f'{path}: {data.shape[0]} time step(s); an OpenFAST file needs at least 2')
    if not np.all(np.isfinite(data)):
        bad = [c.name for (c, _), ok in zip(cols, np.all(np.isfinite(data), axis=0)) if not ok]
        raise ConfigError(f'{path}: channel(s) {", ".join(bad)} hold non-finite values; OpenFAST files hold '
                          f'finite numbers only')
    names = [c.name for c, _ in cols]
    units = [c.unit for c, _ in cols]
    desc = _description(description)
    with atomic_output(path) as tmp:
        if ext == '.outb':
            from weio.fast_output_file import writeBinary       # here: weio imports pandas
            # FileID 4 (FileFmtID_ChanLen_In): names longer than OpenFAST's 10 characters stay whole
            writeBinary(tmp, data, names, ['(' + u + ')' for u in units], fileID=4, descStr=desc)
        else:
            _write_text(tmp, data, names, units, desc)
    return path


def _write_text(path: str, data: np.ndarray, names, units, description: str) -> None:
    """OpenFAST's .out layout: 6 header lines (the description on the fifth, as OpenFAST writes it and
    openfast_io's reader expects), names, (units), rows; tab-delimited."""
    import datetime
    t = data[:, 0]
    # OpenFAST prints time with 4 decimals; more when the time step needs them (1e-9 s: far below any step)
    decimals = next((d for d in range(4, 10) if np.all(np.abs(np.round(t, d) - t) <= 1e-9)), 10)
    now = datetime.datetime.now()
    header = ['', f'Predictions were generated on {now:%d-%b-%Y} at {now:%H:%M:%S} using fwt (floating wind turbine '
              f'simulator) in the OpenFAST output format',
              ' channels: OpenFAST names and units where OpenFAST has the quantity, else fwt names in SI units '
              '(config/openfast/channels.yaml)', '',
              f'Description from the fwt run: {description}', '']
    fmt = [f'%.{decimals}f'] + ['%.7E'] * (data.shape[1] - 1)
    with open(path, 'w', encoding='ascii', newline='\n') as fh:
        fh.write('\n'.join(header) + '\n')
        fh.write('\t'.join(names) + '\n')
        fh.write('\t'.join(f'({u})' for u in units) + '\n')
        np.savetxt(fh, data, fmt=fmt, delimiter='\t')


def run_wave_elevation(scn, time) -> np.ndarray | None:
    """The free-surface elevation (m) of the scenario's sea state at x = 0 at ``time`` (s), as the environment
    node publishes it on /fwt/wave_elevation; None for a run without waves."""
    from .scenario import build_waves
    waves = build_waves(scn)
    if waves is None or type(waves).__name__ == 'NoWaves':
        return None
    return np.asarray(waves.elevation(np.asarray(time, dtype=float)), dtype=float)


def write_result_openfast(result, path: str) -> str:
    """Write a :class:`fwt_compose.simulate.Result` (with its scenario) as an OpenFAST .outb or .out file."""
    names = result.names
    data = {n: result.data[:, i] for i, n in enumerate(names)}
    units = {n: u for n, u, _ in result.channels}
    scn = result.scenario
    eta = run_wave_elevation(scn, data['time']) if scn is not None else None
    desc = ''
    if scn is not None:
        desc = (f"fwt simulate {scn.name}: platform {scn.data['platform']}, {scn.data['variant']['model']} model, "
                f"dt {scn.dt:g} s")
    return write_openfast(path, columns(data, units, eta), desc)
