"""An OpenFAST deck (.fst with its ElastoDyn, HydroDyn and MAP++ files) as an fwt platform (issue 21.3).

:func:`import_deck` reads the few entries fwt has a key for (docs/openfast.md, "Inputs") and returns the platform
YAML text together with a list of what it took (file, entry -> fwt key) and what it could not use.  Only the
entries named below are read, with a small reader of OpenFAST's "value  Name  - description" lines and its tables:
openfast_io's ``InputReader_OpenFAST`` reads a whole deck (AeroDyn, ServoDyn, BeamDyn, blade and tower files, which
fwt does not need and a stripped deck lacks) and raises on the first file it cannot open, without the name of the
entry.  Errors are :class:`ConfigError` lines naming the file and the entry.

Added mass (infinite frequency, about MSL) with PotMod = 1: the WAMIT ``<PotFile>.1`` when the deck has it; else
the panel method of fwt_sim/potential_flow.py (Capytaine) on the hull of the HydroDyn members; else (Capytaine not
importable) strip theory.  With PotMod = 0 strip theory, as HydroDyn.  ``added_mass`` of :func:`import_deck` chooses; the report says which source each value came from.

Units: SI throughout (OpenFAST's own units for these entries are SI; its degrees are not read here).
"""
from __future__ import annotations

import math
import os
import re

import numpy as np

from fwt_config.schema import ConfigError

#: water density of the 5-MW decks (HydroDyn/SeaState WtrDens), kg/m^3, when the deck does not give one
DEFAULT_RHO = 1025.0

_SUPPORTED = {'CompMooring': {0: 'none', 1: 'MAP++'}, 'CompHydro': {1: 'HydroDyn'}, 'PotMod': {0: 'none', 1: 'WAMIT'}}


class DeckFile:
    """One OpenFAST input file: its lines and the "value Name" entries (first occurrence of each name)."""

    def __init__(self, path: str, named_by: str = ''):
        self.path = path
        if not os.path.isfile(path):
            raise ConfigError(f'{named_by or path}: file {path} not found' if named_by else f'{path}: file not found')
        with open(path, encoding='utf-8', errors='replace') as f:
            self.lines = f.read().splitlines()
        self.entries = {}
        for i, line in enumerate(self.lines):
            tok = line.split()
            if len(tok) >= 2 and re.fullmatch(r'[A-Za-z][A-Za-z0-9_()]*', tok[1]) and not line.startswith('-'):
                self.entries.setdefault(tok[1], (tok[0], i))

    def where(self, key: str) -> str:
        return f"{self.path}: entry '{key}'"

    def raw(self, key: str) -> str:
        if key not in self.entries:
            raise ConfigError(f'{self.where(key)}: missing')
        return self.entries[key][0]

    def string(self, key: str) -> str:
        return self.raw(key).strip('"\'')

    def number(self, key: str, lo: float = -math.inf, hi: float = math.inf) -> float:
        return self._num(self.raw(key), key, lo, hi)

    def _num(self, text: str, key: str, lo=-math.inf, hi=math.inf) -> float:
        try:
            v = float(text)
        except ValueError:
            raise ConfigError(f'{self.where(key)}: {text!r} is not a number') from None
        if not math.isfinite(v) or not lo <= v <= hi:
            raise ConfigError(f'{self.where(key)}: {v:g} outside the accepted range [{lo:g}, {hi:g}]')
        return v

    def integer(self, key: str, lo: int = 0, hi: int = 10000) -> int:
        v = self.number(key, lo, hi)
        if v != int(v):
            raise ConfigError(f'{self.where(key)}: {v:g} is not an integer')
        return int(v)

    def block(self, key: str, rows: int, cols: int, name_col: int) -> np.ndarray:
        """A rows x cols numeric block whose first row carries the entry name after column name_col - 1
        (HydroDyn's AddF0 vector and AddCLin/AddBLin matrices)."""
        for i, line in enumerate(self.lines):
            tok = line.split()
            if len(tok) > name_col and tok[name_col] == key:
                break
        else:
            raise ConfigError(f'{self.where(key)}: missing')
        out = np.zeros((rows, cols))
        for r in range(rows):
            tok = self.lines[i + r].split() if i + r < len(self.lines) else []
            if len(tok) < cols:
                raise ConfigError(f'{self.where(key)}: row {r + 1} has {len(tok)} values; expected {cols}')
            for c in range(cols):
                out[r, c] = self._num(tok[c], f'{key}({r + 1},{c + 1})')
        return out

    def table(self, count_key: str, header_lines: int = 2, lo: int = 0) -> list[list[str]]:
        """The rows of the table that follows the entry count_key (a count, then header_lines lines)."""
        n = self.integer(count_key, lo)
        i = self.entries[count_key][1] + 1 + header_lines
        rows = [self.lines[j].split() for j in range(i, min(i + n, len(self.lines)))]
        if len(rows) < n or any(not r for r in rows):
            raise ConfigError(f'{self.where(count_key)}: {n} rows announced, the table has fewer')
        return rows

    def header_table(self, title: str) -> dict:
        """The one-row table under a section title line containing title: {column name: value text}."""
        for i, line in enumerate(self.lines):
            if line.startswith('-') and title in line:
                names, values = self.lines[i + 1].split(), self.lines[i + 3].split()
                if len(values) < len(names):
                    raise ConfigError(f"{self.path}: section '{title}': {len(values)} values for {len(names)} "
                                      'columns')
                return dict(zip(names, values))
        raise ConfigError(f"{self.path}: section '{title}': missing")


