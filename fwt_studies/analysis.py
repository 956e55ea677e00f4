"""Offline analysis of fwt bags (no rclpy): statistics, spectra, plots, side-by-side comparison.

* :func:`statistics`: mean, std, min, max of every output channel;
* :func:`key_figures`: rotor-speed variance, tower-top displacement, platform pitch,
  blade pitch activity and tower-base moment in SI units;
* :func:`psd`: one-sided power spectral density by Welch's method (scipy.signal.welch,
  Hann window, 50 % overlap), density units (signal unit)^2/Hz;
* :func:`plot_time_series`, :func:`plot_psd`, :func:`plot_compare`: PNG files (Agg).
"""
from __future__ import annotations

import math

import numpy as np

from .plots import _plt, save_figure

#: channels shown in plots and the key-figure table
MAIN = ('wind', 'rotor_speed', 'blade_pitch', 'gen_power', 'thrust', 'pitch', 'tower_top', 'tower_base_moment')
#: fewest samples after --from that statistics (variance, spectra) are computed on
MIN_SAMPLES = 8

PSD_CHANNELS = ('rotor_speed', 'pitch', 'tower_top', 'blade_pitch', 'tower_base_moment')


def statistics(outputs: dict, t_from: float = 0.0) -> dict:
    """{channel: {'mean', 'std', 'min', 'max'}} over the samples from t >= t_from (s; SI units)."""
    out = {}
    sel = np.asarray(outputs['time']) >= t_from if 'time' in outputs else slice(None)
    for name, x in outputs.items():
        x = np.asarray(x, dtype=float)[sel]
        if name == 'time' or x.size == 0:
            continue
        out[name] = {'mean': float(np.mean(x)), 'std': float(np.std(x)), 'min': float(np.min(x)),
                     'max': float(np.max(x))}
    return out


def key_figures(outputs: dict, t_from: float = 0.0) -> dict:
    """Figures of merit from t >= t_from (s): rotor-speed variance (rad/s)^2, tower-top displacement
    (m: mean, std, max |x|), platform pitch std (rad), blade-pitch travel (rad), tower-base moment std (N m)."""
    t = np.asarray(outputs['time'])
    sel = t >= t_from
    if np.count_nonzero(sel) < MIN_SAMPLES:
        from fwt_config.schema import ConfigError
        last = f'{t[-1]:g} s' if t.size else 'no samples at all'
        raise ConfigError(f'--from {t_from:g} s: {int(np.count_nonzero(sel))} samples from that time on (the record '
                          f'ends at {last}); expected at least {MIN_SAMPLES} for statistics')

    def g(name):
        if name not in outputs:
            from fwt_config.schema import ConfigError
            raise ConfigError(f"/fwt/outputs has no '{name}' channel (it lists {', '.join(sorted(outputs))}); "
                              'not a bag of an fwt plant?')
        return np.asarray(outputs[name])[sel]
    w = g('rotor_speed')
    tt = g('tower_top')
    return {
        't_from': float(t[sel][0]), 't_to': float(t[sel][-1]), 'samples': int(sel.sum()),
        'rotor_speed_variance': float(np.var(w)),
        'rotor_speed_std': float(np.std(w)),
        'tower_top_mean': float(np.mean(tt)), 'tower_top_std': float(np.std(tt)),
        'tower_top_max_abs': float(np.max(np.abs(tt))),
        'platform_pitch_std': float(np.std(g('pitch'))),
        'blade_pitch_travel': float(np.sum(np.abs(np.diff(g('blade_pitch'))))),
        'tower_base_moment_std': float(np.std(g('tower_base_moment'))),
        # tower-base DEL (N m): rainflow, Woehler exponent 4, 1 Hz equivalent cycles (fwt_studies/fatigue.py)
        'tower_base_del': _del(g('tower_base_moment'), float(t[sel][-1] - t[sel][0])),
        'gen_power_mean': float(np.mean(g('gen_power'))),
    }


def _del(x, span: float) -> float:
    from .fatigue import damage_equivalent_load
    if x.size < 3 or span <= 0:
        return float('nan')
    return damage_equivalent_load(x, span)


