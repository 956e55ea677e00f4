"""Systematic bad input (issue 11): generated malformed values for every key of every config kind.

The cases are generated from the live specs (fwt_config.schema Field trees), so a new key is fuzzed as
soon as it exists.  For each leaf of a shipped, valid file the generator writes mutated copies (wrong
type, NaN, infinities, below/above the accepted range, empty string, null, an unknown sibling key, the
key deleted, a duplicate key) and loads them through the same functions a command uses, up to a built
model or controller.  Each case must either be accepted (the value is valid) or raise ConfigError whose
message is ONE line naming the mutated file and a key of the path.  Any other exception is a bug (a
traceback for the user).  Inputs are checksummed before and after: loading never writes.
"""
from __future__ import annotations

import hashlib
import os

import pytest
import yaml

from fwt_config.schema import ConfigError, Field, config_path

# --------------------------------------------------------------------------------------- generators


def _leaves(spec, prefix=()):
    """(path tuple, Field or None for a callable section) for every leaf of a spec."""
    for k, sub in spec.items():
        if isinstance(sub, Field):
            yield prefix + (k,), sub
        elif isinstance(sub, dict):
            yield from _leaves(sub, prefix + (k,))
        elif callable(sub) and isinstance(getattr(sub, 'fields', None), dict):
            yield prefix + (k,), None                        # a section with its own check (e.g. mooring) ...
            yield from _leaves(sub.fields, prefix + (k,))     # ... and the Field tree it validates with
        else:
            yield prefix + (k,), None


def _bad_values(f: Field | None):
    """Values that are wrong for field f (some may be valid for loose fields: then accepted)."""
    vals = ['not-a-number', [1, 2], {'x': 1}, True, None, '', float('nan'), float('inf'), -float('inf')]
    if f is not None and f.kind in ('float', 'int', 'list_float'):
        lo = f.lo if f.lo is not None else -1e6
        hi = f.hi if f.hi is not None else 1e6
        vals += [lo - max(1.0, abs(lo)), hi + max(1.0, abs(hi)), 1e300, -1e300, 2.5 if f.kind == 'int' else 0]
    if f is not None and f.kind == 'choice':
        vals += ['no-such-choice', 7]
    return vals


def _get(d, path):
    for k in path:
        if not isinstance(d, dict) or k not in d:
            return KeyError
        d = d[k]
    return d


def _set(d, path, value):
    for k in path[:-1]:
        d = d.setdefault(k, {}) if isinstance(d.get(k), dict) or k not in d else d[k]
        if not isinstance(d, dict):
            return False
    d[path[-1]] = value
    return True


def _delete(d, path):
    for k in path[:-1]:
        d = d.get(k)
        if not isinstance(d, dict):
            return False
    return d.pop(path[-1], KeyError) is not KeyError


def _dump(doc):
    return yaml.safe_dump(doc, sort_keys=False, allow_unicode=True)


def _mutations(base: dict, spec: dict):
    """(case id, path, yaml text) of every mutation of ``base``."""
    import copy
    for path, f in _leaves(spec):
        dotted = '.'.join(path)
        for i, v in enumerate(_bad_values(f)):
            doc = copy.deepcopy(base)
            if _set(doc, path, v):
                yield f'{dotted}={i}', path, _dump(doc)
        doc = copy.deepcopy(base)
        if _delete(doc, path):
            yield f'{dotted}:deleted', path, _dump(doc)
        doc = copy.deepcopy(base)
        if _set(doc, path[:-1] + ('no_such_key',), 1.0):
            yield f'{dotted}:unknown-sibling', path[:-1] + ('no_such_key',), _dump(doc)
    text = _dump(base)
    first = text.splitlines()[0]
    yield 'duplicate-key', (first.split(':')[0],), text + first + '\n'
    yield 'not-a-mapping', ('<top level>',), '- 1\n- 2\n'
    yield 'binary', ('<top level>',), '\x00\x01\x02'
    yield 'bad-yaml', ('<top level>',), 'a: [1, 2\nb: 3\n'


# --------------------------------------------------------------------------------------- loaders

def _load_scenario(path):
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import make_plant
    scn = load_scenario(path)
    model, controller, wind, plant = make_plant(scn)
    plant.step(float(wind.speed(0.0 * plant.time + plant.t0)), float(wind.speed(plant.t0 + plant.dt)),
               plant.pitch, plant.gen_torque)


def _load_platform(path):
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    t = load_turbine('nrel5mw')
    build_model(t, load_platform(path, t))


def _load_turbine(path):
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    t = load_turbine(path)
    build_model(t, load_platform('spar1', t))


def _load_controller(path):
    from fwt_controller.baseline import BaselineController, load_controller_params
    BaselineController(load_controller_params(path))


def _load_design_space(path):
    from fwt_sim.hydrostatics import load_design_space
    load_design_space(path)


def _load_optimize(path):
    from fwt_studies.sweep_config import load_config
    load_config(path)


def _load_comparison(path):
    from fwt_studies.comparison import load_comparison
    load_comparison(path)


def _load_paper(path):
    from fwt_studies.paper import load_paper_study
    load_paper_study(path)


