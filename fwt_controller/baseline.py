"""NREL 5-MW baseline controller (DISCON, Jonkman et al. 2009) in Python, with its OC3-Hywind variant.

This ports ``DISCON.F90`` and ``DISCON_OC3Hywind.F90`` from OpenFAST/r-test (keys [DISCON] and
[DISCON-OC3] in /work/shared/reference/model_data.md §1.3 and §2.5). Each call of :meth:`BaselineController.step`
is one DISCON call with elapsed time ``dt``, evaluated in this order:

1. Generator-speed filter: single pole, ω_f ← (1−α)·ω + α·ω_f, α = exp(−dt·ω_c), ω_c = CornerFreq.
2. Generator torque from the filtered speed and the *previous* pitch command:
   region 3 if ω_f ≥ VS_RtGnSp or θ_prev ≥ VS_Rgn3MP; otherwise region 1 (ω_f ≤ VS_CtInSp, zero torque),
   1½ (ω_f < VS_Rgn2Sp, VS_Slope15·(ω_f − VS_CtInSp)), 2 (ω_f < VS_TrGnSp, VS_Rgn2K·ω_f²) or
   2½ (VS_Slope25·(ω_f − VS_SySp)). The result is capped at VS_MaxTq, then rate-limited to ±VS_MaxRat.
   Region-3 law ``constant_power`` (onshore DISCON) is VS_RtPwr/ω_f, with
   VS_Slope25 = (VS_RtPwr/VS_RtGnSp)/(VS_RtGnSp − VS_SySp). ``constant_torque`` (DISCON-OC3) is
   VS_RtPwr/PC_RefSpd, and VS_Slope25 uses PC_RefSpd in place of the first VS_RtGnSp. In both cases
   VS_SySp = VS_RtGnSp/(1 + VS_SlPc/100), and VS_TrGnSp is the root of VS_Rgn2K·ω² = VS_Slope25·(ω − VS_SySp).
3. Pitch: GK = 1/(1 + θ_prev/PC_KK). The integral of the speed error is saturated to
   [PC_MinPit, PC_MaxPit]/(GK·K_I) (DISCON's anti-windup), and θ = GK·(K_P·e + K_I·∫e) is clipped to the pitch
   limits. Its change from the previous command (``pitch_rate_reference: command``, as DISCON does) or from
   the measured pitch (``measured``, as ROSCO does) is limited to ±PC_MaxRat·dt, and the result is clipped
   to the limits again.

Differences from the Fortran, all on purpose:

* double precision instead of REAL(4);
* a fixed sample time ``dt`` instead of elapsed time from avrSWAP (the plant calls every dt);
* constant-power torque for ω_f ≤ VS_RtPwr/VS_MaxTq returns VS_MaxTq without dividing. This matches
  DISCON for ω_f > 0 and avoids a division by zero.

Gain scheduling, small-signal view: DISCON multiplies the *stored* integral by the current GK. Linearised about a
steady pitch θ0 (zero speed error, integral KI·∫e = θ0/GK(θ0)), the pitch therefore responds to the PI terms with
1/(1 + 2·θ0/θ_K), not with GK(θ0) = 1/(1 + θ0/θ_K) (see :meth:`BaselineController.small_signal_gain_factor`).
With ∂P/∂θ ∝ (1 + θ/θ_K), the rigid-drivetrain loop at θ0 thus has ω_n·√((1+x)/(1+2x)) and ζ·√((1+x)/(1+2x)),
x = θ0/θ_K. For the OC3 gains at 16 m/s (θ0 ≈ 0.21 rad) that is 0.155 rad/s and 0.545, not 0.2 and 0.7. A
linearisation of this controller has to keep the ∂GK/∂θ term.

Gain notation and dimension check (Sandner et al. 2014, eq. 14)::

    (θ − θ0) = kp·f_gain/i_gear · Δφ̇ + kp·f_gain/(i_gear·Ti) · Δφ

Here φ̇ is the ROTOR speed (rad/s) and i_gear = 1/97 is the Stuttgart ratio of rotor to generator speed.
So kp/i_gear·Δφ̇ = kp·97·ΔΩ_rotor = kp·Δω_gen, and [kp] = rad/(rad/s) = s. kp is therefore the gain on
the generator-speed error, identical to DISCON's PC_KP (unit s). In the same way,
kp/(i_gear·Ti)·Δφ = (kp/Ti)·Δφ_gen, which makes KI = kp/Ti dimensionless (rad of pitch per rad of generator
azimuth), as PC_KI in DISCON.
The OC3 values check out: kp = 0.006275604 s and Ti = 7.0 s give KI = 0.00089651, i.e. DISCON-OC3's
PC_KI = 0.0008965149. (With the other gear convention, i = 97 = generator/rotor, kp would be 97² times KP.)
"""
from __future__ import annotations

