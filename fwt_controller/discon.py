"""Any Bladed-style DISCON controller library (ROSCO, the NREL baseline DISCON, industry controllers),
called through ctypes with the ``avrSWAP`` interface.

The interface (Bladed User Manual, appendix "External controller"; ROSCO's ReadSetParameters.f90
``ReadAvrSWAP``)::

    void DISCON(float *avrSWAP, int *aviFAIL, const char *accINFILE, const char *avcOUTNAME, char *avcMSG)

``avcOUTNAME`` is ``<work_dir>/<stem of the parameter file>.SrvD`` (OpenFAST's form): ROSCO writes its
LoggingLevel files as ``<work_dir>/<stem>.RO.dbg`` (1), ``.RO.dbg2`` (2) and ``.RO.dbg3`` (3).
The parameter file is checked before the library reads it (fwt_controller/discon_infile.py).

``avrSWAP`` is a float32 array (1-based indices below). What :class:`DisconController` fills in
before each call, SI units:

====  =====================================================  ============================
 1    status: 0 first call, 1 later calls, -1 last call        from the caller
 2    current time, s                                         measurement stamp
 3    communication interval, s                               scenario controller.dt
 4    blade 1 pitch, rad (33, 34: blades 2 and 3)             applied pitch (collective)
 10   pitch actuator type: 0 = position                       0
 14   measured shaft power, W                                 torque x generator speed
 15   measured electrical power, W                            x generator efficiency
 20   measured generator speed, rad/s                         /fwt/measurement
 21   measured rotor speed, rad/s                             generator speed / gearbox ratio
 23   measured generator torque, N m                          applied torque
 27   hub-height wind speed, m/s                              /fwt/wind at t_k (a nacelle anemometer)
 28   pitch control: 0 = collective                           0
 49   length of avcMSG, 50: of accINFILE, 51: of avcOUTNAME   incl. the terminating NUL
 53   tower-top fore-aft acceleration, m/s^2                  /fwt/measurement (nacelle acceleration)
 60   rotor azimuth, rad                                      generator azimuth / gearbox ratio
 61   number of blades                                        3
 129  size of avrSWAP                                         SWAP_SIZE
====  =====================================================  ============================

What the library returns: 45 collective pitch demand (rad; 42-44 per blade, blade 1 used),
47 generator torque demand (N m, HSS). ``aviFAIL < 0``: the library refuses to go on, its message
(avcMSG) becomes the error; ``> 0``: a warning. The extended interface of OpenFAST 3.5 (ROSCO
``Ext_Interface = 1``, indices 1001-1018: platform motion) is left at 0: ROSCO only logs those.
"""
from __future__ import annotations

import ctypes
import math
import os

from fwt_config.schema import ConfigError

SWAP_SIZE = 3500        # > 1018 (extended interface) with room; ROSCO reads up to about 3300
MSG_SIZE = 1024

#: the pinned ROSCO wheel (setup.sh installs it with --no-deps): files inside the distribution
ROSCO_LIB = 'rosco/lib/libdiscon.so'
ROSCO_DISCON_IN = 'Examples/Test_Cases/NREL-5MW/DISCON.IN'


class DisconError(RuntimeError):
    """The library reported aviFAIL < 0 (its message is the text)."""


def rosco_file(rel: str) -> str | None:
    """Path of a file of the installed ``rosco`` distribution, or None."""
    try:
        import importlib.metadata as md
        p = str(md.distribution('rosco').locate_file(rel))
    except Exception:  # noqa: BLE001 - not installed
        return None
    return p if os.path.exists(p) else None


#: largest DISCON parameter file accepted (ROSCO's NREL-5MW DISCON.IN is about 9 kB; its tables stay far below)
MAX_DISCON_IN_BYTES = 10_000_000


def resolve_files(lib: str | None, infile: str | None) -> tuple[str, str]:
    """(library, parameter file), absolute; the defaults are ROSCO's libdiscon.so and NREL-5MW DISCON.IN
    from the ``rosco`` wheel. ConfigError naming a missing or unusable file."""
    if lib is None:
        lib = rosco_file(ROSCO_LIB)
        if lib is None:
            raise ConfigError('--discon-lib: ROSCO is not installed (bash setup.sh installs the rosco wheel); '
                              'or give the path of a DISCON library')
    if infile is None:
        infile = rosco_file(ROSCO_DISCON_IN)
        if infile is None:
            raise ConfigError('--discon-in: ROSCO\'s NREL-5MW DISCON.IN is not installed; give a parameter file')
    lib, infile = os.path.abspath(lib), os.path.abspath(infile)
    for opt, f, what in (('--discon-lib', lib, 'a DISCON shared library'), ('--discon-in', infile, 'its parameter file')):
        if os.path.isdir(f):
            raise ConfigError(f'{opt}: {f}: is a directory; expected {what}')
        if not os.path.isfile(f):
            why = 'not a regular file (a device, pipe or socket)' if os.path.exists(f) else 'no such file'
            raise ConfigError(f'{opt}: {f}: {why}; expected {what}')
    if os.path.getsize(infile) > MAX_DISCON_IN_BYTES:     # the library would read it whole (ROSCO's is 9 kB)
        raise ConfigError(f'--discon-in: {infile}: {os.path.getsize(infile) / 1e6:.1f} MB, larger than the '
                          f'{MAX_DISCON_IN_BYTES / 1e6:g} MB accepted for a DISCON parameter file')
    with open(lib, 'rb') as fh:
        if fh.read(4) != b'\x7fELF':
            raise ConfigError(f'--discon-lib: {lib}: not a shared library (no ELF header)')
    check_infile(lib, infile)
    return lib, infile


