"""The catenary mooring (fwt_sim/mooring.py, issue 21.4): OC3-Hywind's three lines of its MAP++ file, tabulated
from MoorPy's catenary solver and evaluated in the loads kernel, against Jonkman's linear K, against MoorPy's own
mooring system (an independent assembly of the same lines) and in free decay against the shipped linear platform."""
import dataclasses
import math

import numpy as np
import pytest
import yaml

from fwt_config.schema import ConfigError, config_path
from fwt_sim.model import build_model
from fwt_sim.platform import load_platform

CATENARY = 'oc3_hywind_catenary'


@pytest.fixture(scope='module')
def cat_models(turbine):
    """(catenary 9-DOF model, the same platform without its lines) with the aerodynamics off: their
    generalized-force difference is the lines' alone."""
    pc = load_platform(CATENARY, turbine)
    mc = build_model(turbine, pc, model='9dof', overrides={'air_density': 0.0})
    bare = dataclasses.replace(pc, mooring_model='linear', mooring_lines=())
    mb = build_model(turbine, bare, model='9dof', overrides={'air_density': 0.0})
    return pc, mc, mb


def _line_force(cat_models, q6):
    _, mc, mb = cat_models
    x = np.zeros(18)
    x[:6] = q6
    return (mc.generalized_forces(x) - mb.generalized_forces(x))[:6]


def _stiffness(cat_models):
    K = np.zeros((6, 6))
    h = np.array([0.1, 0.1, 0.05, 1e-3, 1e-3, 1e-3])
    for j in range(6):
        q = np.zeros(6)
        q[j] = h[j]
        a = _line_force(cat_models, q)
        q[j] = -h[j]
        K[:, j] = -(a - _line_force(cat_models, q)) / (2 * h[j])
    return K


def test_linearization_at_rest_matches_jonkmans_K(cat_models):
    """Central differences (0.1 m, 1 mrad: the force is smooth, the truncation ~1e-6 relative) of the lines'
    generalized force at the undisplaced platform against Jonkman (2010) eq. 5-3's K for the lines alone (K66
    without the delta connection's 9.834e7 N m/rad, which the file adds as a linear stiffness): within 3 %, the
    issue's tolerance; the catenary reproduces them to 0.2 % (the published values have 3-4 digits, the
    line data MAP++'s, CB 0.001). The lines' weight at rest: 3 x 535.7 kN (MAP++ summary) within 0.5 %."""
    K = _stiffness(cat_models)
    ref = {(0, 0): 41180.0, (1, 1): 41180.0, (2, 2): 11940.0, (0, 4): -2.821e6, (4, 0): -2.816e6,
           (1, 3): 2.821e6, (3, 1): 2.816e6, (3, 3): 3.111e8, (4, 4): 3.111e8, (5, 5): 1.156e7}
    for (i, j), v in ref.items():
        assert K[i, j] == pytest.approx(v, rel=0.03), (i, j, K[i, j], v)
    f0 = _line_force(cat_models, np.zeros(6))
    assert -f0[2] == pytest.approx(3 * 535.7e3, rel=0.005)
    assert abs(f0[0]) < 1.0 and abs(f0[1]) < 1.0


def _moorpy_system(platform):
    """MoorPy's own System of the same lines on a body at the reference point (independent of fwt's tables,
    grid and kinematics)."""
    import moorpy
    ln0 = platform.mooring_lines[0]
    ms = moorpy.System(depth=-ln0['anchor'][2], rho=1025.0, g=9.80665)
    w = (ln0['mass_per_length'] - 1025.0 * math.pi / 4 * ln0['diameter'] ** 2) * 9.80665
    ms.lineTypes['main'] = dict(name='main', d_vol=ln0['diameter'], m=ln0['mass_per_length'], EA=ln0['EA'], w=w,
                                material='chain', input_d=ln0['diameter'])
    body = ms.addBody(1, np.zeros(6))
    for ln in platform.mooring_lines:
        ms.addPoint(1, np.array(ln['anchor']))
        ia = len(ms.pointList)
        ms.addPoint(1, np.array(ln['fairlead']))
        ib = len(ms.pointList)
        body.attachPoint(ib, np.array(ln['fairlead']))
        ms.addLine(ln['length'], 'main', pointA=ia, pointB=ib, cb=ln['seabed_friction'])
    ms.initialize()

    def force(r6):
        body.setPosition(np.asarray(r6, dtype=float))
        ms.solveEquilibrium()
        return body.getForces(lines_only=True)
    return force


