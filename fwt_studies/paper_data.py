"""The paper's published numbers and statements, read from their one place, config/paper/sandner2014.yaml.

Every leaf there is {value, unit, where, status[, note]}: the value, where it stands in the paper, and
whether it is stated, read off a figure or inferred.  ``fwt paper``, ``fwt linearize`` and ``fwt
stability`` read them through this module.
"""
from __future__ import annotations

import functools

from fwt_config.schema import ConfigError, config_path, load_yaml

SPARS = ('spar1', 'spar2', 'spar3')


@functools.lru_cache(maxsize=4)
def _load(path: str) -> dict:
    raw = load_yaml(path)
    if not isinstance(raw, dict):
        raise ConfigError(f'{path}: expected a mapping of sections')
    for sec, items in raw.items():
        if sec in ('source', 'claims'):
            continue
        if not isinstance(items, dict):
            raise ConfigError(f"{path}: key '{sec}': expected a mapping of numbers")
        for k, leaf in items.items():
            if not isinstance(leaf, dict) or 'value' not in leaf or 'where' not in leaf:
                raise ConfigError(f"{path}: key '{sec}.{k}': expected {{value, unit, where, status}}")
            if leaf.get('status') not in ('stated', 'read', 'inferred'):
                raise ConfigError(f"{path}: key '{sec}.{k}.status': expected one of 'stated', 'read', "
                                  f"'inferred', got {leaf.get('status')!r}")
    for k, c in (raw.get('claims') or {}).items():
        if not isinstance(c, dict) or not {'where', 'text'} <= set(c):
            raise ConfigError(f"{path}: key 'claims.{k}': expected {{where, text}}")
    return raw


def paper(path: str | None = None) -> dict:
    """The whole file (sections of {value, unit, where, status} leaves, and ``claims``)."""
    return _load(path or config_path('paper', 'sandner2014.yaml'))


def value(section: str, key: str, spar: str | None = None):
    """One published value; for a per-spar list, the entry of ``spar`` ('spar1' .. 'spar3')."""
    leaf = paper()[section][key]
    v = leaf['value']
    if spar is not None and isinstance(v, list):
        return v[SPARS.index(spar)] if spar in SPARS else None
    return v


def leaf(section: str, key: str) -> dict:
    return paper()[section][key]


def linear_reference() -> dict:
    """The dict ``fwt linearize`` prints beside its modes: surge and tower ω, combi (ω, ζ) per spar."""
    t2 = paper()['table2']
    return {'surge_omega': value('linear', 'surge_omega'), 'tower_omega': value('linear', 'tower_omega'),
            'combi': {s: (t2['combi_omega']['value'][i], t2['combi_zeta']['value'][i])
                      for i, s in enumerate(SPARS)}}