def read_wamit_added_mass(path: str, rho: float, ulen: float) -> np.ndarray:
    """The infinite-frequency added-mass matrix (6 x 6, SI) of a WAMIT .1 file.

    Rows ``PER I J Abar [Bbar]``; PER = 0 is WAMIT's zero period (infinite frequency), PER = -1 its infinite
    period (zero frequency, not used).  Dimensional A_ij = Abar_ij rho L^k with k = 3 for i, j <= 3, 5 for i, j
    >= 4 and 4 for the mixed terms (WAMIT User Manual §4.2; L = HydroDyn's WAMITULEN).
    """
    A = np.zeros((6, 6))
    found = False
    with open(path, encoding='utf-8', errors='replace') as f:
        for n, line in enumerate(f, 1):
            tok = line.split()
            if not tok:
                continue
            try:
                per, i, j, abar = float(tok[0]), int(tok[1]), int(tok[2]), float(tok[3])
            except (ValueError, IndexError):
                raise ConfigError(f'{path}: line {n}: expected PER I J Abar Bbar (numbers)') from None
            if per != 0.0 or not (1 <= i <= 6 and 1 <= j <= 6):
                continue
            k = 3 if i <= 3 and j <= 3 else 5 if i >= 4 and j >= 4 else 4
            A[i - 1, j - 1] = abar * rho * ulen ** k
            found = True
    if not found:
        raise ConfigError(f'{path}: no infinite-frequency rows (PER = 0) for modes 1-6')
    return A


def _resolve(base_file: str, name: str) -> str:
    return os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(base_file)), name))


def _switch(f: DeckFile, key: str) -> int:
    v = f.integer(key, 0, 100)
    ok = _SUPPORTED[key]
    if v not in ok:
        raise ConfigError(f"{f.where(key)}: {v} is not supported by fwt import-openfast (accepted: "
                          + ', '.join(f'{k} ({n})' for k, n in ok.items()) + ')')
    return v


def _fmt(v: float) -> str:
    return f'{v:.10g}' if v == 0 or 1e-3 <= abs(v) < 1e7 else f'{v:.6e}'.replace('e+0', 'e+').replace('e-0', 'e-')


#: the added-mass sources of :func:`import_deck` (``fwt import-openfast --added-mass``)
ADDED_MASS_SOURCES = ('auto', 'wamit', 'panel', 'strip_theory')


class Import:
    """The result: yaml (the platform file's text), taken [(file, entry, fwt key, value text)], unused
    [(file, entry, reason)], notes [str], added_mass_source {A11, A15, A33, A55: where the value came from}."""

    def __init__(self):
        self.taken, self.unused, self.notes = [], [], []
        self.inputs = []            # the deck files read (an output must not replace one)
        self.yaml = ''
        self.added_mass_source = {}     # {A11, A15, A33, A55: where the value came from}
        self.added_mass_comment = ''    # the YAML comment of added_mass

    def take(self, f: DeckFile, entry: str, key: str, value) -> None:
        self.taken.append((os.path.basename(f.path), entry, key, value if isinstance(value, str) else _fmt(value)))

    def source_of(self, key: str) -> str | None:
        """'FILE: ENTRY' of the deck entry a platform key was taken from (the ``taken`` rows' keys such as
        'mooring.lines[i].diameter, mass_per_length, EA'; an index in ``key`` matches [i]), or None."""
        generic = re.sub(r'\[\d+\]', '[i]', key)
        best = None
        for f, entry, keys, _ in self.taken:
            names = [k.strip() for k in keys.split(',')]
            head = names[0].split(' ')[0]
            prefix = head.rsplit('.', 1)[0] + '.' if '.' in head else ''
            for i, name in enumerate(names):
                full = (name if i == 0 else prefix + name).split(' ')[0]
                if generic == full or generic.startswith(full + '.'):
                    return f'{f}: {entry}'
                if best is None and full.startswith(generic + '.'):
                    best = f'{f}: {entry}'
        return best

    def skip(self, f: DeckFile, entry: str, reason: str) -> None:
        self.unused.append((os.path.basename(f.path), entry, reason))


