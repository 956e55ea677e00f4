"""Model variants: the modelling choices that a study holds equal across the platforms it compares.

A scenario or study file selects them in one block, applied to every platform of the run at once::

    variant:
      model: 4dof            # the degrees of freedom of the equations of motion: 4dof (the paper's planar
                             # model: surge, pitch, tower fore-aft, rotor) or 9dof (the paper's full model:
                             # + sway, heave, roll, yaw, tower side-side)
      added_mass: platform   # 'platform': as each platform file says; 'strip_theory': strip theory with
                             # the platform's C_M for every platform; or the name of a published set in
                             # config/added_mass/ (e.g. 'table1', the paper's Table 1), for every platform

A platform's mooring model (``mooring.model`` of its file: linear or catenary, fwt_sim/mooring.py) is part of
the resolved variant as ``mooring: catenary`` (absent: linear), so that a study never compares a catenary
platform with a linear one.

The resolved variant of a model (:attr:`fwt_sim.model.Model.variant`) names what was really used, e.g.
``{'model': '4dof', 'added_mass': 'strip_theory'}``; results record it and their consumers compare it
(:func:`require_one_variant`), so that a comparison never mixes, say, Table 1 added mass on one spar
with strip theory on another.
"""
from __future__ import annotations

import os

from fwt_config.schema import ConfigError, Field, check_value, config_path, validate

MODELS = ('4dof', '9dof')
DEFAULT = {'model': '4dof', 'added_mass': 'platform'}


def added_mass_sets() -> list[str]:
    """Names of the published added-mass sets shipped in config/added_mass/."""
    d = config_path('added_mass')
    return sorted(f[:-5] for f in os.listdir(d) if f.endswith('.yaml')) if os.path.isdir(d) else []


def check_added_mass(value, source: str, key: str) -> str:
    choices = ('platform', 'strip_theory', *added_mass_sets())
    return check_value(source, key, value, Field('choice', choices=choices))


def validate_variant(value, source: str, key: str = 'variant', base_dir: str = '.') -> dict:
    """The ``variant:`` block of a scenario or study file, with defaults filled (a spec callable)."""
    out = validate(value, {'model': Field('choice', choices=MODELS, default=DEFAULT['model']),
                           'added_mass': Field('any', default=DEFAULT['added_mass'])},
                   source, key + '.', base_dir)
    out['added_mass'] = check_added_mass(out['added_mass'], source, key + '.added_mass')
    return out


def require_one_variant(variants: dict, what: str) -> dict:
    """The one resolved variant shared by ``variants`` ({platform name: variant dict}), or a ConfigError
    naming the platforms that differ."""
    items = list(variants.items())
    if not items:
        return {}
    ref_name, ref = items[0]
    for name, v in items[1:]:
        diff = sorted(k for k in set(ref) | set(v) if ref.get(k) != v.get(k))
        if diff:
            k = diff[0]
            raise ConfigError(f'{what}: the platforms use different model variants ({k}: {ref_name} has '
                              f'{ref.get(k)!r}, {name} has {v.get(k)!r}); a comparison needs one variant for '
                              f"all: set variant.{k} in the study file or give --{k.replace('_', '-')}")
    return dict(ref)