import copy
import math
import os
from dataclasses import dataclass, replace
from typing import Any, Mapping

import numba
import numpy as np

from fwt_config.schema import ConfigError, Field, check_value, load_yaml, validate

from .gains import kp_ki_to_kp_ti, kp_ti_to_kp_ki

__all__ = ['Measurement', 'Command', 'BaselineParams', 'BaselineController', 'load_controller_params',
           'CONTROLLER_SPEC', 'GAIN_SPEC']


@dataclass(frozen=True)
class Measurement:
    """What a controller sees each sample."""

    time: float                   # s
    gen_speed: float              # generator (HSS) speed, rad/s
    pitch: float                  # measured collective blade pitch, rad
    nacelle_velocity: float = 0.0  # nacelle fore-aft velocity, m/s (x downwind)


@dataclass(frozen=True)
class Command:
    """Controller output for one sample."""

    pitch: float       # collective blade pitch demand, rad
    gen_torque: float  # generator torque demand on the HSS, N·m


# ---------------------------------------------------------------------------------------------------------------
# Parameter file spec. Ranges are physical plausibility bounds for multi-MW geared or direct-drive turbines, not
# NREL 5-MW values; DISCON's own consistency checks follow in _cross_check.

GAIN_SPEC = {
    'kp': Field('float', 0.0, 10.0, 's', 'proportional gain on generator-speed error (paper notation)', lo_open=True),
    'Ti': Field('float', 0.1, 1000.0, 's', 'integral time constant (paper notation)'),
    'KP': Field('float', 0.0, 10.0, 's', 'proportional gain at zero pitch, PC_KP'),
    'KI': Field('float', 0.0, 100.0, '', 'integral gain at zero pitch, PC_KI (dimensionless)', lo_open=True),
}
_GAIN_PAIRS = (('kp', 'Ti'), ('KP', 'KI'))


def _validate_gains(value: Any, source: str, key: str, base_dir: str = '.') -> dict:
    """``gains:`` holds exactly one complete pair, {kp, Ti} or {KP, KI}; returns {'KP', 'KI', 'notation'}."""
    if not isinstance(value, Mapping):
        got = 'nothing' if value is None else type(value).__name__
        raise ConfigError(f"{source}: key '{key}': expected a mapping with either {{kp, Ti}} (s, s) or "
                          f"{{KP, KI}} (s, -), got {got}")
    unknown = sorted(set(value) - set(GAIN_SPEC))
    if unknown:
        raise ConfigError(f"{source}: key '{key}.{unknown[0]}': unknown key; accepted keys here: kp, Ti (paper) "
                          f"or KP, KI (DISCON), one pair only")
    present = [pair for pair in _GAIN_PAIRS if any(k in value for k in pair)]
    if len(present) != 1 or not all(k in value for k in present[0]):
        have = ', '.join(sorted(value)) or 'none'
        raise ConfigError(f"{source}: key '{key}': give exactly one complete pair, either kp and Ti (s, s) or "
                          f"KP and KI (s, -); got {have}")
    a, b = present[0]
    va = check_value(source, f'{key}.{a}', value[a], GAIN_SPEC[a])
    vb = check_value(source, f'{key}.{b}', value[b], GAIN_SPEC[b])
    if a == 'kp':
        KP, KI = kp_ti_to_kp_ki(va, vb)
        return {'KP': KP, 'KI': KI, 'notation': 'kp_Ti', 'kp': va, 'Ti': vb}
    return {'KP': va, 'KI': vb, 'notation': 'KP_KI'}