def test_offsets_agree_with_moorpy_and_show_the_catenary_stiffening(cat_models):
    """At surge offsets of 0-40 m and at a pose with sway, heave and pitch the tabulated lines give MoorPy's
    system force within 1e-4 of the force scale (the tables' bicubic error is < 1e-5 relative, docs/model.md §6)
    and its pitch moment likewise. Stiffening: the tangent surge stiffness at 40 m is over 1.5 x K11 and the secant
    stiffness grows from 20 m on (at 20 m the downwind line has slackened from 911 to 559 kN while the
    upwind ones tighten: the OC3 curve is soft to ~20 m, then stiffens); the fairlead tensions are the solver's."""
    pc, mc, _ = cat_models
    ref = _moorpy_system(pc)
    scale = 1.6e6
    for q in ([0, 0, 0, 0, 0, 0], [20, 0, 0, 0, 0, 0], [40, 0, 0, 0, 0, 0], [6, -4, -1.5, 0, 0.06, 0]):
        f = _line_force(cat_models, q)
        r = ref(q)
        assert np.max(np.abs(f[:3] - r[:3])) < 1e-4 * scale, (q, f, r)
        assert abs(f[4] - r[4]) < 1e-4 * scale * 100.0, (q, f[4], r[4])
    surge = np.array([10.0, 20.0, 30.0, 40.0])
    fx = np.array([-_line_force(cat_models, [s, 0, 0, 0, 0, 0])[0] for s in surge])
    secant = fx / surge
    assert secant[1] < secant[2] < secant[3]
    assert secant[3] > 41180.0
    tangent = (-_line_force(cat_models, [40.5, 0, 0, 0, 0, 0])[0] + _line_force(cat_models, [39.5, 0, 0, 0, 0, 0])[0])
    assert tangent > 1.5 * 41180.0
    x = np.zeros(18)
    x[0] = 20.0
    t = mc.fairlead_tensions(x)
    assert t.shape == (3,)
    assert t[0] < 0.7 * t[1] and t[1] == pytest.approx(t[2], rel=1e-9)
    out = mc.outputs(0.0, x, 0.0, 0.0, 0.0)
    names = [c[0] for c in mc.channels]
    assert names[-3:] == ['fairlead_tension_1', 'fairlead_tension_2', 'fairlead_tension_3']
    assert np.array_equal(out[-3:], t) and out[mc.channel_index['surge']] == 20.0
    # the channel's own pose kinematics against the loads' (generated) ones at a general pose
    x[:6] = [5.0, -3.0, 1.0, 0.05, -0.08, 0.3]
    out = mc.outputs(0.0, x, 0.0, 0.0, 0.0)
    assert out[-3:] == pytest.approx(mc.fairlead_tensions(x), rel=1e-12)


def eigen_periods(model):
    """Damped periods (s) of the platform modes (longer than 5 s) of the model linearized at rest, sorted:
    central differences of the state derivative (still water, no wind)."""
    n = model.n_state
    A = np.zeros((n, n))
    for j in range(n):
        h = 1e-5 if j < model.n_dof else 1e-4
        x = np.zeros(n)
        x[j] = h
        a = model.derivatives(x, 0.0, 0.0, 0.0)
        x[j] = -h
        A[:, j] = (a - model.derivatives(x, 0.0, 0.0, 0.0)) / (2 * h)
    lam = np.linalg.eigvals(A)
    per = [2 * math.pi / lm.imag for lm in lam if lm.imag > 1e-6 and 2 * math.pi / lm.imag > 5.0]
    return np.sort(per)


