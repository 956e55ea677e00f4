"""Checks of a DISCON parameter file (DISCON.IN) before the library reads it.

ROSCO (2.10.6) accepts a NaN or inf gain and runs with it, runs a file cut short on the defaults of the
entries it no longer finds (from about 80 % of its length on it says nothing), and a performance table
(``PerfFileName``) it cannot open is a Fortran runtime error that ends the whole process (exit code 2,
the message on stdout among ROSCO's banner and warnings) instead of an ``aviFAIL < 0``. So the host
checks first and names the file, the line, the entry and the problem (ConfigError):

* every number of the file is finite (any library: a NaN or inf among the values of an entry);
* a ROSCO file (one with ROSCO's first entry ``LoggingLevel``, or any file given to ROSCO's library)
  is not cut short: its entries may leave some of ROSCO's out (ROSCO's own ``minimal_DISCON.IN``
  does), but a file whose entries are exactly the first ones of ROSCO's full list, in order, and
  stop before its end, is a truncated file;
* the files a ROSCO file names exist: ``PerfFileName`` (read when ``WE_Mode > 0``) and
  ``OL_Filename`` (when ``OL_Mode > 0``), relative to the parameter file's directory as ROSCO
  resolves them.

File format (ROSCO's ReadSetParameters.f90 ``ParseInput``): one entry per line, its values first, then
``!`` and the entry's name; lines that start with ``!`` are comments or section headers.
"""
from __future__ import annotations

import math
import os
import re

from fwt_config.schema import ConfigError

_KEY = re.compile(r'\s*([A-Za-z_][A-Za-z0-9_]*)')


def entries(path: str) -> list[tuple[int, str, str]]:
    """(line number, entry name, value text) of every entry line of a DISCON parameter file."""
    out = []
    with open(path, encoding='utf-8', errors='replace') as fh:
        for i, line in enumerate(fh, 1):
            if '!' not in line:
                continue
            value, comment = line.split('!', 1)
            m = _KEY.match(comment)
            if value.strip() and m:
                out.append((i, m.group(1), value.strip()))
    return out


def _not_finite(token: str) -> bool:
    t = token.strip(',;')
    if t.startswith(("'", '"')):
        return False                        # a quoted string (a file name)
    try:
        return not math.isfinite(float(t.replace('d', 'e').replace('D', 'E')))
    except ValueError:
        return False                        # not a number (True/False, a word): not ours to judge


def check_numbers(path: str, opt: str = '--discon-in') -> None:
    """ConfigError naming the line and entry of the first NaN or inf value (any DISCON-style file: the
    values are the text before ``!``, or the whole line if it has none)."""
    with open(path, encoding='utf-8', errors='replace') as fh:
        for i, line in enumerate(fh, 1):
            if line.lstrip().startswith('!'):
                continue
            value, _, comment = line.partition('!')
            for tok in value.split():
                if _not_finite(tok):
                    m = _KEY.match(comment)
                    what = f' ({m.group(1)})' if m else ''
                    raise ConfigError(f'{opt}: {path} line {i}{what}: value {tok!r} is not a finite number')


def check_rosco(path: str, reference: str | None, opt: str = '--discon-in') -> None:
    """ConfigError if ROSCO's parameter file ``path`` is cut short (against the full list of entries of
    ``reference``, ROSCO's NREL-5MW DISCON.IN of the same version) or names a missing table file."""
    mine = entries(path)
    keys = {k: (i, v) for i, k, v in mine}
    if reference is not None:
        ref = [k for _i, k, _v in entries(reference)]
        present = [k in keys for k in ref]
        if not all(present):
            j = present.index(False)
            if not any(present[j:]):
                if not any(present):
                    raise ConfigError(f"{opt}: {path}: none of ROSCO's {len(ref)} entries (LoggingLevel, ...) "
                                      f'found: empty, or not a ROSCO parameter file')
                last = f'line {mine[-1][0]} ({mine[-1][1]})'
                raise ConfigError(
                    f"{opt}: {path}: cut short? its entries stop at {last}; ROSCO's entries from {ref[j]} on "
                    f'({len(ref) - j} of {len(ref)}) are missing, and ROSCO would run on defaults for them')

    def mode(name):
        try:
            return int(float(keys[name][1].split()[0]))
        except (KeyError, ValueError, IndexError):
            return 0
    for key, mode_key in (('PerfFileName', 'WE_Mode'), ('OL_Filename', 'OL_Mode')):
        if key not in keys or mode(mode_key) <= 0:
            continue
        line, value = keys[key]
        name = value.split()[0].strip('"\'')
        full = name if os.path.isabs(name) else os.path.join(os.path.dirname(os.path.abspath(path)), name)
        if not os.path.isfile(full):
            raise ConfigError(f'{opt}: {path} line {line} ({key}): {full}: no such file ({mode_key} = '
                              f'{mode(mode_key)} needs it; a relative name is relative to the parameter file)')


def is_rosco_file(path: str) -> bool:
    """Whether ``path`` looks like a ROSCO parameter file (it has ROSCO's first entry, LoggingLevel)."""
    return any(k == 'LoggingLevel' for _i, k, _v in entries(path))


def logging_level(path: str) -> int:
    """ROSCO's LoggingLevel of the file (0 if it has none)."""
    for _i, k, v in entries(path):
        if k == 'LoggingLevel':
            try:
                return int(float(v.split()[0]))
            except ValueError:
                return 0
    return 0