CONTROLLER_SPEC = {
    'name': Field('str', doc='short name of the controller set', default='controller'),
    'description': Field('str', doc='free text', default=''),
    'dt': Field('float', 1e-4, 1.0, 's', 'controller sample time'),
    'gearbox_ratio': Field('float', 1.0, 1000.0, '', 'generator/rotor speed ratio N'),
    'region3_law': Field('choice', choices=('constant_torque', 'constant_power'), doc='above-rated torque law'),
    'pitch_rate_reference': Field('choice', choices=('command', 'measured'), default='command',
                                  doc='pitch the rate limit is applied against (DISCON: command)'),
    'CornerFreq': Field('float', 0.0, 100.0, 'rad/s', 'generator-speed low-pass corner', lo_open=True),
    'VS_CtInSp': Field('float', 0.0, 1000.0, 'rad/s', 'region 1 / 1.5 boundary'),
    'VS_Rgn2Sp': Field('float', 0.0, 1000.0, 'rad/s', 'region 1.5 / 2 boundary', lo_open=True),
    'VS_RtGnSp': Field('float', 0.0, 1000.0, 'rad/s', 'region 2.5 / 3 boundary', lo_open=True),
    'VS_Rgn2K': Field('float', 0.0, 1e9, 'N*m/(rad/s)^2', 'region-2 torque constant'),
    'VS_SlPc': Field('float', 0.0, 100.0, '%', 'region-2.5 generator slip', lo_open=True),
    'VS_RtPwr': Field('float', 0.0, 1e8, 'W', 'rated mechanical power', lo_open=True),
    'VS_MaxTq': Field('float', 0.0, 1e9, 'N*m', 'maximum generator torque', lo_open=True),
    'VS_MaxRat': Field('float', 0.0, 1e9, 'N*m/s', 'maximum generator torque rate', lo_open=True),
    'VS_Rgn3MP': Field('float', 0.0, 0.5, 'rad', 'pitch above which region 3 is forced'),
    'PC_RefSpd': Field('float', 0.0, 1000.0, 'rad/s', 'reference generator speed', lo_open=True),
    'PC_KK': Field('float', 0.0, 2.0, 'rad', 'gain-scheduling corner pitch', lo_open=True),
    'PC_MinPit': Field('float', -0.1745, 0.5, 'rad', 'minimum pitch'),
    'PC_MaxPit': Field('float', 0.0, 1.5708, 'rad', 'maximum pitch', lo_open=True),
    'PC_MaxRat': Field('float', 0.0, 1.0, 'rad/s', 'maximum pitch rate', lo_open=True),
    'gains': _validate_gains,
    'k_nv': Field('float', -1.0, 1.0, 'rad/(m/s)', 'nacelle-velocity feedback gain (NacelleFeedbackController)',
                  default=0.0265),
}

# YAML key -> BaselineParams field
_KEY_TO_FIELD = {
    'name': 'name', 'dt': 'dt', 'gearbox_ratio': 'gearbox_ratio', 'region3_law': 'region3_law',
    'pitch_rate_reference': 'pitch_rate_reference', 'CornerFreq': 'corner_freq',
    'VS_CtInSp': 'cut_in_speed', 'VS_Rgn2Sp': 'region2_speed', 'VS_RtGnSp': 'vs_rated_speed',
    'VS_Rgn2K': 'region2_k', 'VS_SlPc': 'slip_percent', 'VS_RtPwr': 'rated_power', 'VS_MaxTq': 'max_torque',
    'VS_MaxRat': 'max_torque_rate', 'VS_Rgn3MP': 'region3_min_pitch', 'PC_RefSpd': 'rated_gen_speed',
    'PC_KK': 'gain_corner_pitch', 'PC_MinPit': 'min_pitch', 'PC_MaxPit': 'max_pitch',
    'PC_MaxRat': 'max_pitch_rate', 'k_nv': 'k_nv',
}


def _slope25(d: Mapping) -> float:
    rated_trq_num = d['VS_RtPwr'] / (d['PC_RefSpd'] if d['region3_law'] == 'constant_torque' else d['VS_RtGnSp'])
    sysp = d['VS_RtGnSp'] / (1.0 + 0.01 * d['VS_SlPc'])
    return rated_trq_num / (d['VS_RtGnSp'] - sysp)


