"""The analysis plots of `fwt analyze` / `fwt compare` on signals that are constant (a constant-wind run)."""
from __future__ import annotations

import warnings

import numpy as np

from fwt_studies.analysis import PSD_CHANNELS, plot_psd


def test_psd_of_a_constant_signal_is_said_not_warned(tmp_path):
    """A constant channel has an all-zero spectrum: the PSD plot says so in its panel instead of asking
    matplotlib for a log scale of nothing (which printed a UserWarning at the user)."""
    t = np.arange(0, 600.0, 0.05)
    run = {'time': t}
    for i, name in enumerate(PSD_CHANNELS):
        run[name] = np.full_like(t, 16.0) if i == 0 else np.sin(0.3 * t + i)
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        path = plot_psd({'a': run}, str(tmp_path / 'psd.png'), {})
    with open(path, 'rb') as fh:
        assert fh.read(8) == b'\x89PNG\r\n\x1a\n'