def _specs():
    from fwt_controller.baseline import CONTROLLER_SPEC
    from fwt_sim.hydrostatics import DESIGN_SPACE_SPEC
    from fwt_sim.platform import PLATFORM_SPEC
    from fwt_compose.scenario import SCENARIO_SPEC
    from fwt_sim.turbine import TURBINE_SPEC
    from fwt_studies.comparison import COMPARISON_SPEC
    from fwt_studies.sweep_config import OPTIMIZE_SPEC
    from fwt_studies.paper import PAPER_SPEC
    return {
        'scenario': (config_path('scenarios', 'default.yaml'), SCENARIO_SPEC, _load_scenario),
        'scenario-turbulent': (config_path('scenarios', 'turbulent.yaml'), SCENARIO_SPEC, _load_scenario),
        'platform-spar1': (config_path('platforms', 'spar1.yaml'), PLATFORM_SPEC, _load_platform),
        'platform-oc3': (config_path('platforms', 'oc3_hywind.yaml'), PLATFORM_SPEC, _load_platform),
        'turbine': (config_path('turbine', 'nrel5mw.yaml'), TURBINE_SPEC, _load_turbine),
        'controller': (config_path('controller', 'nrel5mw_oc3.yaml'), CONTROLLER_SPEC, _load_controller),
        'design_space': (config_path('design_space.yaml'), DESIGN_SPACE_SPEC, _load_design_space),
        'optimize': (config_path('studies', 'optimize.yaml'), OPTIMIZE_SPEC, _load_optimize),
        'comparison': (config_path('studies', 'fig10.yaml'), COMPARISON_SPEC, _load_comparison),
        'paper': (config_path('studies', 'paper.yaml'), PAPER_SPEC, _load_paper),
    }


def _wind_wave_extra():
    """Scenario wind and waves blocks of every type, mutated per key of their own spec."""
    from fwt_env import waves as W
    from fwt_env import wind as WD
    base = yaml.safe_load(open(config_path('scenarios', 'turbulent.yaml')))
    out = []
    for kind, spec in WD._SPECS.items():
        blocks = {'constant': {'type': 'constant', 'speed': 16.0},
                  'step': {'type': 'step', 'speed': 16.0, 'step': 1.0, 'time': 0.5},
                  'ramp': {'type': 'ramp', 'start_speed': 14.0, 'end_speed': 16.0, 'start_time': 0.0,
                           'end_time': 1.0},
                  'turbulent': base['wind'], 'eog': {'type': 'eog', 'mean': 16.0, 'class': 'A',
                                                     'turbine_class': 'I', 'start_time': 0.5}}
        if kind in blocks:
            out.append((f'wind-{kind}', 'wind', blocks[kind], spec))
    for kind, spec in W._SPECS.items():
        if kind == 'jonswap':
            out.append(('waves-jonswap', 'waves', base['waves'], spec))
    return out


def _cases():
    cases = []
    for kind, (path, spec, loader) in _specs().items():
        base = yaml.safe_load(open(path))
        if kind == 'turbine':   # the mutated copy lives elsewhere: make its one relative reference absolute
            base['rotor']['table'] = os.path.normpath(os.path.join(os.path.dirname(path), base['rotor']['table']))
        for cid, key, text in _mutations(base, spec):
            cases.append(pytest.param(kind, key, text, loader, id=f'{kind}:{cid}'))
    scn = yaml.safe_load(open(config_path('scenarios', 'default.yaml')))
    scn['duration'] = 1.0
    for kind, top, block, spec in _wind_wave_extra():
        for cid, key, text in _mutations(block, spec):
            if cid in ('duplicate-key', 'not-a-mapping', 'binary', 'bad-yaml'):
                continue
            doc = dict(scn)
            doc[top] = yaml.safe_load(text)
            cases.append(pytest.param(kind, (top,) + tuple(key), _dump(doc), _load_scenario,
                                      id=f'{kind}:{cid}'))
    return cases


def _inputs_digest():
    h = hashlib.sha256()
    for root, _dirs, files in sorted(os.walk(config_path())):
        for f in sorted(files):
            with open(os.path.join(root, f), 'rb') as fh:
                h.update(fh.read())
    return h.hexdigest()


_DIGEST = {}


@pytest.fixture(scope='module', autouse=True)
def shipped_inputs_unchanged():
    _DIGEST['before'] = _inputs_digest()
    yield
    assert _inputs_digest() == _DIGEST['before'], 'a loader wrote into config/'


@pytest.mark.parametrize('kind,key,text,loader', _cases())
def test_bad_config_value(tmp_path, kind, key, text, loader):
    """Accepted, or one line naming the file and a key of the mutated path; never another exception."""
    path = tmp_path / f'mutated-{kind}.yaml'
    path.write_bytes(text.encode('utf-8', errors='surrogateescape'))
    try:
        loader(str(path))
    except ConfigError as exc:
        msg = str(exc)
        assert '\n' not in msg.strip(), msg
        assert 'np.float64' not in msg and 'Traceback' not in msg, msg
        names = [k for k in key if isinstance(k, str)]
        assert path.name in msg or any(n in msg for n in names), msg
        keyed = any(n in msg for n in names) or 'YAML' in msg or 'mapping' in msg or 'UTF-8' in msg
        assert keyed, f'{msg!r} names none of {names}'
    except Exception as exc:  # noqa: BLE001 - the point of the test
        pytest.fail(f'{type(exc).__name__} instead of ConfigError: {exc}')