def _cross_check(d: Mapping, source: str) -> None:
    """DISCON's initialisation checks (aviFAIL = -1 there), as ConfigErrors naming the keys involved."""
    def fail(keys, msg):
        names = ', '.join(f"'{k}'" for k in keys)
        raise ConfigError(f'{source}: keys {names}: {msg}')

    if d['VS_Rgn2Sp'] <= d['VS_CtInSp']:
        fail(('VS_Rgn2Sp', 'VS_CtInSp'), f"VS_Rgn2Sp ({d['VS_Rgn2Sp']:g} rad/s) must be greater than "
                                         f"VS_CtInSp ({d['VS_CtInSp']:g} rad/s)")
    if d['PC_MinPit'] >= d['PC_MaxPit']:
        fail(('PC_MinPit', 'PC_MaxPit'), f"PC_MinPit ({d['PC_MinPit']:g} rad) must be less than "
                                         f"PC_MaxPit ({d['PC_MaxPit']:g} rad)")
    if d['PC_MinPit'] <= -0.5 * d['PC_KK']:
        # GK = 1/(1 + θ/PC_KK) must stay positive and bounded (≤ 2) over the whole pitch range.
        fail(('PC_MinPit', 'PC_KK'), f"PC_MinPit ({d['PC_MinPit']:g} rad) must be greater than -PC_KK/2 "
                                     f"({-0.5 * d['PC_KK']:g} rad) so that GK stays in (0, 2]")
    rt_trq = d['VS_RtPwr'] / d['VS_RtGnSp']
    if d['VS_Rgn2K'] * d['VS_RtGnSp'] ** 2 > rt_trq:
        fail(('VS_Rgn2K', 'VS_RtGnSp', 'VS_RtPwr'),
             f"VS_Rgn2K*VS_RtGnSp^2 ({d['VS_Rgn2K'] * d['VS_RtGnSp'] ** 2:g} N*m) must not be greater than "
             f"VS_RtPwr/VS_RtGnSp ({rt_trq:g} N*m)")
    if d['VS_MaxTq'] < rt_trq:
        fail(('VS_MaxTq', 'VS_RtPwr', 'VS_RtGnSp'),
             f"VS_MaxTq ({d['VS_MaxTq']:g} N*m) must not be less than VS_RtPwr/VS_RtGnSp ({rt_trq:g} N*m)")
    if d['VS_Rgn2K'] > 0.0:
        s25 = _slope25(d)
        sysp = d['VS_RtGnSp'] / (1.0 + 0.01 * d['VS_SlPc'])
        disc = s25 * (s25 - 4.0 * d['VS_Rgn2K'] * sysp)
        if disc < 0.0:
            fail(('VS_Rgn2K', 'VS_SlPc', 'VS_RtGnSp'),
                 'the region-2 parabola and the region-2.5 line do not intersect (VS_TrGnSp undefined); '
                 'lower VS_Rgn2K or raise VS_SlPc')
        trgnsp = (s25 - math.sqrt(disc)) / (2.0 * d['VS_Rgn2K'])
    else:
        trgnsp = d['VS_RtGnSp'] / (1.0 + 0.01 * d['VS_SlPc'])
    if trgnsp < d['VS_Rgn2Sp']:
        fail(('VS_Rgn2Sp', 'VS_RtGnSp', 'VS_SlPc'),
             f'VS_TrGnSp ({trgnsp:g} rad/s, derived) must not be less than VS_Rgn2Sp ({d["VS_Rgn2Sp"]:g} rad/s)')


@dataclass(frozen=True)
class BaselineParams:
    """Every constant of the baseline controller, SI. DISCON names in brackets.

    Build with :meth:`from_dict` or :func:`load_controller_params`; both validate ranges and DISCON's checks.
    """

    dt: float                   # controller sample time, s
    gearbox_ratio: float        # N = ω_gen/Ω_rotor, - ([ED-OC3] GBRatio)
    region3_law: str            # 'constant_torque' (DISCON-OC3) or 'constant_power' (DISCON)
    pitch_rate_reference: str   # 'command' (DISCON) or 'measured' (ROSCO)
    corner_freq: float          # generator-speed filter corner, rad/s [CornerFreq]
    cut_in_speed: float         # region 1 / 1½ boundary, rad/s [VS_CtInSp]
    region2_speed: float        # region 1½ / 2 boundary, rad/s [VS_Rgn2Sp]
    vs_rated_speed: float       # region 2½ / 3 boundary, rad/s [VS_RtGnSp]
    region2_k: float            # region-2 torque constant, N·m/(rad/s)² [VS_Rgn2K]
    slip_percent: float         # region-2½ slip, % [VS_SlPc]
    rated_power: float          # rated mechanical power, W [VS_RtPwr]
    max_torque: float           # maximum generator torque, N·m [VS_MaxTq]
    max_torque_rate: float      # maximum torque rate, N·m/s [VS_MaxRat]
    region3_min_pitch: float    # pitch that forces region 3, rad [VS_Rgn3MP]
    rated_gen_speed: float      # reference generator speed, rad/s [PC_RefSpd]
    KP: float                   # proportional gain at zero pitch, s [PC_KP]
    KI: float                   # integral gain at zero pitch, - [PC_KI]
    gain_corner_pitch: float    # gain-scheduling corner θ_K, rad [PC_KK]
    min_pitch: float            # rad [PC_MinPit]
    max_pitch: float            # rad [PC_MaxPit]
    max_pitch_rate: float       # rad/s [PC_MaxRat]
    k_nv: float = 0.0265        # nacelle-velocity feedback gain, rad/(m/s) (NacelleFeedbackController only)
    name: str = 'controller'
    source: str = '<dict>'      # file the values came from, for messages and logs

    # -- derived constants (DISCON computes them on the first call) --
    @property
    def Ti(self) -> float:
        """Integral time constant KP/KI, s (paper notation)."""
        return self.KP / self.KI

    @property
    def sync_speed(self) -> float:
        """Synchronous speed of the region-2½ induction-generator line, rad/s [VS_SySp]."""
        return self.vs_rated_speed / (1.0 + 0.01 * self.slip_percent)

    @property
    def slope15(self) -> float:
        """Region-1½ torque slope, N·m/(rad/s) [VS_Slope15]."""
        return self.region2_k * self.region2_speed ** 2 / (self.region2_speed - self.cut_in_speed)

    @property
    def slope25(self) -> float:
        """Region-2½ torque slope, N·m/(rad/s) [VS_Slope25]; uses PC_RefSpd for constant_torque (DISCON-OC3)."""
        num = self.rated_power / (self.rated_gen_speed if self.region3_law == 'constant_torque'
                                  else self.vs_rated_speed)
        return num / (self.vs_rated_speed - self.sync_speed)

    @property
    def transition_speed(self) -> float:
        """Region 2 / 2½ boundary, rad/s [VS_TrGnSp]."""
        if self.region2_k == 0.0:
            return self.sync_speed
        s = self.slope25
        return (s - math.sqrt(s * (s - 4.0 * self.region2_k * self.sync_speed))) / (2.0 * self.region2_k)

    @property
    def rated_torque(self) -> float:
        """Generator torque at rated speed in region 3, VS_RtPwr/PC_RefSpd, N·m (same for both laws)."""
        return self.rated_power / self.rated_gen_speed

    # -- construction --
    @classmethod
    def from_dict(cls, data: Mapping | None, source: str = '<dict>') -> 'BaselineParams':
        """Validate a dict shaped like the YAML files (DISCON keys plus ``gains:``) and build the params."""
        d = validate(data, CONTROLLER_SPEC, source)
        _cross_check(d, source)
        kw = {_KEY_TO_FIELD[k]: v for k, v in d.items() if k in _KEY_TO_FIELD}
        kw['KP'] = d['gains']['KP']
        kw['KI'] = d['gains']['KI']
        return cls(source=source, **kw)

    def to_dict(self) -> dict:
        """YAML-shaped dict (DISCON keys, gains as KP/KI) that :meth:`from_dict` accepts again."""
        out = {k: getattr(self, f) for k, f in _KEY_TO_FIELD.items()}
        out['gains'] = {'KP': self.KP, 'KI': self.KI}
        return out