#: ElastoDyn entries that describe the turbine, not the platform: fwt's turbine file holds them
#: (docs/openfast.md, "Inputs")
_ED_TURBINE = ('TipRad', 'HubRad', 'PreCone(1)', 'OverHang', 'ShftTilt', 'Twr2Shft', 'TowerHt', 'TowerBsHt',
               'NacCMxn', 'NacCMzn', 'HubMass', 'HubIner', 'GenIner', 'NacMass', 'NacYIner', 'GBRatio',
               'DTTorSpr', 'DTTorDmp', 'BldFile(1)', 'TwrFile')


def import_deck(fst: str, name: str | None = None, water_depth: float | None = None,
                added_mass: str = 'auto') -> Import:
    """Read the deck of the .fst file fst; return an :class:`Import` (yaml text, taken, unused, notes).

    water_depth (m): MAP++'s ``depth`` when the deck has no WtrDpth (the .fst of OpenFAST < 3.5 and HydroDyn
    since 3.5 moved it to SeaState, which the deck may not ship); also the depth of the panel method.
    added_mass: 'auto' (with PotMod = 1 the WAMIT .1 if present, else the panel method, else strip theory when
    Capytaine cannot be imported; with PotMod = 0 strip theory, as HydroDyn's Morison strips), 'wamit' (the .1 must
    exist), 'panel' (the panel method even beside a .1), 'strip_theory'.
    """
    if added_mass not in ADDED_MASS_SOURCES:
        raise ConfigError(f"added_mass {added_mass!r}: accepted: {', '.join(ADDED_MASS_SOURCES)}")
    out = Import()
    top = DeckFile(fst)
    for key in ('CompElast', 'CompHydro', 'CompMooring', 'CompSub'):
        top.integer(key, 0, 100)
    if top.integer('CompSub', 0, 100) != 0:
        raise ConfigError(f"{top.where('CompSub')}: {top.integer('CompSub')} is not supported by fwt "
                          'import-openfast (accepted: 0, a rigid floating platform)')
    _switch(top, 'CompHydro')
    mooring = _switch(top, 'CompMooring')
    ed = DeckFile(_resolve(fst, top.string('EDFile')), top.where('EDFile'))
    hd = DeckFile(_resolve(fst, top.string('HydroFile')), top.where('HydroFile'))
    mp = DeckFile(_resolve(fst, top.string('MooringFile')), top.where('MooringFile')) if mooring == 1 else None
    out.inputs = [f.path for f in (top, ed, hd, mp) if f is not None]
    for key in ('TMax', 'DT'):
        if key in top.entries:
            out.skip(top, key, 'a scenario entry (duration, controller.dt), not a platform one')
    for key in ('InflowFile', 'AeroFile', 'ServoFile', 'BDBldFile(1)'):
        if key in top.entries:
            out.skip(top, key, 'file not read: turbine, wind and controller inputs are not platform data')

    # --- ElastoDyn: platform mass properties
    mass = ed.number('PtfmMass', 1.0, 1e10)
    cmz = ed.number('PtfmCMzt', -3000.0, 200.0)
    rin, pin = ed.number('PtfmRIner', 0.0, 1e14), ed.number('PtfmPIner', 0.0, 1e14)
    yin = ed.number('PtfmYIner', 0.0, 1e14)
    out.take(ed, 'PtfmMass', 'mass_model.mass', mass)
    out.take(ed, 'PtfmCMzt', 'mass_model.cm_z', cmz)
    out.take(ed, 'PtfmPIner', 'mass_model.pitch_inertia', pin)
    if abs(rin - pin) > 1e-6 * max(pin, 1.0):
        out.skip(ed, 'PtfmRIner', f'{rin:g} kg m^2 differs from PtfmPIner; fwt takes roll = pitch (axisymmetric)')
    else:
        out.take(ed, 'PtfmRIner', 'mass_model.pitch_inertia (roll = pitch)', rin)
    out.take(ed, 'PtfmYIner', 'mass_model.yaw_inertia', yin)
    for key in ('PtfmCMxt', 'PtfmCMyt'):
        if key in ed.entries and ed.number(key) != 0.0:
            out.skip(ed, key, 'fwt places the platform CM on its axis')
    if 'PtfmRefzt' in ed.entries and ed.number('PtfmRefzt') != 0.0:
        raise ConfigError(f"{ed.where('PtfmRefzt')}: {ed.number('PtfmRefzt'):g} m; fwt's platform reference "
                          'point is at MSL (accepted: 0)')
    for key in _ED_TURBINE:
        if key in ed.entries:
            out.skip(ed, key, 'turbine data (config/turbine/*.yaml), not imported')

    # --- HydroDyn: hull from the member joints, coefficients, additional matrices
    pot = _switch(hd, 'PotMod')
    rho = hd.number('WtrDens', 900.0, 1100.0) if 'WtrDens' in hd.entries else DEFAULT_RHO
    if 'WtrDens' in hd.entries:
        out.take(hd, 'WtrDens', '(rho for the WAMIT added mass)', rho)
    joints = {}
    for r in hd.table('NJoints'):
        try:
            joints[r[0]] = (float(r[1]), float(r[2]), float(r[3]), r[4])
        except (ValueError, IndexError):
            raise ConfigError(f"{hd.where('NJoints')}: joint row {' '.join(r)!r}: expected JointID x y z "
                              'JointAxID ...') from None
    props = {}
    for r in hd.table('NPropSets'):
        try:
            props[r[0]] = float(r[1])
        except (ValueError, IndexError):
            raise ConfigError(f"{hd.where('NPropSets')}: row {' '.join(r)!r}: PropD is not a number") from None
    members = hd.table('NMembers')
    secs, coef_mods, proppot = [], set(), set()     # secs: [z_bottom, z_top, d_bottom, d_top, member id]
    for r in members:
        if len(r) < 8:
            raise ConfigError(f"{hd.where('NMembers')}: member row {' '.join(r)!r}: expected 8 columns")
        try:
            (x1, y1, z1, _), (x2, y2, z2, _) = joints[r[1]], joints[r[2]]
            d1, d2 = props[r[3]], props[r[4]]
        except KeyError as exc:
            raise ConfigError(f"{hd.where('NMembers')}: member {r[0]}: joint or property set {exc} not "
                              'defined') from None
        if max(abs(x1), abs(y1), abs(x2), abs(y2)) > 1e-9:
            raise ConfigError(f"{hd.where('NMembers')}: member {r[0]} is off the platform axis; fwt's hull is one "
                              'axisymmetric column along z (accepted: joints with x = y = 0)')
        if z1 > z2:
            z1, z2, d1, d2 = z2, z1, d2, d1
        secs.append([z1, z2, d1, d2, r[0]])
        coef_mods.add(r[6])
        proppot.add(r[7].upper() in ('TRUE', 'T'))
    secs.sort(key=lambda s: (s[0], s[1]))
    for a, b in zip(secs, secs[1:]):
        if abs(a[1] - b[0]) > 1e-9:
            raise ConfigError(f"{hd.where('NMembers')}: members {a[4]} and {b[4]} leave a gap or overlap at z = "
                              f"{a[1]:g} m; fwt's hull sections must follow each other")
    member_ids = [f'member {s[4]}' for s in secs]
    secs = [s[:4] for s in secs]
    out.take(hd, 'NJoints/NMembers/NPropSets (Jointzi, PropD)', 'hull.sections', f'{len(secs)} sections')
    if coef_mods != {'1'}:
        raise ConfigError(f"{hd.where('NMembers')}: MCoefMod {sorted(coef_mods)}; fwt import-openfast reads the "
                          'simple coefficient table (accepted: MCoefMod = 1)')
    simple = hd.header_table('SIMPLE HYDRODYNAMIC COEFFICIENTS')
    where_s = f"{hd.path}: entry 'SimplCd'"
    try:
        cd, ca = float(simple['SimplCd']), float(simple['SimplCa'])
    except (KeyError, ValueError):
        raise ConfigError(f'{where_s}: SimplCd/SimplCa missing or not a number') from None
    out.take(hd, 'SimplCd', 'hydrodynamics.drag_coefficient', cd)
    keel = joints[min(joints, key=lambda j: joints[j][2])]
    axcd = 0.0
    for r in hd.table('NAxCoef'):
        if r[0] == keel[3]:
            try:
                axcd = float(r[1])
            except (ValueError, IndexError):
                raise ConfigError(f"{hd.where('NAxCoef')}: AxCd of set {r[0]} is not a number") from None
    out.take(hd, f'AxCd (joint axial set {keel[3]}, the keel)', 'hydrodynamics.end_drag_coefficient (AxCd / 2)',
             axcd / 2)

    ca_strip = ca
    if all(proppot) and pot == 1:
        # HydroDyn applies no Morison added mass on PropPot members (WAMIT has it); the file's SimplCa is then
        # not the hull's coefficient. A circular cylinder's potential-flow value is 1.
        ca_strip = 1.0
        out.skip(hd, 'SimplCa', f'{ca:g} on PropPot members (unused by HydroDyn there); fwt takes C_M = 1, the '
                 'potential-flow value of a circular cylinder')
    else:
        out.take(hd, 'SimplCa', 'hydrodynamics.added_mass_coefficient', ca)
    if any(proppot) and not all(proppot):
        out.notes.append(f"{hd.where('NMembers')}: some members have PropPot = FALSE: fwt applies one set of "
                         'coefficients to the whole hull')

    addf0 = hd.block('AddF0', 6, 1, 1)[:, 0]
    addc = hd.block('AddCLin', 6, 6, 6)
    addb = hd.block('AddBLin', 6, 6, 6)
    addq = hd.block('AddBQuad', 6, 6, 6)
    if np.any(addf0 != 0):
        out.skip(hd, 'AddF0', 'nonzero preload: fwt has no such key with catenary lines (their weight is the '
                 'vertical load)')
    else:
        out.take(hd, 'AddF0', '(zero: nothing to add)', '0')
    if np.any(addq != 0):
        out.skip(hd, 'AddBQuad', 'quadratic damping: fwt has Morison drag on the hull instead')
    if not np.allclose(addc, addc.T) or not np.allclose(addb, addb.T):
        raise ConfigError(f"{hd.where('AddCLin')}: AddCLin/AddBLin not symmetric; fwt's matrices are symmetric")
    stiff = {f'K{i + 1}{j + 1}': addc[i, j] for i in range(6) for j in range(i, 6) if addc[i, j] != 0}
    damp = {f'B{i + 1}{j + 1}': addb[i, j] for i in range(6) for j in range(i, 6) if addb[i, j] != 0}
    if stiff:
        out.take(hd, 'AddCLin', 'mooring.stiffness (' + ', '.join(stiff) + ')', 'about MSL')
    if damp:
        out.take(hd, 'AddBLin', 'hydrodynamics.linear_damping (' + ', '.join(damp) + ')', 'about MSL')
    for key in ('ExctnMod', 'RdtnMod', 'MnDrift', 'NewmanApp', 'DiffQTF', 'SumQTF'):
        if key in hd.entries and hd.raw(key) not in ('0',):
            out.skip(hd, key, 'potential-flow excitation/radiation memory/2nd order: fwt uses strip theory '
                     '(Morison) for the wave loads')

    # --- MAP++ lines
    lines = []
    if mp is not None:
        lines = _map_lines(mp, out, water_depth, hd, top)

    # last: the panel method takes about a second, after every cheaper check of the deck
    added = _added_mass(hd, out, pot, rho, secs, member_ids, added_mass, _deck_depth(top, hd, water_depth))
    name = name or os.path.splitext(os.path.basename(fst))[0]
    out.yaml = _yaml(name, fst, secs, mass, cmz, pin, yin, added, cd, ca_strip, axcd / 2, damp, stiff, lines, out)
    return out


