"""Extreme operating gust (EOG), IEC 61400-1 ed. 3 (section 6.3.2.2).

    V_gust = min{ 1.35 (V_e1 - V_hub) ; 3.3 sigma_1 / (1 + 0.1 D / Lambda_1) }
    V(t)   = V_hub - 0.37 V_gust sin(3 pi t / T) (1 - cos(2 pi t / T)),   0 <= t <= T = 10.5 s

with V_e1 = 0.8 V_e50 = 0.8 * 1.4 V_ref, V_ref = 50 / 42.5 / 37.5 m/s for turbine class
I / II / III, sigma_1 from the normal turbulence model and D the rotor diameter.
Source: /work/shared/reference/model_data.md section 5.2 (from ROSCO pyIECWind.EOG).
The shape dips to -0.268 V_gust at t = 0.234 T, peaks at +0.740 V_gust at T/2 and
dips again at 0.766 T.  Units: m/s, m, s.
"""
from __future__ import annotations

import numpy as np

from .turbulence import DEFAULT_HUB_HEIGHT, ntm_sigma, turbulence_scale

#: IEC reference wind speed V_ref (m/s) per turbine class.
V_REF = {'I': 50.0, 'II': 42.5, 'III': 37.5}
#: EOG duration T, s.
EOG_PERIOD = 10.5
DEFAULT_ROTOR_DIAMETER = 126.0   # m, NREL 5-MW


def v_ref(turbine_class: str) -> float:
    """Reference wind speed V_ref (m/s) of IEC turbine class 'I', 'II' or 'III'."""
    try:
        return V_REF[turbine_class]
    except KeyError:
        raise ValueError(f'unknown turbine class {turbine_class!r}; '
                         f'accepted: {", ".join(V_REF)}') from None


def v_e1(turbine_class: str) -> float:
    """Extreme 1-year wind speed at hub height V_e1 = 0.8 * 1.4 V_ref, m/s."""
    return 0.8 * 1.4 * v_ref(turbine_class)


def eog_amplitude(mean: float, turbulence_class: str, turbine_class: str,
                  rotor_diameter: float = DEFAULT_ROTOR_DIAMETER,
                  hub_height: float = DEFAULT_HUB_HEIGHT) -> float:
    """Gust magnitude V_gust (m/s) of the EOG at hub-height mean wind speed `mean` (m/s).

    Raises ValueError if `mean` exceeds V_e1, where the first bound turns negative and
    the EOG is not defined.
    """
    ve1 = v_e1(turbine_class)
    if mean > ve1:
        raise ValueError(f'mean wind speed {mean:g} m/s exceeds V_e1 = {ve1:g} m/s '
                         f'of turbine class {turbine_class}')
    sigma1 = ntm_sigma(mean, turbulence_class)
    lam = turbulence_scale(hub_height)
    return float(min(1.35 * (ve1 - mean), 3.3 * sigma1 / (1.0 + 0.1 * rotor_diameter / lam)))


def eog_shape(t, period: float = EOG_PERIOD) -> np.ndarray:
    """Normalised gust deviation (V(t) - V_hub) / V_gust (-) at times t (s) after gust start.

    Zero outside [0, period].
    """
    t = np.asarray(t, dtype=float)
    x = t / period
    inside = (x >= 0.0) & (x <= 1.0)
    shape = -0.37 * np.sin(3.0 * np.pi * x) * (1.0 - np.cos(2.0 * np.pi * x))
    return np.where(inside, shape, 0.0)


def eog(t, mean: float, turbulence_class: str, turbine_class: str,
        rotor_diameter: float = DEFAULT_ROTOR_DIAMETER,
        hub_height: float = DEFAULT_HUB_HEIGHT) -> np.ndarray:
    """Gust deviation V(t) - V_hub in m/s at times t (s) after gust start (zero outside [0, T])."""
    return eog_amplitude(mean, turbulence_class, turbine_class, rotor_diameter, hub_height) \
        * eog_shape(t)