_PAPER_KEYS = frozenset(('kp', 'Ti'))
_DISCON_KEYS = frozenset(('KP', 'KI'))


def _apply_overrides(data: Any, overrides: Mapping, path: str, source: str) -> dict:
    if data is None:
        data = {}
    if not isinstance(data, Mapping):
        raise ConfigError(f"{path}: key '<top level>': expected a mapping, got {type(data).__name__}")
    out = dict(data)
    gain_over = {k: v for k, v in overrides.items() if k in _PAPER_KEYS or k in _DISCON_KEYS}
    for k, v in overrides.items():
        if k not in gain_over:
            out[k] = v   # unknown keys are reported by validate() with the accepted list
    if gain_over:
        keys = set(gain_over)
        if keys <= _PAPER_KEYS:
            target = ('kp', 'Ti')
        elif keys <= _DISCON_KEYS:
            target = ('KP', 'KI')
        else:
            raise ConfigError(f"{source}: key 'gains': overrides mix notations ({', '.join(sorted(keys))}); "
                              f"give kp and/or Ti (s, s) or KP and/or KI (s, -)")
        if keys == set(target):
            out['gains'] = dict(gain_over)
        else:
            # A single override keeps the other member of its own pair: kp alone keeps Ti, KP alone keeps KI.
            base = _validate_gains(out.get('gains'), path, 'gains')
            if target[0] == 'kp':
                kp, Ti = kp_ki_to_kp_ti(base['KP'], base['KI'])
                merged = {'kp': kp, 'Ti': Ti}
            else:
                merged = {'KP': base['KP'], 'KI': base['KI']}
            merged.update(gain_over)
            out['gains'] = merged
    return out


_FILES: dict = {}   # path -> ((mtime_ns, size), parsed mapping): a sweep builds thousands of controllers


def _read_file(path: str):
    """The parsed YAML of a controller file, read once per process while the file is unchanged (a fresh copy)."""
    try:
        st = os.stat(path)
    except OSError:
        return load_yaml(path)            # the ConfigError naming the file
    stamp = (st.st_mtime_ns, st.st_size)
    hit = _FILES.get(path)
    if hit is None or hit[0] != stamp:
        hit = _FILES[path] = (stamp, load_yaml(path))
    return copy.deepcopy(hit[1])