def _deck_depth(top: DeckFile, hd: DeckFile, water_depth):
    """WtrDpth of the .fst or HydroDyn, else the water_depth argument, else None (m)."""
    for f in (top, hd):
        if 'WtrDpth' in f.entries:
            return f.number('WtrDpth', 1.0, 1e4)
    return water_depth


def _added_mass(hd: DeckFile, out: Import, pot: int, rho: float, secs, member_ids, mode: str, depth):
    """The added mass {A11, A15, A55, A33} about MSL, or None for strip theory; its sources, the YAML comment and
    the notes in out.  'auto' does what HydroDyn does with the deck (WAMIT's .1 with PotMod = 1, Morison strips
    with PotMod = 0), with the panel method in place of a missing .1."""
    keys = ('A11', 'A15', 'A33', 'A55')
    wamit = found = None
    if pot == 1:
        ulen = hd.number('WAMITULEN', 1e-6, 1e6)
        wamit = _resolve(hd.path, hd.string('PotFile')) + '.1'
        found = os.path.isfile(wamit)
        if found and mode in ('auto', 'wamit'):
            A = read_wamit_added_mass(wamit, rho, ulen)
            out.inputs.append(wamit)
            out.take(hd, f'PotFile ({os.path.basename(wamit)}, PER = 0, WAMITULEN {ulen:g} m)',
                     'added_mass.A11, A15, A33, A55', 'infinite frequency')
            out.added_mass_source = dict.fromkeys(keys, f'WAMIT file {wamit} (PER = 0, rho = {rho:g} kg/m^3, '
                                                  f'WAMITULEN {ulen:g} m)')
            out.added_mass_comment = 'HydroDyn PotFile .1, WAMIT infinite frequency (PER = 0), about MSL'
            return {'A11': A[0, 0], 'A15': A[0, 4], 'A55': A[4, 4], 'A33': A[2, 2]}
    if mode == 'wamit':
        raise ConfigError(f"{hd.where('PotFile')}: WAMIT file {wamit} not found (--added-mass wamit; accepted "
                          'without it: auto, panel, strip_theory)' if wamit else
                          f"{hd.where('PotMod')}: 0, no WAMIT file (--added-mass wamit needs PotMod = 1)")
    why = (f"{hd.where('PotFile')}: WAMIT file {wamit} not found" if wamit and not found else
           f"{hd.where('PotFile')}: WAMIT file {wamit} not used (--added-mass {mode})" if wamit else
           f"{hd.where('PotMod')}: 0 (no potential flow), --added-mass {mode}")
    if mode == 'panel' or (mode == 'auto' and pot == 1):
        from fwt_sim.potential_flow import added_mass as panel_added_mass, capytaine_version
        if capytaine_version() is not None:
            pm = panel_added_mass(secs, rho, math.inf if depth is None else depth, source=hd.where('NMembers'),
                                  names=member_ids)
            out.take(hd, 'NJoints/NMembers/NPropSets (the hull below MSL)', 'added_mass.A11, A15, A33, A55',
                     pm.describe())
            out.notes.append(f"{why}: added mass from the {pm.describe()} on the HydroDyn members"
                             + (" instead of WAMIT's infinite-frequency values" if wamit and not found else ''))
            out.added_mass_source = dict.fromkeys(keys, pm.describe())
            out.added_mass_comment = (f'{pm.describe()}, about MSL'
                                      + (': FALLBACK, the WAMIT file of HydroDyn PotFile is missing'
                                         if wamit and not found else ''))
            return {'A11': pm.A11, 'A15': pm.A15, 'A55': pm.A55, 'A33': pm.A33}
        if mode == 'panel':
            raise ConfigError(f"{hd.where('NMembers')}: --added-mass panel needs Capytaine, which cannot be imported "
                              '(setup.sh installs capytaine==3.0.0; accepted without it: auto, wamit, strip_theory)')
        out.notes.append(f'{why}; Capytaine cannot be imported (setup.sh installs it): added mass from strip theory '
                         '(C_M = 1 on the hull, keel disc for heave)')
        out.added_mass_comment = ('FALLBACK: the WAMIT file of HydroDyn PotFile is missing and Capytaine cannot be '
                                  'imported')
    elif pot == 1:
        out.notes.append(f'{why}: added mass from strip theory (C_M = 1 on the hull, keel disc for heave)')
        out.added_mass_comment = 'fwt import-openfast --added-mass strip_theory'
    else:
        out.added_mass_comment = 'HydroDyn PotMod 0 (no potential flow): Morison strips, as HydroDyn'
    out.added_mass_source = {'A11': 'strip theory (fwt_sim/platform.py: integral of rho pi r^2 C_M dz)',
                             'A15': 'strip theory (integral of rho pi r^2 C_M z dz)',
                             'A55': 'strip theory (integral of rho pi r^2 C_M z^2 dz)',
                             'A33': 'keel disc (8/3) rho a^3 (fwt_sim/platform.py)'}
    return None


