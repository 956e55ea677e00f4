"""The sweep's CSV file: its columns, the row format, reading (and repairing) it, appending to it.

The file's first line records the settings that change the numbers (resuming with other settings is
refused), the second the column names; then one line per finished run, each written by one ``os.write``
(an O_APPEND write of a few hundred bytes: a killed sweep leaves whole lines, and a torn last line, if
ever, is cut off on resume).  An exclusive lock (flock) keeps two sweeps from writing the same file.
Floats are written as ``repr``, which round-trips.  Format: docs/results.md §2.
"""
from __future__ import annotations

import csv
import io
import json
import os

from fwt_config.schema import ConfigError

#: The platform-motion and pitch-duty columns (fwt_compose.motion_metrics.MOTION, definitions there and in
#: docs/results.md): platform_pitch_std rad, platform_pitch_max rad, limit_cycle_growth -, limit_cycle_amplitude
#: rad, platform_pitch_kurtosis -, limit_cycle 0/1, pitch_travel_per_hour rad/h, pitch_rate_limit_fraction -,
#: fine_pitch_fraction -.
MOTION_COLUMNS = ('platform_pitch_std', 'platform_pitch_max', 'limit_cycle_growth', 'limit_cycle_amplitude',
                  'platform_pitch_kurtosis', 'limit_cycle', 'pitch_travel_per_hour', 'pitch_rate_limit_fraction',
                  'fine_pitch_fraction')
#: CSV columns, in file order.  Units: kp s, Ti s, duration s, J -, sigma_rotor_speed rad/s,
#: sigma_tower_top m, sigma_tower_base_moment N m, overshoot -, mean_power W, max_rotor_speed rad/s;
#: then MOTION_COLUMNS.
COLUMNS = ('spar', 'kp', 'Ti', 'seed', 'J', 'sigma_rotor_speed', 'sigma_tower_top',
           'sigma_tower_base_moment', 'overshoot', 'mean_power', 'max_rotor_speed') + MOTION_COLUMNS + ('status',)
KEY = ('spar', 'kp', 'Ti', 'seed')
_FLOAT_COLS = ('kp', 'Ti', 'J', 'sigma_rotor_speed', 'sigma_tower_top', 'sigma_tower_base_moment',
               'overshoot', 'mean_power', 'max_rotor_speed') + tuple(c for c in MOTION_COLUMNS if c != 'limit_cycle')
_MAGIC = '# fwt optimize sweep; settings: '


def task_key(d: dict) -> tuple:
    """The identity of a run or row: (spar, repr(kp), repr(Ti), seed); a resumed sweep skips the keys it has."""
    return (d['spar'], repr(float(d['kp'])), repr(float(d['Ti'])), int(d['seed']))


def _format_row(row: dict) -> str:
    buf = io.StringIO()
    vals = []
    for c in COLUMNS:
        v = row[c]
        vals.append(repr(float(v)) if c in _FLOAT_COLS else str(v))
    csv.writer(buf, lineterminator='\n').writerow(vals)
    return buf.getvalue()


def _parse_row(fields: list) -> dict:
    if len(fields) != len(COLUMNS):
        raise ValueError('wrong number of fields')
    row = dict(zip(COLUMNS, fields))
    for c in _FLOAT_COLS:
        row[c] = float(row[c])
    row['seed'] = int(row['seed'])
    row['limit_cycle'] = int(row['limit_cycle'])
    if row['limit_cycle'] not in (0, 1):
        raise ValueError('limit_cycle is 0 or 1')
    return row


def read_sweep_file(path: str, repair: bool = False):
    """(settings, rows) of a sweep file; with repair, a torn last line is cut off the file."""
    with open(path, 'rb') as fh:
        data = fh.read()
    if data and not data.startswith(_MAGIC.encode()):
        raise ConfigError(f'{path}: not an fwt optimize sweep file (first line should start with '
                          f'{_MAGIC.strip()!r}); give another --out')
    if data and not data.endswith(b'\n'):
        cut = data.rfind(b'\n') + 1
        if repair:
            with open(path, 'r+b') as fh:
                fh.truncate(cut)
        data = data[:cut]
    text = data.decode('utf-8', errors='replace')
    lines = text.splitlines()
    if len(lines) < 2:                    # nothing but a (torn) header: start the file afresh
        if repair:
            with open(path, 'r+b') as fh:
                fh.truncate(0)
        return None, []
    if not lines[0].startswith(_MAGIC):
        raise ConfigError(f'{path}: not an fwt optimize sweep file (first line should start with '
                          f'{_MAGIC.strip()!r}); give another --out')
    try:
        settings = json.loads(lines[0][len(_MAGIC):])
    except (json.JSONDecodeError, RecursionError):        # RecursionError: nested thousands of levels deep
        raise ConfigError(f'{path}: line 1: the settings record is not valid JSON') from None
    if lines[1] != ','.join(COLUMNS):
        raise ConfigError(f'{path}: line 2: its columns are not those of this fwt (an older sweep file, without '
                          f'the platform-motion columns {MOTION_COLUMNS[0]} ... {MOTION_COLUMNS[-1]}?); give '
                          f'another --out or remove the file (its runs are then recomputed)')
    rows, seen = [], set()
    for fields in csv.reader(lines[2:]):
        try:
            row = _parse_row(fields)
        except (ValueError, KeyError):
            continue                      # a damaged line: recomputed on resume
        k = task_key(row)
        if k in seen:
            continue
        seen.add(k)
        rows.append(row)
    return settings, rows


def read_rows(path: str) -> list[dict]:
    """Every row of a sweep file (floats exactly as computed), duplicates dropped."""
    if not os.path.exists(path):
        raise ConfigError(f'{path}: sweep file not found; run `fwt optimize` first or give --gains')
    return read_sweep_file(path)[1]


class SweepWriter:
    """Appends whole lines to the sweep file under an exclusive lock."""

    def __init__(self, path: str):
        from fwt_config.files import open_locked_append
        self.path = path
        self.fd = open_locked_append(path, os.O_WRONLY, 'another fwt optimize is writing this file; wait for it '
                                     'or give another --out')

    def _write(self, data: bytes) -> None:
        from fwt_config.files import append_all     # full disk, ulimit -f: a torn last line is cut on resume
        append_all(self.fd, data, self.path, 'the runs already in the sweep file are kept; the same command '
                   'resumes the sweep')

    def header(self, settings: dict) -> None:
        """Write the settings and column lines if the file is empty."""
        if os.fstat(self.fd).st_size == 0:
            header = _MAGIC + json.dumps(settings, sort_keys=True) + '\n' + ','.join(COLUMNS) + '\n'
            self._write(header.encode())

    def append(self, row: dict) -> None:
        self._write(_format_row(row).encode())

    def close(self) -> None:
        os.close(self.fd)