def load_controller_params(path: str, overrides: Mapping | None = None,
                           override_source: str | None = None) -> BaselineParams:
    """Load a controller YAML file (config/controller/*.yaml) and validate it.

    overrides: top-level keys replacing the file's values, validated with the same ranges, e.g.
    ``{'dt': 0.1}``, ``{'kp': 0.01, 'Ti': 20.0}``, ``{'KP': .., 'KI': ..}`` or ``{'k_nv': 0.0}``.
    A complete gain pair replaces the file's ``gains:`` block. A single gain keeps the other member of
    its own pair, taken from the file: ``{'Ti': 20.0}`` keeps kp, and ``{'KI': ..}`` keeps KP.
    Errors raise ConfigError naming the file, the key and the accepted range; errors in the overrides
    name ``override_source`` (e.g. the scenario that overrides the file) instead of the file.
    """
    data = _read_file(path)
    params = BaselineParams.from_dict(data, path)   # the file itself must be valid, whatever overrides it
    if not overrides:
        return params
    source = override_source or f"{path} (with overrides {', '.join(sorted(overrides))})"
    return BaselineParams.from_dict(_apply_overrides(data, overrides, path, source), source)


# ---------------------------------------------------------------------------------------------------------------
# The controller step as a compiled kernel over two small arrays. It is the ONLY implementation of the control law:
# BaselineController.step (the controller node, the step-at-a-time simulation) calls it from Python, and the
# compiled closed loop of the studies (fwt_compose.closed_loop) calls it from compiled code, so both compute the same
# bits by construction. fastmath stays off (IEEE order of operations, no fused multiply-add).

#: Index of each constant in the kernel's constants array (BaselineController.kernel_constants).
C_ONE_MINUS_ALPHA, C_CTINSP, C_RGN2SP, C_TRGNSP, C_RTGNSP, C_SYSP, C_SLOPE15, C_SLOPE25, C_K2, C_RTPWR, \
    C_CONST_TORQUE, C_RT_TRQ, C_MAXTQ, C_DTRQ_MAX, C_RGN3MP, C_REF, C_KP, C_KI, C_KK, C_PMIN, C_PMAX, \
    C_DPITCH_MAX, C_RATE_VS_MEASURED, C_KNV, C_DT = range(25)
N_CONSTANTS = 25
#: Index of each entry of the kernel's state array (BaselineController.kernel_state).
S_WF, S_INT, S_PITCH, S_TRQ = range(4)
N_STATES = 4


@numba.njit(cache=True)
def torque_law(c, wf, p_prev):
    """Generator torque (N·m) of the DISCON law at filtered speed wf (rad/s) and previous pitch command p_prev (rad),
    capped at VS_MaxTq; no rate limit. c: the constants array."""
    if wf >= c[C_RTGNSP] or p_prev >= c[C_RGN3MP]:
        if c[C_CONST_TORQUE] != 0.0:
            trq = c[C_RT_TRQ]
        elif wf * c[C_MAXTQ] <= c[C_RTPWR]:
            return c[C_MAXTQ]
        else:
            trq = c[C_RTPWR] / wf
    elif wf <= c[C_CTINSP]:
        trq = 0.0
    elif wf < c[C_RGN2SP]:
        trq = c[C_SLOPE15] * (wf - c[C_CTINSP])
    elif wf < c[C_TRGNSP]:
        trq = c[C_K2] * wf * wf
    else:
        trq = c[C_SLOPE25] * (wf - c[C_SYSP])
    return trq if trq < c[C_MAXTQ] else c[C_MAXTQ]


@numba.njit(cache=True)
def controller_step(c, s, gen_speed, pitch_measured, nacelle_velocity):
    """One DISCON call of dt seconds (the steps of the module docstring); returns (pitch rad, torque N·m).

    c: constants array (C_* indices), s: state array (S_* indices), updated in place.
    gen_speed: measured generator speed, rad/s; pitch_measured: measured blade pitch, rad;
    nacelle_velocity: fore-aft nacelle velocity, m/s (used only if C_KNV is non-zero).
    """
    wf = s[S_WF]
    wf += c[C_ONE_MINUS_ALPHA] * (gen_speed - wf)
    s[S_WF] = wf
    p_prev = s[S_PITCH]

    # --- generator torque (uses the previous pitch command, as DISCON) ---
    trq = torque_law(c, wf, p_prev)
    last = s[S_TRQ]
    lim = c[C_DTRQ_MAX]
    if trq - last > lim:
        trq = last + lim
    elif last - trq > lim:
        trq = last - lim
    s[S_TRQ] = trq

    # --- collective pitch ---
    gk = 1.0 / (1.0 + p_prev / c[C_KK])
    ki = c[C_KI]
    err = wf - c[C_REF]
    integ = s[S_INT] + err * c[C_DT]
    gki = gk * ki
    lo = c[C_PMIN] / gki
    hi = c[C_PMAX] / gki
    if integ < lo:
        integ = lo
    elif integ > hi:
        integ = hi
    s[S_INT] = integ
    cmd = gk * c[C_KP] * err + gki * integ
    if c[C_KNV] != 0.0:
        cmd += c[C_KNV] * nacelle_velocity
    pmin = c[C_PMIN]
    pmax = c[C_PMAX]
    if cmd < pmin:
        cmd = pmin
    elif cmd > pmax:
        cmd = pmax
    ref = pitch_measured if c[C_RATE_VS_MEASURED] != 0.0 else p_prev
    dmax = c[C_DPITCH_MAX]
    if cmd - ref > dmax:
        cmd = ref + dmax
    elif ref - cmd > dmax:
        cmd = ref - dmax
    if cmd < pmin:
        cmd = pmin
    elif cmd > pmax:
        cmd = pmax
    s[S_PITCH] = cmd
    return cmd, trq