def _map_section(mp: DeckFile, title: str) -> list[list[str]]:
    """Rows of a MAP++ section (after its title line and two header lines, up to the next title)."""
    for i, line in enumerate(mp.lines):
        if line.startswith('-') and title in line:
            rows = []
            for line2 in mp.lines[i + 3:]:
                if line2.startswith('-'):
                    break
                if line2.strip():
                    rows.append(line2.split())
            return rows
    raise ConfigError(f"{mp.path}: section '{title}': missing")


def _map_lines(mp: DeckFile, out: Import, water_depth, hd: DeckFile, top: DeckFile) -> list[dict]:
    def num(text, what):
        try:
            return float(text)
        except ValueError:
            raise ConfigError(f'{mp.path}: {what}: {text!r} is not a number') from None

    types = {}
    for r in _map_section(mp, 'LINE DICTIONARY'):
        if len(r) < 5:
            raise ConfigError(f"{mp.path}: LINE DICTIONARY row {' '.join(r)!r}: expected LineType Diam "
                              'MassDenInAir EA CB ...')
        types[r[0]] = {'diameter': num(r[1], f'line type {r[0]} Diam'),
                       'mass_per_length': num(r[2], f'line type {r[0]} MassDenInAir'),
                       'EA': num(r[3], f'line type {r[0]} EA'), 'seabed_friction': num(r[4], f'line type {r[0]} CB')}
    out.take(mp, 'LINE DICTIONARY: Diam, MassDenInAir, EA, CB', 'mooring.lines[i].diameter, mass_per_length, EA, '
             'seabed_friction', ', '.join(types))
    out.skip(mp, 'LINE DICTIONARY: CIntDamp, Ca, Cdn, Cdt', "fwt's lines are quasi-static (no line inertia, drag "
             'or damping)')
    depth = None
    for f in (top, hd):
        if 'WtrDpth' in f.entries:
            depth = f.number('WtrDpth', 1.0, 1e4)
            out.take(f, 'WtrDpth', "MAP++ 'depth' (anchor z = -WtrDpth)", depth)
            break
    nodes = {}
    for r in _map_section(mp, 'NODE PROPERTIES'):
        if len(r) < 5:
            raise ConfigError(f"{mp.path}: NODE PROPERTIES row {' '.join(r)!r}: expected ID Attachment X Y Z ...")
        kind = r[1].lower()
        if kind not in ('fix', 'vessel'):
            raise ConfigError(f"{mp.path}: node {r[0]}: Attachment {r[1]!r} is not supported (accepted: Fix, "
                              'Vessel; connect nodes are not)')
        zs = r[4]
        if zs.lower() == 'depth':
            if depth is None:
                if water_depth is None:
                    raise ConfigError(f"{mp.path}: node {r[0]} Z 'depth': the deck gives no WtrDpth (.fst, HydroDyn); "
                                      'give --water-depth M')
                depth = water_depth
                out.notes.append(f"{mp.path}: node {r[0]} Z 'depth' = -{depth:g} m (--water-depth / the turbine's "
                                 'environment.water_depth; the deck has no WtrDpth)')
            z = -depth
        else:
            z = num(zs, f'node {r[0]} Z')
        nodes[r[0]] = (kind, [num(r[2], f'node {r[0]} X'), num(r[3], f'node {r[0]} Y'), z])
        for k, col in ((5, 'M'), (6, 'B')):
            if len(r) > k and r[k] not in ('0', '0.0', '#'):
                out.skip(mp, f'node {r[0]} {col}', 'point masses and buoys are not modelled')
    out.take(mp, 'NODE PROPERTIES: Fix X, Y, Z', 'mooring.lines[i].anchor', f'{sum(k == "fix" for k, _ in nodes.values())} anchors')
    out.take(mp, 'NODE PROPERTIES: Vessel X, Y, Z', 'mooring.lines[i].fairlead', 'platform axes')
    base = []
    for r in _map_section(mp, 'LINE PROPERTIES'):
        if len(r) < 5:
            raise ConfigError(f"{mp.path}: LINE PROPERTIES row {' '.join(r)!r}: expected ID LineType UnstrLen "
                              'NodeAnch NodeFair')
        if r[1] not in types:
            raise ConfigError(f"{mp.path}: line {r[0]}: LineType {r[1]!r} not in the LINE DICTIONARY")
        try:
            (ka, pa), (kf, pf) = nodes[r[3]], nodes[r[4]]
        except KeyError as exc:
            raise ConfigError(f'{mp.path}: line {r[0]}: node {exc} not defined') from None
        if ka != 'fix' or kf != 'vessel':
            raise ConfigError(f"{mp.path}: line {r[0]}: NodeAnch must be a Fix node and NodeFair a Vessel node "
                              '(fwt has no line-to-line connections)')
        base.append({'anchor': pa, 'fairlead': pf, 'length': num(r[2], f'line {r[0]} UnstrLen'), **types[r[1]]})
    out.take(mp, 'LINE PROPERTIES: UnstrLen', 'mooring.lines[i].length', f'{len(base)} lines')
    angles = [0.0]
    for r in _map_section(mp, 'SOLVER OPTIONS'):
        if r[0].lower() == 'repeat':
            angles += [num(a, 'repeat angle') for a in r[1:]]
            out.take(mp, 'SOLVER OPTIONS: repeat ' + ' '.join(r[1:]), 'one lines entry per copy, rotated about z',
                     f'{len(angles)} copies')
        elif r[0].lower() not in ('option',):
            out.skip(mp, f'SOLVER OPTIONS: {r[0]}', "MAP++ solver setting; fwt's catenary solver is MoorPy's")
    lines = []
    for ang in angles:
        c, s = math.cos(math.radians(ang)), math.sin(math.radians(ang))
        for b in base:
            rot = lambda p: [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]
            lines.append({**b, 'anchor': rot(b['anchor']), 'fairlead': rot(b['fairlead'])})
    return lines


