"""Fuzz findings of issue 16, items 6 and 9: inputs that had no equilibrium or were silently accepted.

One test per class, several cases each:

* no equilibrium: a platform without a restoring term (or with a negative one) gets one line naming the
  platform file, the key and the physical cause before anything is solved, not a SteadyStateError or a
  singular matrix; a steady state outside the plant's own range checks (fwt_sim.plant.range_limits) or
  below the sea bed is refused by ``fwt oppoint`` and by ``simulate``'s steady initial state, by its cause,
  not by the wind range;
* indefinite 6 x 6 mooring stiffness or linear damping: refused with the file, the key and the eigenvalue;
  a singular positive semi-definite one (a single line's rank-one stiffness) is accepted;
* ``fwt compare`` of two bags on different time grids: refused naming both time steps (no 'nan');
* a paper baseline whose group has no, a negative or a non-number tolerance: refused naming the key;
* a damaged stage.json of ``fwt paper``: recomputed with a warning, never reused, never a traceback, and
  never replaced by a partial result.
"""
from __future__ import annotations

import copy
import json
import math
import os

import numpy as np
import pytest
import yaml

from fwt_cli.main import main
from fwt_config.schema import ConfigError, config_path

CONFIG = os.path.dirname(config_path('platforms', 'spar1.yaml'))