def check_infile(lib: str, infile: str) -> None:
    """ConfigError naming the line, entry and problem of a parameter file the library would run on
    silently or die on (fwt_controller.discon_infile): NaN/inf values; for ROSCO a file cut short and a
    missing performance or open-loop table."""
    from . import discon_infile as D
    D.check_numbers(infile)
    rosco_lib = rosco_file(ROSCO_LIB)
    if (rosco_lib is not None and os.path.realpath(lib) == os.path.realpath(rosco_lib)) or D.is_rosco_file(infile):
        D.check_rosco(infile, rosco_file(ROSCO_DISCON_IN))


class DisconController:
    """One DISCON library instance (one per process: such libraries keep their state in static
    variables). Call :meth:`step` once per control interval, :meth:`finish` at the end."""

    def __init__(self, lib: str, infile: str, dt: float, gearbox_ratio: float, work_dir: str,
                 generator_efficiency: float = 0.944, n_blades: int = 3):
        lib, infile = resolve_files(lib, infile)
        try:
            self._lib = ctypes.CDLL(lib)
        except OSError as exc:
            raise ConfigError(f'--discon-lib: {lib}: cannot be loaded ({exc})') from None
        try:
            fn = self._lib.DISCON
        except AttributeError:
            raise ConfigError(f'--discon-lib: {lib}: has no DISCON function (not a Bladed-style '
                              f'controller library)') from None
        fn.argtypes = [ctypes.POINTER(ctypes.c_float), ctypes.POINTER(ctypes.c_int), ctypes.c_char_p,
                       ctypes.c_char_p, ctypes.c_char_p]
        fn.restype = None
        self._fn = fn
        os.makedirs(work_dir, exist_ok=True)
        self.lib, self.infile = lib, infile
        self._swap = (ctypes.c_float * SWAP_SIZE)()
        self._fail = ctypes.c_int(0)
        self._in = infile.encode() + b'\x00'
        # avcOUTNAME as OpenFAST passes it, '<root>.SrvD': ROSCO strips the extension to get its RootName
        # (GetRoot); a name without one kept the C string's NUL inside RootName, so every file ROSCO
        # opened (<root>.RO.dbg, .dbg2, .dbg3) was the same file '<root>' and LoggingLevel 2-3 failed
        # with 'File already opened in another unit'
        stem = os.path.splitext(os.path.basename(infile))[0] or 'discon'
        #: where the library's own files go: <work_dir>/<parameter file's stem> + ROSCO's '.RO.dbg', ...
        self.root = os.path.join(os.path.abspath(work_dir), stem)
        self._out = (self.root + '.SrvD').encode() + b'\x00'
        self._msg = ctypes.create_string_buffer(MSG_SIZE)
        self.dt = float(dt)
        self.N = float(gearbox_ratio)
        self.eff = float(generator_efficiency)
        self.n_blades = int(n_blades)
        self._calls = 0
        self.warnings: list[str] = []

    def _call(self, status: int, t: float, gen_speed: float, pitch: float, gen_torque: float,
              nacelle_acc: float, gen_azimuth: float, wind: float) -> tuple[float, float]:
        s = self._swap
        s[0] = status
        s[1] = t
        s[2] = self.dt
        s[3] = s[32] = s[33] = pitch
        s[9] = 0.0
        s[13] = gen_torque * gen_speed
        s[14] = gen_torque * gen_speed * self.eff
        s[19] = gen_speed
        s[20] = gen_speed / self.N
        s[22] = gen_torque
        s[26] = wind
        s[27] = 0.0
        s[48] = MSG_SIZE
        s[49] = len(self._in)
        s[50] = len(self._out)
        s[52] = nacelle_acc
        s[59] = math.fmod(gen_azimuth / self.N, 2.0 * math.pi)
        s[60] = self.n_blades
        s[128] = SWAP_SIZE
        self._fail.value = 0
        self._fn(s, ctypes.byref(self._fail), self._in, self._out, self._msg)
        self._calls += 1
        if self._fail.value < 0:
            raise DisconError(self._message() or f'aviFAIL = {self._fail.value}')
        if self._fail.value > 0:
            self.warnings.append(self._message())
        return float(s[44]), float(s[46])

    def output_files(self) -> list[str]:
        """The files the library has written next to its root name (ROSCO: <root>.RO.dbg, .dbg2, .dbg3)."""
        d, stem = os.path.split(self.root)
        try:
            return sorted(os.path.join(d, f) for f in os.listdir(d) if f.startswith(stem + '.'))
        except OSError:
            return []

    def _message(self) -> str:
        # Fortran pads its message parts with blanks (ROSCO's IOMSG is 256 characters): one space each
        return ' '.join(self._msg.value.decode('utf-8', 'replace').split())

    def step(self, t: float, gen_speed: float, pitch: float, gen_torque: float, nacelle_acc: float = 0.0,
             gen_azimuth: float = 0.0, wind: float = 0.0) -> tuple[float, float]:
        """(pitch demand rad, generator torque demand N m) for the measurement at time t (s); wind: hub-height
        wind speed (m/s) for the library's wind-speed filter or estimator start."""
        return self._call(0 if self._calls == 0 else 1, t, gen_speed, pitch, gen_torque, nacelle_acc,
                          gen_azimuth, wind)

    def finish(self, t: float) -> None:
        """Last call (status -1): the library closes its files."""
        if self._calls:
            s = self._swap
            try:
                self._call(-1, t, s[19], s[3], s[22], s[52], 0.0, s[26])
            except DisconError:
                pass