def _pt(p) -> str:
    return '[' + ', '.join(_fmt(round(v, 6) + 0.0) for v in p) + ']'


def _yaml(name, fst, secs, mass, cmz, pin, yin, added, cd, ca, cd_end, damp, stiff, lines, out) -> str:
    src = os.path.basename(fst)
    ed = next(t[0] for t in out.taken if t[1] == 'PtfmMass')
    hd = next(t[0] for t in out.taken if t[1] == 'SimplCd')
    y = [f'# Imported by fwt import-openfast from the OpenFAST deck {src} (ElastoDyn {ed}, HydroDyn {hd}).',
         '# Each value names the deck entry it came from; the import report lists what was not used.',
         f'name: {name}',
         f'description: "{src} imported from OpenFAST (fwt import-openfast)"',
         'hull:',
         '  sections:                 # [z_bottom, z_top, d_bottom, d_top] in m: HydroDyn member joints (Jointzi) and '
         'PropD']
    y += [f'    - {_pt(s)}' for s in secs]
    y += ['mass_model:',
          f'  mass: {_fmt(mass)}           # kg, ElastoDyn PtfmMass',
          f'  cm_z: {_fmt(cmz)}            # m, ElastoDyn PtfmCMzt',
          f'  pitch_inertia: {_fmt(pin)}   # kg m^2 about the platform CM, ElastoDyn PtfmPIner (roll = pitch)',
          f'  yaw_inertia: {_fmt(yin)}     # kg m^2, ElastoDyn PtfmYIner']
    if added:
        y += [f'added_mass:                 # {out.added_mass_comment}']
        y += [f'  {k}: {_fmt(added[k])}' for k in ('A11', 'A15', 'A55', 'A33')]
        y += ['  about: msl']
    else:
        y += [f'added_mass: strip_theory    # {out.added_mass_comment}; strip theory with',
              '                            # C_M = added_mass_coefficient (fwt_sim/platform.py), heave: keel disc']
    y += ['hydrodynamics:',
          f'  drag_coefficient: {_fmt(cd)}     # HydroDyn SimplCd',
          f'  added_mass_coefficient: {_fmt(ca)}   # HydroDyn SimplCa, or 1 (cylinder) on PropPot members',
          f'  end_drag_coefficient: {_fmt(cd_end)} # HydroDyn AxCd of the keel joint / 2',
          '  strips: 40']
    if damp:
        y += ['  linear_damping:           # HydroDyn AddBLin, about MSL', '    reference_z: 0.0']
        y += [f'    {k}: {_fmt(v)}' for k, v in damp.items()]
    if lines:
        y += ['mooring:                    # MAP++ lines (LINE DICTIONARY, NODE PROPERTIES, LINE PROPERTIES, repeat)',
              '  model: catenary', '  lines:']
        for ln in lines:
            y += [f"    - {{anchor: {_pt(ln['anchor'])}, fairlead: {_pt(ln['fairlead'])}, length: {_fmt(ln['length'])}, "
                  f"diameter: {_fmt(ln['diameter'])},",
                  f"       mass_per_length: {_fmt(ln['mass_per_length'])}, EA: {_fmt(ln['EA'])}, "
                  f"seabed_friction: {_fmt(ln['seabed_friction'])}}}"]
        if stiff:
            y += ['  reference_z: 0.0', '  stiffness:                # HydroDyn AddCLin, about MSL']
            y += [f'    {k}: {_fmt(v)}' for k, v in stiff.items()]
    else:
        raise ConfigError(f'{fst}: CompMooring 0: fwt needs a mooring (accepted: CompMooring 1, MAP++)')
    if out.notes:
        y += ['# Notes of the import:'] + [f'#   {n}' for n in out.notes]
    return '\n'.join(y) + '\n'


def report(imp: Import, values: dict | None = None) -> str:
    """The import report: what was taken (file, entry -> fwt key), what not, where each added-mass value came
    from (values: {A11, A15, A33, A55} of the loaded platform about MSL, SI, printed beside), and the notes."""
    r = ['taken:']
    r += [f'  {f}: {e} -> {k} = {v}' for f, e, k, v in imp.taken]
    r += ['not used:'] + [f'  {f}: {e}: {why}' for f, e, why in imp.unused]
    units = {'A11': 'kg', 'A15': 'kg m', 'A33': 'kg', 'A55': 'kg m^2'}
    if imp.added_mass_source:
        r += ['added mass (infinite frequency, about MSL):']
        r += [f'  {k}' + (f' = {_fmt(values[k])} {units[k]}' if values else '') + f': {src}'
              for k, src in imp.added_mass_source.items()]
    if imp.notes:
        r += ['notes:'] + [f'  {n}' for n in imp.notes]
    return '\n'.join(r)
