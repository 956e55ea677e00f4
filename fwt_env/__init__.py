"""fwt_env: the environmental inputs: wind (steady, step, ramp, CSV, IEC turbulence, EOG, TurbSim) and
waves (JONSWAP irregular sea, regular Airy wave, still water).

numpy/scipy only. Imports only fwt_config: never the plant (fwt_sim), the controllers (fwt_controller) or
anything above them.
"""
from .gust import eog, eog_amplitude, eog_shape
from .turbulence import (generate, ntm_sigma, rotor_averaging_factor,
                         rotor_effective_spectrum)
from .turbsim import read_bts, rotor_average, write_bts
from .waves import (IrregularSea, LinearSea, NoWaves, RegularWave, WaveInput, default_gamma,
                    jonswap, wave_number, waves_from_config)
from .wind import (ConstantWind, CsvWind, GustWind, RampWind, StepWind, TabulatedWind,
                   TurbSimWind, TurbulentWind, WindInput, wind_from_config)

__all__ = [
    'WindInput', 'ConstantWind', 'StepWind', 'RampWind', 'CsvWind', 'TabulatedWind',
    'TurbulentWind', 'GustWind', 'TurbSimWind', 'wind_from_config',
    'generate', 'ntm_sigma', 'rotor_averaging_factor', 'rotor_effective_spectrum',
    'eog', 'eog_amplitude', 'eog_shape', 'read_bts', 'write_bts', 'rotor_average',
    'WaveInput', 'NoWaves', 'LinearSea', 'RegularWave', 'IrregularSea', 'jonswap',
    'default_gamma', 'wave_number', 'waves_from_config',
]