def psd(t, x, nperseg_s: float = 200.0):
    """(f Hz, S (unit^2/Hz)) of x sampled at the times t (uniform), Welch with Hann segments of
    ``nperseg_s`` seconds (fewer if the record is shorter), mean removed."""
    from scipy.signal import welch
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.size < 8:
        raise ValueError('at least 8 samples are needed for a spectrum')
    dt = float(np.median(np.diff(t)))
    fs = 1.0 / dt
    nper = int(min(max(8, round(nperseg_s * fs)), x.size))
    f, s = welch(x - np.mean(x), fs=fs, window='hann', nperseg=nper, noverlap=nper // 2, detrend='constant')
    return f, s




_SCALE = {'rotor_speed': (30 / math.pi, 'rpm'), 'gen_speed': (30 / math.pi, 'rpm'),
          'blade_pitch': (180 / math.pi, 'deg'), 'pitch': (180 / math.pi, 'deg'),
          'gen_power': (1e-6, 'MW'), 'thrust': (1e-3, 'kN'), 'tower_base_moment': (1e-6, 'MN m')}


def _label(name, units):
    f, u = _SCALE.get(name, (1.0, units.get(name, '')))
    return f, f'{name} [{u}]'


def plot_time_series(runs: dict, path: str, units: dict, title: str = '') -> str:
    """runs: {label: outputs dict}; one panel per MAIN channel, every run overlaid."""
    plt = _plt()
    fig, axes = plt.subplots(len(MAIN), 1, figsize=(10, 2.0 * len(MAIN)), sharex=True)
    for ax, name in zip(axes, MAIN):
        f, lab = _label(name, units)
        for label, o in runs.items():
            if name in o:
                ax.plot(o['time'], np.asarray(o[name]) * f, lw=0.9, label=label)
        ax.set_ylabel(lab, fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8, loc='upper right')
    axes[-1].set_xlabel('time [s]')
    if title:
        fig.suptitle(title)
    return save_figure(fig, path, 90)


def plot_psd(runs: dict, path: str, units: dict, title: str = '', t_from: float = 0.0) -> str:
    plt = _plt()
    fig, axes = plt.subplots(len(PSD_CHANNELS), 1, figsize=(8, 2.2 * len(PSD_CHANNELS)), sharex=True)
    for ax, name in zip(axes, PSD_CHANNELS):
        for label, o in runs.items():
            t = np.asarray(o['time'])
            sel = t >= t_from
            if sel.sum() < 8:
                continue
            f, s = psd(t[sel], np.asarray(o[name])[sel])
            pos = s[1:] > 0
            if not pos.any():       # a constant signal (e.g. the wind of a constant-wind run): nothing to show
                ax.text(0.5, 0.5, f'{label}: constant, no spectrum', transform=ax.transAxes, ha='center',
                        va='center', fontsize=8)
                continue
            ax.semilogy(f[1:][pos], s[1:][pos], lw=0.9, label=label)
        ax.set_ylabel(f'{name}\n[({units.get(name, "")})²/Hz]', fontsize=8)
        ax.grid(True, which='both', alpha=0.3)
        ax.set_xlim(0, 0.5)
    if axes[0].get_legend_handles_labels()[0]:
        axes[0].legend(fontsize=8)
    axes[-1].set_xlabel('frequency [Hz]')
    if title:
        fig.suptitle(title)
    return save_figure(fig, path, 90)


#: relative difference of two sample intervals still taken as the same grid: bag stamps are whole
#: nanoseconds, so for control intervals >= 1 ms the stamps' quantization moves dt by <= 1e-6
SAME_DT_RTOL = 1e-6


def sample_interval(outputs: dict, label: str) -> float:
    """The control interval of a record, s: the median step of its 'time' channel (ConfigError naming
    ``label`` if it has fewer than two samples or its time does not increase)."""
    from fwt_config.schema import ConfigError
    t = np.asarray(outputs.get('time', ()), dtype=float)
    if t.size < 2:
        raise ConfigError(f'{label}: {t.size} output sample(s); expected at least 2 to know its time step')
    dt = float(np.median(np.diff(t)))
    if not (math.isfinite(dt) and dt > 0.0):
        raise ConfigError(f'{label}: its output time does not increase (median step {dt:g} s)')
    return dt


def check_same_grid(outputs_a: dict, outputs_b: dict, label_a: str, label_b: str) -> float:
    """The common control interval (s) of two records; ConfigError naming both if they differ.

    Two runs are compared sample by sample (the wind check) and by variances and spectra, which depend on
    the sampling: records on different grids are refused rather than resampled (interpolating one run
    onto the other's grid would change its variance and spectrum, so the comparison would not be exact)."""
    from fwt_config.schema import ConfigError
    da, db = sample_interval(outputs_a, label_a), sample_interval(outputs_b, label_b)
    if abs(da - db) > SAME_DT_RTOL * max(da, db):
        raise ConfigError(f'{label_a}: time step {da:.9g} s, {label_b}: time step {db:.9g} s: the two runs '
                          f'are on different grids; compare needs the same controller dt in both (within a '
                          f'relative {SAME_DT_RTOL:g}); rerun one with the other\'s dt')
    return da


def compare_table(figs_a: dict, figs_b: dict) -> list[tuple[str, float, float, float]]:
    """Rows (figure, A, B, B/A - 1) for the numeric key figures; B/A - 1 is 0 for equal values (also both
    zero) and NaN where it is undefined (A = 0 and B != 0, or a value missing or not finite)."""
    rows = []
    for k, a in figs_a.items():
        if k in ('t_from', 't_to', 'samples'):
            continue
        b = figs_b.get(k)
        if b is not None and a == b:
            rel = 0.0
        elif a not in (0.0, None) and b is not None:
            rel = b / a - 1.0
        else:
            rel = float('nan')
        rows.append((k, a, b, rel))
    return rows
