"""The wind turbine: environment constants, rotor, RNA and tower parameters (config/turbine/*.yaml)."""
from __future__ import annotations

from dataclasses import dataclass

from .aero import RotorTable, read_rotor_table, refined
from fwt_config.schema import ConfigError, Field, load_validated, resolve_named
from .tower import TOWER_SPEC, TowerProperties, tower_properties

TURBINE_SPEC = {
    'environment': {
        'gravity': Field('float', 9.0, 10.5, 'm/s^2'),
        'air_density': Field('float', 0.5, 2.0, 'kg/m^3'),
        'water_density': Field('float', 900.0, 1100.0, 'kg/m^3'),
        'water_depth': Field('float', 5.0, 5000.0, 'm'),
    },
    'rotor': {
        'radius': Field('float', 1.0, 200.0, 'm'),
        'table': Field('path'),
        'drivetrain_inertia': Field('float', 1.0, 1e10, 'kg m^2', lo_open=True),
        'generator_inertia': Field('float', 0.0, 1e8, 'kg m^2'),
        'gearbox_ratio': Field('float', 1.0, 1000.0, '-'),
        'generator_efficiency': Field('float', 0.1, 1.0, '-', lo_open=True),
        'interpolation': Field('choice', choices=('linear', 'cubic'), default='linear'),
        'refine': Field('int', 1, 50, default=8),
    },
    'rna': {
        'mass': Field('float', 1.0, 1e7, 'kg'),
        'cm_x': Field('float', -50.0, 50.0, 'm'),
        'cm_z': Field('float', -50.0, 50.0, 'm'),
        'pitch_inertia': Field('float', 0.0, 1e10, 'kg m^2'),
        'roll_inertia': Field('float', 0.0, 1e10, 'kg m^2'),
        'yaw_inertia': Field('float', 0.0, 1e10, 'kg m^2'),
        'product_xz': Field('float', -1e10, 1e10, 'kg m^2'),
        'shaft_tilt': Field('float', -0.5, 0.5, 'rad'),
        'hub_x': Field('float', -50.0, 50.0, 'm'),
        'hub_z': Field('float', -50.0, 50.0, 'm'),
    },
    'tower': TOWER_SPEC,
}


@dataclass(frozen=True)
class Turbine:
    """A validated turbine definition (SI units)."""

    source: str
    env: dict
    rotor: dict
    rna: dict
    tower_cfg: dict
    tower: TowerProperties
    table: RotorTable

    @property
    def hub_height(self) -> float:
        """Hub height above MSL on an upright tower, m."""
        return self.tower_cfg['top_z'] + self.rna['hub_z']


def load_turbine(name_or_path: str = 'nrel5mw', interpolation: str | None = None) -> Turbine:
    """Load and validate a turbine file (a shipped name such as 'nrel5mw' or a path).

    interpolation: override of ``rotor.interpolation`` ('linear' or 'cubic').
    """
    path = resolve_named(name_or_path, 'turbine', 'turbine')
    cfg = load_validated(path, TURBINE_SPEC)
    if interpolation is not None:
        if interpolation not in ('linear', 'cubic'):
            raise ConfigError(f"rotor interpolation {interpolation!r}: expected 'linear' or 'cubic'")
        cfg['rotor']['interpolation'] = interpolation
    tw = cfg['tower']
    if tw['top_z'] <= tw['base_z']:
        raise ConfigError(f"{path}: key 'tower.top_z': {tw['top_z']:g} must be above "
                          f"tower.base_z = {tw['base_z']:g} m")
    for end in ('base', 'top'):
        if 2 * tw[f'{end}_thickness'] >= tw[f'{end}_diameter']:
            raise ConfigError(f"{path}: key 'tower.{end}_thickness': must be below half of "
                              f"tower.{end}_diameter = {tw[f'{end}_diameter'] / 2:g} m")
    rot = cfg['rotor']
    if rot['gearbox_ratio']**2 * rot['generator_inertia'] >= rot['drivetrain_inertia']:
        raise ConfigError(f"{path}: key 'rotor.generator_inertia': {rot['generator_inertia']:g} kg m^2 on the "
                          f"HSS is more than the whole drivetrain inertia {rot['drivetrain_inertia']:g} kg m^2 "
                          f"on the LSS allows (N^2 J_G < J, N = {rot['gearbox_ratio']:g})")
    table = read_rotor_table(cfg['rotor']['table'])
    if cfg['rotor']['interpolation'] == 'cubic':
        table = refined(table, cfg['rotor']['refine'])
    return Turbine(source=path, env=cfg['environment'], rotor=cfg['rotor'], rna=cfg['rna'],
                   tower_cfg=tw, tower=tower_properties(tw), table=table)