class BaselineController:
    """DISCON torque and collective-pitch controller, one :meth:`step` per sample of ``dt`` seconds.

    Start it with :meth:`reset`. If :meth:`step` is called first, the controller initialises itself from
    that first measurement, as DISCON does on its first call: the filter starts at the measured speed, the
    last pitch command at the measured pitch, the integrator so that the pitch stays where it is, and the
    last torque at the torque law's value.

    The law itself is the compiled :func:`controller_step`, over :attr:`kernel_constants` and the live
    :attr:`kernel_state`; the compiled closed loop (fwt_compose.closed_loop) advances the same state array.
    """

    # The nacelle-velocity gain lives here as zero so that NacelleFeedbackController reuses step() unchanged.
    _k_nv_active = False

    def __init__(self, params: BaselineParams, dt: float | None = None):
        if dt is not None:
            dt = check_value('BaselineController', 'dt', dt, CONTROLLER_SPEC['dt'])
            params = replace(params, dt=dt)
        self.params = params
        p = params
        self._dt = p.dt
        self._kk = p.gain_corner_pitch
        self._ki = p.KI
        self._knv = p.k_nv if self._k_nv_active else 0.0
        c = np.empty(N_CONSTANTS)
        c[C_ONE_MINUS_ALPHA] = 1.0 - math.exp(-p.dt * p.corner_freq)
        c[C_CTINSP] = p.cut_in_speed
        c[C_RGN2SP] = p.region2_speed
        c[C_TRGNSP] = p.transition_speed
        c[C_RTGNSP] = p.vs_rated_speed
        c[C_SYSP] = p.sync_speed
        c[C_SLOPE15] = p.slope15
        c[C_SLOPE25] = p.slope25
        c[C_K2] = p.region2_k
        c[C_RTPWR] = p.rated_power
        c[C_CONST_TORQUE] = 1.0 if p.region3_law == 'constant_torque' else 0.0
        c[C_RT_TRQ] = p.rated_torque
        c[C_MAXTQ] = p.max_torque
        c[C_DTRQ_MAX] = p.max_torque_rate * p.dt
        c[C_RGN3MP] = p.region3_min_pitch
        c[C_REF] = p.rated_gen_speed
        c[C_KP] = p.KP
        c[C_KI] = p.KI
        c[C_KK] = p.gain_corner_pitch
        c[C_PMIN] = p.min_pitch
        c[C_PMAX] = p.max_pitch
        c[C_DPITCH_MAX] = p.max_pitch_rate * p.dt
        c[C_RATE_VS_MEASURED] = 1.0 if p.pitch_rate_reference == 'measured' else 0.0
        c[C_KNV] = self._knv
        c[C_DT] = p.dt
        c.setflags(write=False)
        self._c = c
        self._s = np.array([p.rated_gen_speed, 0.0, p.min_pitch, 0.0])
        self._ready = False

    @property
    def dt(self) -> float:
        """Sample time, s."""
        return self._dt

    @property
    def kernel_constants(self) -> np.ndarray:
        """The constants array of :func:`controller_step` (read-only; C_* indices)."""
        return self._c

    @property
    def kernel_state(self) -> np.ndarray:
        """The live state array of :func:`controller_step` (S_* indices): the compiled closed loop advances it in
        place, so that this object afterwards holds the state the loop ended with."""
        return self._s

    def gain_factor(self, pitch: float) -> float:
        """Gain-scheduling factor GK = 1/(1 + θ/θ_K), -; pitch in rad."""
        return 1.0 / (1.0 + pitch / self._kk)

    def small_signal_gain_factor(self, pitch: float) -> float:
        """Low-frequency sensitivity of the pitch command to the PI sum K_P·e + K_I·∫e, -, at a steady pitch (rad).

        θ = GK(θ_prev)·(K_P·e + K_I·∫e), with K_I·∫e = θ0/GK(θ0) at steady state. The result is
        1/(1 + 2·θ0/θ_K), the GK(θ0) = 1/(1 + θ0/θ_K) divided by (1 + GK·θ0/θ_K) from the ∂GK/∂θ term.
        Sample by sample the same term reads Δθ_k = GK·ΔS_k − x/(1+x)·Δθ_(k−1), x = θ0/θ_K, with S the PI sum:
        a mode that alternates in sign and shrinks by x/(1+x) each sample (0.65 at θ0 = 0.21 rad).
        """
        return 1.0 / (1.0 + 2.0 * pitch / self._kk)

    def steady_torque(self, gen_speed: float, pitch: float = 0.0) -> float:
        """Generator torque law (N·m, HSS) at a steady generator speed (rad/s): no filter, no rate limit.

        pitch (rad) stands for DISCON's previous pitch command: at or above VS_Rgn3MP it forces region 3.
        The default of 0 lets the speed alone pick the region.
        """
        return torque_law(self._c, float(gen_speed), float(pitch))

    def torque_region(self, gen_speed: float, pitch: float = 0.0) -> float:
        """DISCON torque region (1, 1.5, 2, 2.5 or 3) for a filtered speed (rad/s) and previous pitch (rad)."""
        c = self._c
        w = gen_speed
        if w >= c[C_RTGNSP] or pitch >= c[C_RGN3MP]:
            return 3.0
        if w <= c[C_CTINSP]:
            return 1.0
        if w < c[C_RGN2SP]:
            return 1.5
        if w < c[C_TRGNSP]:
            return 2.0
        return 2.5

    def reset(self, gen_speed: float, pitch: float, gen_torque: float) -> None:
        """Start in steady state. Units: generator speed in rad/s, pitch in rad, torque in N·m.

        The filter starts at gen_speed and the last pitch command at pitch. The integrator is set to
        pitch/(GK·K_I), so the PI output equals pitch while the speed error is zero (DISCON's
        initialisation). The last torque command is gen_torque.
        """
        s = self._s
        s[S_WF] = float(gen_speed)
        s[S_PITCH] = float(pitch)
        s[S_INT] = float(pitch) / (self.gain_factor(pitch) * self._ki)
        s[S_TRQ] = float(gen_torque)
        self._ready = True

    def retuned(self, params: BaselineParams) -> 'BaselineController':
        """A controller of the same kind with ``params`` (new gains K_P, K_I, k_nv, ...) that continues this
        one without a bump: the filter, last pitch and last torque are carried over, and the integrator is
        rescaled so that the PI sum K_P·e + K_I·∫e at the last filtered speed error e is the same with the
        new gains (bumpless transfer):  ∫e' = (K_P·e + K_I·∫e − K_P'·e) / K_I'.

        The next step's pitch then differs from the unchanged controller's only by
        GK·[(K_P' − K_P)·Δe + (K_I' − K_I)·e·dt], with Δe the change of the error over one step: a 0.4 %
        gain change moves the pitch by about 1e-6 rad instead of GK·ΔK_P·e (issue 20.2). Before the first
        step (not started) the new controller simply starts as this one would."""
        fresh = type(self)(params)
        if self._ready:
            s, c = self._s, self._c
            e = s[S_WF] - c[C_REF]
            pi_sum = c[C_KP] * e + c[C_KI] * s[S_INT]
            fs = fresh._s
            fs[:] = s
            fs[S_INT] = (pi_sum - fresh._c[C_KP] * e) / fresh._c[C_KI]
            fresh._ready = True
        return fresh

    def start(self, m: Measurement) -> None:
        """Initialise from the first measurement as DISCON's first call does, unless :meth:`reset` was called."""
        if not self._ready:
            self.reset(m.gen_speed, m.pitch, self.steady_torque(m.gen_speed, m.pitch))

    @property
    def state(self) -> tuple:
        """(filtered generator speed rad/s, integral of speed error rad, last pitch command rad,
        last torque command N·m)."""
        s = self._s
        return (float(s[S_WF]), float(s[S_INT]), float(s[S_PITCH]), float(s[S_TRQ]))

    def step(self, m: Measurement) -> Command:
        """Advance one sample of dt seconds and return the new pitch (rad) and generator torque (N·m) demands.

        ``m.time`` is not used: the controller assumes it is called every ``dt`` seconds.
        """
        if not self._ready:
            self.start(m)
        pitch, trq = controller_step(self._c, self._s, float(m.gen_speed), float(m.pitch),
                                     float(m.nacelle_velocity))
        return Command(pitch, trq)