def _platform(tmp_path, base: str, name: str, edit) -> str:
    """A copy of config/platforms/<base>.yaml changed by edit(doc), written to tmp_path/<name>.yaml."""
    with open(config_path('platforms', base + '.yaml')) as fh:
        doc = yaml.safe_load(fh)
    edit(doc)
    path = tmp_path / f'{name}.yaml'
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def _oppoint(capsys, *args) -> tuple[int, str, str]:
    rc = main(['oppoint', '--wind', '11', *args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def _drop(*keys):
    def edit(d):
        for k in keys:
            d['mooring']['stiffness'].pop(k, None)
    return edit


def _set(section, **kv):
    def edit(d):
        for k, v in kv.items():
            if v is None:
                d[section].pop(k, None)
            else:
                d[section][k] = v
    return edit


def _chain(*edits):
    def edit(d):
        for e in edits:
            e(d)
    return edit


def _no_stiffness(d):
    d['mooring'].pop('stiffness')


def _oc3_cm(z):      # OC3 with its centre of mass at z and without the surge-pitch couplings K15, K24
    return _chain(_drop('K15', 'K24'), _set('mass_model', cm_z=z))


# --- 6. no equilibrium -------------------------------------------------------------------------------------
@pytest.mark.parametrize('base, edit, model, keys, cause', [
    # a spar has no hydrostatic yaw stiffness: without K66 the 9-DOF yaw has no equilibrium
    ('spar1', _drop('K66'), '9dof', ["'mooring.stiffness.K66'"], 'no yaw restoring'),
    # no mooring at all: surge, sway and yaw each named, once
    ('spar1', _no_stiffness, '9dof', ["'mooring.stiffness.K11'", "'mooring.stiffness.K22'",
                                      "'mooring.stiffness.K66'"], 'no surge restoring'),
    # the 4-DOF model has no sway or yaw: only surge is missing there
    ('spar1', _no_stiffness, '4dof', ["'mooring.stiffness.K11'"], 'no surge restoring'),
    ('spar2', _drop('K11', 'K22'), '9dof', ["'mooring.stiffness.K11'", "'mooring.stiffness.K22'"],
     'no sway restoring'),
    # centre of mass above the metacentre: negative pitch (and roll) restoring, the platform capsizes
    ('oc3_hywind', _oc3_cm(-69.6), '4dof', ["'mass_model'", "'mooring.stiffness.K55'"], 'negative pitch restoring'),
    ('oc3_hywind', _oc3_cm(-69.6), '9dof', ["'mooring.stiffness.K44'", "'mooring.stiffness.K55'"],
     'negative roll restoring'),
    # positive diagonal, but the surge-pitch coupling K15 outweighs a soft pitch: no stable equilibrium
    ('oc3_hywind', _set('mass_model', cm_z=-72.0), '4dof', ["'mooring.stiffness.K55'", "'mooring.stiffness.K11'"],
     'not positive definite'),
])
def test_no_restoring_is_named_before_solving(tmp_path, capsys, base, edit, model, keys, cause):
    """On main: an uncaught SteadyStateError or LinAlgError (singular matrix), or a printed 'steady state'
    with thousands of degrees of yaw. Now one line, status 2, the platform file, each key, the cause."""
    path = _platform(tmp_path, base, 'p', edit)
    rc, out, err = _oppoint(capsys, '--platform', path, '--model', model)
    assert rc == 2 and out == '' and err.count('\n') == 1, err
    assert path in err and cause in err, err
    for k in keys:
        assert k in err, (k, err)
    assert 'operating range' not in err and '--wind' not in err      # the platform's fault, not the wind's
    if model == '4dof':
        assert 'K22' not in err and 'K66' not in err and 'roll' not in err


def _shallow_turbine(tmp_path, depth: float) -> str:
    """config/turbine/nrel5mw.yaml with another water depth (its rotor table by absolute path)."""
    src = config_path('turbine', 'nrel5mw.yaml')
    with open(src) as fh:
        doc = yaml.safe_load(fh)
    doc['environment']['water_depth'] = depth
    doc['rotor']['table'] = os.path.join(os.path.dirname(src), doc['rotor']['table'])
    path = tmp_path / 'shallow.yaml'
    path.write_text(yaml.safe_dump(doc))
    return str(path)


@pytest.mark.parametrize('edit, model, shallow, what', [
    # weight 15,000 t against 7,500 t of buoyancy: heave -214 m, beyond the plant's |heave| <= draft/2 = 60 m
    (_set('mass_model', mass=1.5e7), '9dof', False, 'platform heave'),
    # a mooring pretension of 1 GN: heave about -2,900 m
    (_set('mooring', vertical_pretension=1.0e9), '9dof', False, 'platform heave'),
    # 8,880 t: heave -40 m is inside the plant's 60 m, but in 150 m of water the 120 m keel is at -160 m
    (_set('mass_model', mass=8.88e6), '9dof', True, 'below the sea bed'),
    # a centre of mass 20 m higher (pitch restoring 4e7 N m/rad): the thrust tilts it beyond 1.2 rad
    (_oc3_cm(-70.1), '4dof', False, 'platform pitch'),
    (_oc3_cm(-70.1), '9dof', False, 'platform pitch'),
])
def test_impossible_steady_state_is_refused(tmp_path, capsys, edit, model, shallow, what):
    """On main ``fwt oppoint`` printed these steady states (a keel below the sea bed, heave of kilometres) that
    ``simulate`` then stopped at on its first step; now both refuse them by their cause, with the limit of the
    plant's range check (fwt_sim.plant.range_limits: the same numbers, not a copy)."""
    path = _platform(tmp_path, 'oc3_hywind', 'p', edit)
    turbine = ['--turbine', _shallow_turbine(tmp_path, 150.0)] if shallow else []
    rc, out, err = _oppoint(capsys, '--platform', path, '--model', model, *turbine)
    assert rc == 2 and out == '' and err.count('\n') == 1, (out, err)
    assert path in err and what in err and "'mass_model'" in err, err

    # the same cause from simulate's steady initial state, not "give a wind in the operating range"
    from fwt_compose.simulate import initial_state
    from fwt_controller.baseline import BaselineController, load_controller_params
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_sim.plant import range_limits
    from fwt_sim.turbine import load_turbine
    turb = load_turbine(turbine[1] if shallow else 'nrel5mw')
    m = build_model(turb, load_platform(path, turb), model=model)
    ctrl = BaselineController(load_controller_params(config_path('controller', 'nrel5mw_oc3.yaml')))
    with pytest.raises(ConfigError) as exc:
        initial_state(m, ctrl, 11.0, 'steady', "s.yaml: key 'wind'")
    msg = str(exc.value)
    assert what in msg and path in msg and "s.yaml: key 'wind'" in msg and 'operating range' not in msg, msg
    if not shallow:     # the limit quoted is the plant's own
        lim = {lab: lim for _, lim, lab in range_limits(m)}[what]
        assert f'<= {lim:.4g}' in msg, msg


def test_shipped_platforms_still_have_their_steady_state(capsys):
    """The checks pass every shipped platform in both models (the restoring of each is positive)."""
    from fwt_sim.model import build_model
    from fwt_sim.oppoint import check_restoring
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    turb = load_turbine('nrel5mw')
    for name in ('spar1', 'spar2', 'spar3', 'oc3_hywind'):
        for model in ('4dof', '9dof'):
            check_restoring(build_model(turb, load_platform(name, turb), model=model))
    rc, out, err = _oppoint(capsys, '--platform', 'spar1', '--model', '9dof')
    assert rc == 0 and 'platform yaw' in out, err