def test_eigen_periods_equal_the_linear_platforms(cat_models, turbine):
    """The six rigid-body periods (surge, sway ~125 s; heave, roll, pitch ~30 s; yaw ~8 s) of the catenary
    platform linearized at rest equal those of the shipped linear oc3_hywind.yaml within 1 % (their stiffnesses
    agree to 0.2 %, a period goes with the square root). Linearized rather than free decay: a 9-DOF decay run of
    the 125 s surge mode costs ~10 s, this 0.1 s; test_model9 holds the linear platform's decay periods."""
    _, mc, _ = cat_models
    ml = build_model(turbine, load_platform('oc3_hywind', turbine), model='9dof', overrides={'air_density': 0.0})
    pc, pl = eigen_periods(mc), eigen_periods(ml)
    assert len(pc) == 6 and len(pl) == 6, (pc, pl)
    assert pc == pytest.approx(pl, rel=0.01)


def test_yaw_free_decay_runs_with_the_catenary(turbine, cat_models):
    """A free-decay run of the 9-DOF model through the tables (the compiled RK4 loop): the yaw period equals
    the linear platform's within 1 %."""
    from test_model9 import _decay_period
    _, mc, _ = cat_models
    ml = build_model(turbine, load_platform('oc3_hywind', turbine), model='9dof', overrides={'air_density': 0.0})
    assert _decay_period(mc, 5, 0.02, 40.0) == pytest.approx(_decay_period(ml, 5, 0.02, 40.0), rel=0.01)


def test_variant_records_the_mooring_model(cat_models, turbine):
    """A study compares platforms of one mooring model only (fwt_sim.variant.require_one_variant)."""
    from fwt_sim.variant import require_one_variant
    _, mc, _ = cat_models
    ml = build_model(turbine, load_platform('oc3_hywind', turbine), model='9dof')
    assert mc.variant['mooring'] == 'catenary' and 'mooring' not in ml.variant   # absent: linear
    with pytest.raises(ConfigError, match='mooring'):
        require_one_variant({'a': mc.variant, 'b': ml.variant}, 'test')


def _bad(tmp_path, turbine, edit):
    with open(config_path('platforms', CATENARY + '.yaml')) as f:
        data = yaml.safe_load(f)
    edit(data['mooring'])
    p = tmp_path / 'bad.yaml'
    p.write_text(yaml.safe_dump(data))
    pl = load_platform(str(p), turbine)
    build_model(turbine, pl, model='9dof')


@pytest.mark.parametrize('edit,key', [
    (lambda m: m['lines'][1].__setitem__('length', 700.0), r"mooring\.lines\[1\]\.length"),
    (lambda m: m['lines'][0].__setitem__('mass_per_length', 5.0), r"mooring\.lines\[0\]\.mass_per_length"),
    (lambda m: m.__setitem__('vertical_pretension', 1e6), r"mooring\.vertical_pretension"),
    (lambda m: m['lines'][2].pop('EA'), r"mooring\.lines\[2\]\.EA"),
    (lambda m: m.__setitem__('model', 'moordyn'), r"mooring\.model"),
], ids=['too-short', 'floats', 'pretension-with-lines', 'missing-EA', 'unknown-model'])
def test_bad_catenary_input_names_file_and_key(tmp_path, turbine, edit, key):
    with pytest.raises(ConfigError, match=r'bad\.yaml: key \'' + key):
        _bad(tmp_path, turbine, edit)


def test_closed_loop_and_stepwise_plant_agree_with_tension_channels(tmp_path):
    """10 s of turbulence and waves with the baseline controller on the catenary platform: the compiled loop
    (fwt simulate) and the step-at-a-time plant (the node graph's path) give the same floats, tension channels
    included."""
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import run
    p = tmp_path / 'cat.yaml'
    p.write_text('name: cat\nplatform: oc3_hywind_catenary\ncontroller: {file: nrel5mw_oc3, kind: baseline, dt: 0.05}\n'
                 'wind: {type: turbulent, mean: 16.0, class: A, seed: 1, duration: 40.0, dt: 0.05}\n'
                 'waves: {type: jonswap, Hs: 4.3, Tp: 13.5, seed: 1}\nduration: 10.0\nvariant: {model: 9dof}\n')
    scn = load_scenario(str(p))
    a, b = run(scn), run(scn, engine='stepwise')
    assert a.names[-3:] == ['fairlead_tension_1', 'fairlead_tension_2', 'fairlead_tension_3']
    assert np.array_equal(a.data, b.data)
    assert np.all(a.data[:, -3:] > 3e5)
