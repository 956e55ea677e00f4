"""The numbers and verdicts of the ``fwt paper`` report: every number the paper states beside fwt's, every
claim decided, and the figures of each section, gathered into one context (:func:`report_context`) that the
templates of fwt_studies.paper_report render.

The paper's numbers come from config/paper/sandner2014.yaml (fwt_studies.paper_data), fwt's from the stages
of fwt_studies.paper.  This module decides what the report says (it is part of the stages' code hash); the
renderer and its templates only format it.
"""
from __future__ import annotations

import math
import os

from .paper_data import SPARS, leaf, paper, value

LABEL = {'platform': 'strip theory', 'strip_theory': 'strip theory', 'table1': 'Table 1 set'}
MODEL_TEXT = {'4dof': '4-DOF model', '9dof': '9-DOF model'}
SET_TEXT = {'grid': 'best on the grid', 'boundary-paper': 'on the eq. 14 boundary',
            'boundary-discon': 'on the DISCON-schedule boundary', 'all': 'overall',
            'motion-limit': 'under the platform-motion limit'}
N = {'spar1': 'spar 1', 'spar2': 'spar 2', 'spar3': 'spar 3'}
WHY_THRESHOLD = 5.0          # %: a difference above this gets its reason


# ------------------------------------------------------------------------------------ formatting

def _num(v, digits: int = 3) -> str:
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return '—'
    if isinstance(v, str):
        return v
    a = abs(v)
    if a == 0:
        return '0'
    if a >= 1e5 or a < 1e-3:
        m, e = f'{v:.{digits - 1}e}'.split('e')
        return f'{m}e{int(e)}'
    return f'{v:.{digits}g}' if a < 1000 else f'{v:.0f}'


def pct(fwt, ref) -> float | None:
    if fwt is None or ref is None or not isinstance(fwt, (int, float)) or not isinstance(ref, (int, float)):
        return None
    if ref == 0 or not math.isfinite(fwt):
        return None
    return 100.0 * (fwt - ref) / abs(ref)


def _pct_text(p) -> str:
    return '—' if p is None else f'{p:+.1f} %'


# ------------------------------------------------------------------------------------ the evidence

class Evidence:
    """fwt's numbers, looked up from the stage data of a chain run."""

    def __init__(self, chain: dict):
        self.c = chain
        self.st = chain['stages']
        self.variants = chain['variants']
        self.spars = [s for s in chain['spars'] if s in SPARS]

    def lin(self, v, s):
        return self.st[f'linear-{v}']['spars'][s]

    def mode(self, v, s, name):
        return self.lin(v, s)['modes'].get(name, {})

    def doc(self, v):
        return self.st[f'optimize-{v}']['doc']

    def use(self, v):
        return self.doc(v)['use']

    def opt(self, v, s, name=None):
        return self.doc(v)['optimal'][s][name or self.use(v)]

    def t2(self, v, s):
        return self.st[f'table2-{v}']['spars'][s]

    def dt(self, v, s):
        """Drivetrain (ω, ζ) of the used optimum, with the schedule factor of the simulated controller."""
        e = self.t2(v, s)['sets'][self.use(v)]
        return e['drivetrain_discon']

    def gust(self, v, s):
        return self.st[f'gust-{v}']['spars'][s]

    def cmp(self, v, which='own'):
        st = self.st.get(f'compare-{v}')
        return None if st is None else st['runs'].get(which)


# ------------------------------------------------------------------------------------ rows

def _row(qid, quantity, where, ref, vals: dict, unit='', scale=1.0, why=None, status='stated', digits=4):
    return {'id': qid, 'quantity': quantity, 'where': where, 'paper': ref, 'values': vals, 'unit': unit,
            'scale': scale, 'why': why, 'status': status, 'digits': digits}


def summary_rows(ev: Evidence) -> list[dict]:
    """One row per number the paper states (and the figures' axis tops that bound a result)."""
    return _rows_table1(ev) + _rows_linear(ev) + _rows_gains(ev) + _rows_fig10(ev)


def _both(ev: Evidence, f) -> dict:
    """{variant: f(variant)}: a number of each variant."""
    return {v: f(v) for v in ev.variants}


def _same(ev: Evidence, x) -> dict:
    """{variant: x}: a number that does not depend on the variant."""
    return {v: x for v in ev.variants}


def _rows_table1(ev: Evidence) -> list[dict]:
    """The summary rows of Table 1 and Fig. 1: the spars' dimensions, masses and hydrodynamic coefficients."""
    rows = []
    d = ev.st['design']['spars']
    t1 = paper()['table1']
    for s in ev.spars:
        rows.append(_row(f'draft_{s}', f'draft l_spar, {N[s]}', t1['draft']['where'],
                         value('table1', 'draft', s), _same(ev, d[s]['draft_hull_model']), 'm',
                         why='fwt\'s hull mass model (steel wall 0.06 m, ballast 2500 kg/m³), the paper publishes none'))
    for s in ev.spars:
        rows.append(_row(f'mass_{s}', f'system mass m_FWT, {N[s]}', t1['system_mass']['where'],
                         value('table1', 'system_mass', s), _same(ev, d[s]['system_mass']), 'kg',
                         why='hull mass model, as the draft'))
    rows.append(_row('c11', 'mooring stiffness c11', t1['mooring_c11']['where'], value('table1', 'mooring_c11'),
                     _same(ev, d[ev.spars[0]]['mooring_c11']), 'N/m'))
    rows.append(_row('cd', 'Morison drag coefficient C_D', t1['drag_coefficient']['where'],
                     value('table1', 'drag_coefficient'), _same(ev, d[ev.spars[0]]['drag_coefficient']), '-'))
    for s in ev.spars:
        rows.append(_row(f'A11_{s}', f'added mass A11, {N[s]}', t1['A11']['where'], value('table1', 'A11'),
                         _both(ev, lambda v: d[s]['added_mass'][v]['A11']), 'kg',
                         why='Table 1 gives one A11 for all spars (ρV of spar 1); strip theory gives each spar its own ρV·C_M'))
    for s in ev.spars:
        rows.append(_row(f'A55_{s}', f'added inertia A55 about the platform CM, {N[s]}', t1['A55']['where'],
                         value('table1', 'A55'), _both(ev, lambda v: d[s]['added_mass'][v]['A55_cm']), 'kg m²',
                         why='Table 1 gives one A55 for all spars; strip theory about each platform CM falls with the draft'))
    rows.append(_row('C55', 'hydrostatic stiffness C55 of the design space', leaf('fig1', 'C55')['where'],
                     value('fig1', 'C55'), _same(ev, ev.st['design']['C55']), 'N m/rad'))
    return rows


def _rows_linear(ev: Evidence) -> list[dict]:
    """The summary rows of the open-loop modes of the linear model (Fig. 4, 7, Table 2)."""
    rows = []
    lin = paper()['linear']
    t2 = paper()['table2']
    for s in ev.spars:
        rows.append(_row(f'surge_{s}', f'ω_surge, {N[s]}', lin['surge_omega']['where'], value('linear', 'surge_omega'),
                         _both(ev, lambda v: ev.mode(v, s, 'surge').get('omega')), 'rad/s',
                         why='2π/√((m + A11)/c11) with one c11: the paper\'s single value fits the heaviest spar 3 only'))
    for s in ev.spars:
        rows.append(_row(f'combi_w_{s}', f'ω_combi (open loop), {N[s]}', t2['combi_omega']['where'],
                         value('table2', 'combi_omega', s), _both(ev, lambda v: ev.mode(v, s, 'combi').get('omega')),
                         'rad/s', why=_why_combi_w))
    ct = leaf('linear', 'combi_omega_text')
    rows.append(_row('combi_text', 'ω_combi, the text\'s round figure for all spars (mean of fwt\'s three)',
                     ct['where'], ct['value'],
                     _both(ev, lambda v: sum(ev.mode(v, s, 'combi')['omega'] for s in ev.spars) / len(ev.spars)),
                     'rad/s', why='the text rounds; its own Table 2 gives 0.19-0.23 rad/s (rows above)'))
    for s in ev.spars:
        rows.append(_row(f'combi_z_{s}', f'ζ_combi (open loop), {N[s]}', t2['combi_zeta']['where'],
                         value('table2', 'combi_zeta', s), _both(ev, lambda v: ev.mode(v, s, 'combi').get('zeta')),
                         '-', why=_why_combi_z))
    for s in ev.spars:
        rows.append(_row(f'tower_{s}', f'ω_tower (floating), {N[s]}', lin['tower_omega']['where'],
                         value('linear', 'tower_omega'), _both(ev, lambda v: ev.mode(v, s, 'tower').get('omega')),
                         'rad/s', why='one-DOF rigid tower on a hinge spring tuned to the fixed-base frequency; '
                         'afloat it couples with the platform pitch inertia, which differs by spar and variant'))
    rows.append(_row('tower_onshore', 'ω_tower, fixed base', lin['tower_omega_onshore']['where'],
                     value('linear', 'tower_omega_onshore'),
                     _same(ev, ev.lin(ev.variants[0], ev.spars[0])['tower_fixed_base_omega']), 'rad/s'))
    f7 = leaf('linear', 'fig7_combi_imag_range')
    s1 = ev.spars[0]
    rows.append(_row('fig7_imag', f'Im(λ_combi) on the boundary, {N[s1]} (middle of the Fig. 7 axis)', f7['where'],
                     0.5 * sum(f7['value']), _both(ev, lambda v: _imag_on_boundary(ev, v, s1)), 'rad/s', status='read',
                     why='follows ω_combi (row above)'))
    return rows


def _rows_gains(ev: Evidence) -> list[dict]:
    """The summary rows of the optimal gains and what follows from them: the closed-loop drivetrain (Table 2),
    Fig. 8, the gust (Fig. 9)."""
    rows = []
    t2 = paper()['table2']
    for s in ev.spars:
        rows.append(_row(f'dt_w_{s}', f'drivetrain ω (closed loop, optimal gains), {N[s]}',
                         t2['drivetrain_omega']['where'], value('table2', 'drivetrain_omega', s),
                         _both(ev, lambda v: ev.dt(v, s)['omega']), 'rad/s', why=_why_dt))
    for s in ev.spars:
        rows.append(_row(f'dt_z_{s}', f'drivetrain ζ (closed loop, optimal gains), {N[s]}',
                         t2['drivetrain_zeta']['where'], value('table2', 'drivetrain_zeta', s),
                         _both(ev, lambda v: ev.dt(v, s)['zeta']), '-', why=_why_dt))
    f8 = paper()['fig8']
    for s in ev.spars:
        rows.append(_row(f'kp_{s}', f'optimal k_p, {N[s]}', f8['optimal_kp']['where'], value('fig8', 'optimal_kp', s),
                         _both(ev, lambda v: ev.opt(v, s)['kp']), 's', status='inferred', why=_why_kp, digits=4))
    for s in ev.spars:
        rows.append(_row(f'J_{s}', f'cost J at the optimum, {N[s]} (Fig. 8 axis 0.6 ... 1)', f8['cost_range']['where'],
                         0.5 * sum(f8['cost_range']['value']), _both(ev, lambda v: ev.opt(v, s)['J']), '-', status='read',
                         why=f"an axis range, not a value; J is a variance over {ev.doc(ev.variants[0])['settings']['duration']:g}-s "
                         'records of fwt\'s own turbulence seeds: the order of magnitude agrees'))
    f9 = leaf('fig9', 'overshoot')
    for s in ev.spars:
        rows.append(_row(f'eog_ref_{s}', f'EOG rotor-speed overshoot, OC3 gains, {N[s]}', f9['where'], f9['value'],
                         _both(ev, lambda v: ev.gust(v, s)['reference']['overshoot']), '-'))
    for s in ev.spars:
        rows.append(_row(f'eog_opt_{s}', f'EOG rotor-speed overshoot, optimal gains, {N[s]}', f9['where'], f9['value'],
                         _both(ev, lambda v: ev.gust(v, s)['optimal']['overshoot']), '-',
                         why='the paper does not say which gains its "about 15 %" is for; fwt\'s optimal k_p is 2-3 times the '
                         'OC3 one and regulates the gust better'))
    return rows


def _rows_fig10(ev: Evidence) -> list[dict]:
    """The summary rows of the axis tops of Fig. 10 that bound fwt's largest bars."""
    rows = []
    vs = ev.variants
    f10 = paper()['fig10']
    cv = {v: ev.cmp(v) for v in vs}
    models = list(dict.fromkeys(m for v in vs if cv[v] for m in cv[v]['summary']))

    def top(key, m):
        return {v: (max(x[key] for x in cv[v]['summary'][m].values()) if cv[v] and m in cv[v]['summary'] else None)
                for v in vs}
    for m in models:
        tag = MODEL_TEXT.get(m, m)
        rows.append(_row(f'fig10_var_{m}', f'largest σ²(φ̇) in Fig. 10, {tag} (axis top 0.015)',
                         f10['rotor_speed_var_axis']['where'], f10['rotor_speed_var_axis']['value'][1],
                         top('rotor_speed_var', m), '(rad/s)²', status='read',
                         why='an axis top, not a value: the bars are below it'))
        rows.append(_row(f'fig10_del_{m}', f'largest tower-base DEL, unnormalized (Σ n S^m)^(1/m), {tag} (axis top 3e8)',
                         f10['del_axis']['where'], f10['del_axis']['value'][1], top('tower_base_del_unnormalized', m),
                         'N m', status='read', why=_why_del if m == '4dof' else _why_del9))
        rows.append(_row(f'fig10_del1hz_{m}', f'largest tower-base DEL, 1 Hz-normalized, {tag} (same axis top)',
                         f10['del_axis']['where'], f10['del_axis']['value'][1], top('tower_base_del', m), 'N m',
                         status='read', why='the 1 Hz DEL is N_eq^(1/m) = 3540^(1/4) ≈ 7.7 times smaller than the '
                         'unnormalized sum of a 1-h record: not the paper\'s axis'))
    return rows


def _imag_on_boundary(ev, v, s):
    f7 = ev.lin(v, s)['fig7']
    ims = []
    for Ti, c in f7.items():
        ks = c['kp']
        poles = c['poles']
        # the pole at the middle k_p of the curve is the one on the boundary
        ims.append(poles[len(ks) // 2][1])
    return sum(ims) / len(ims) if ims else None


def _why_combi_w(row, v, p):
    if v == 'table1':
        return ('Table 1\'s A55 (2.1e10 kg m² about the platform CM, A15 = 0) adds more pitch inertia about the '
                'system CM than strip theory: a lower combi frequency (docs/model.md §1)')
    return 'C_M = 1 about MSL for each hull; the paper\'s per-spar added inertia is not published'


def _why_combi_z(row, v, p):
    if v == 'table1':
        return 'aerodynamic damping acting on the Table 1 inertia'
    return ('fwt\'s combi damping is aerodynamic (still water: linearized Morison drag is zero at zero mean '
            'velocity) and nearly equal for all spars; the paper\'s hydrodynamic part is not published')


def _why_dt(row, v, p):
    return ('the drivetrain pole follows from the optimal gains (rows k_p below), which differ from the paper\'s; '
            'fwt applies the DISCON schedule factor 1/(1 + 2θ0/θ_K) of the simulated controller')


def _why_kp(row, v, p):
    return ('fwt\'s optimum lies on the linear boundary of the simulated DISCON schedule, which rises with the '
            'combi frequency from spar 1 to 3; the paper\'s values are inferred from Fig. 8\'s tick labels')


def _why_del(row, v, p):
    return 'the 4-DOF model has no side-side, heave or vertical Froude-Krylov response (the paper: 9 DOF)'


def _why_del9(row, v, p):
    if p is not None and p > 0:
        return ('an axis top, not a value: fwt\'s largest bar exceeds it (the paper\'s stay below); the larger spars\' '
                'optimal k_p is higher than the paper\'s (Fig. 8 rows), which raises their tower load')
    return 'an axis top, not a value: the bars are below it, as the paper\'s; the same scale'


# ------------------------------------------------------------------------------------ claims

def _mono(xs, inc=True):
    return all((b > a) if inc else (b < a) for a, b in zip(xs, xs[1:]))


def claims(ev: Evidence) -> list[dict]:
    """[{id, text, where, verdict: {variant: (bool|None, why)}}] for every claim of the paper's file."""
    cl = paper().get('claims', {})
    return [{'id': cid, 'text': cl[cid]['text'], 'where': cl[cid]['where'], 'verdict': per}
            for decide in _CLAIMS for cid, per in decide(ev).items()]


def _claim_fig1_trends(ev: Evidence) -> dict:
    """The verdict of claim fig1_trends: {variant: (bool|None, evidence)}."""
    curve = ev.st['design']['curve']
    ok = (_mono([x['draft'] for x in curve], False) and _mono([x['system_mass'] for x in curve], True)
          and _mono([x['I22_total'] for x in curve], False) and _mono([x['T55'] for x in curve], False))
    t55 = [x['T55'] for x in curve]
    why = (f'over R = {curve[0]["radius"]:g} ... {curve[-1]["radius"]:g} m: draft {curve[0]["draft"]:.0f} → '
           f'{curve[-1]["draft"]:.0f} m, T55 {t55[0]:.1f} → {t55[-1]:.1f} s (Fig. 1 uses strip theory for every variant)')
    return {'fig1_trends': {v: (ok, why) for v in ev.variants}}


def _claim_fig4_modes(ev: Evidence) -> dict:
    """The verdict of claim fig4_modes: {variant: (bool|None, evidence)}."""
    vs, sp = ev.variants, ev.spars
    per = {}
    for v in vs:
        have = all({'surge', 'combi', 'tower'} <= set(ev.lin(v, s)['modes']) for s in sp)
        per[v] = (have, 'surge, combi and tower modes for every spar: ' + '; '.join(
            f"{N[s]} {ev.mode(v, s, 'surge')['omega']:.3f} / {ev.mode(v, s, 'combi')['omega']:.3f} / "
            f"{ev.mode(v, s, 'tower')['omega']:.2f} rad/s" for s in sp))
    return {'fig4_modes': per}


def _claim_tower_above_onshore(ev: Evidence) -> dict:
    """The verdict of claim tower_above_onshore: {variant: (bool|None, evidence)}."""
    vs, sp = ev.variants, ev.spars
    per = {}
    for v in vs:
        r = [ev.mode(v, s, 'tower')['omega'] / ev.lin(v, s)['tower_fixed_base_omega'] for s in sp]
        per[v] = (all(x > 1.0 for x in r), f'floating/fixed-base ratio {min(r):.2f} ... {max(r):.2f} '
                  f'(paper 2.9/2.3 = {2.9 / 2.3:.2f})')
    return {'tower_above_onshore': per}


def _claim_rhp_zeros(ev: Evidence) -> dict:
    """The verdict of claim rhp_zeros: {variant: (bool|None, evidence)}."""
    vs, sp = ev.variants, ev.spars
    per = {}
    for v in vs:
        z = {s: [x for x in ev.lin(v, s)['rhp_zeros'] if x[1] > 0] for s in sp}
        wz = any(ev.lin(v, s)['wind_rhp_zeros'] for s in sp)
        near = '; '.join(f"{N[s]} " + ', '.join(f'{a:+.4f}±{b:.3f}j' for a, b in z[s]) for s in sp)
        per[v] = (all(z[s] for s in sp),
                  f'in the loop the PI closes (θ → φ̇): {near}, one pair next to the combi mode; '
                  + ('also' if wz else 'none') + ' in G(v → x_t,isys) of Fig. 4, whose open loop holds the pitch '
                  '(∂F_a/∂v > 0 there; ∂F_a/∂v < 0 only along the regulated operating curve)')
    return {'rhp_zeros': per}


def _claim_fig6_poles(ev: Evidence) -> dict:
    """The verdict of claim fig6_poles: {variant: (bool|None, evidence)}."""
    vs, sp = ev.variants, ev.spars
    per = {}
    for v in vs:
        parts, good = [], True
        for s in sp:
            f6 = ev.lin(v, s)['fig6']
            rf = f6['rotor_fast']
            cm = [x[0] for x in f6['combi']]
            su = f6['surge']
            crosses = cm[0] < 0 < cm[-1]
            surge_change = max(abs(complex(*x) - complex(*su[0])) for x in su) / abs(complex(*su[0]))
            g = _mono(rf, False) and _mono(cm, True) and crosses and surge_change < 0.05
            good &= g
            parts.append(f'{N[s]}: rotor {rf[0]:.3f} → {rf[-1]:.3f}, combi Re {cm[0]:+.4f} → {cm[-1]:+.4f} 1/s, '
                         f'surge moves {100 * surge_change:.1f} %')
        per[v] = (good, '; '.join(parts))
    return {'fig6_poles': per}


def _claim_fig7_imag(ev: Evidence) -> dict:
    """The verdict of claim fig7_imag: {variant: (bool|None, evidence)}."""
    vs, sp = ev.variants, ev.spars
    per = {}
    for v in vs:
        good = all(_mono([p[1] for p in c['poles']], True) for s in sp for c in ev.lin(v, s)['fig7'].values())
        per[v] = (good, 'Im(λ_combi) rises with k_p on every T_i curve of every spar' if good else
                  'Im(λ_combi) does not rise with k_p on every curve')
    return {'fig7_imag': per}


def _claim_fig7_Ti(ev: Evidence) -> dict:
    """The verdict of claim fig7_Ti: {variant: (bool|None, evidence)}."""
    vs, sp = ev.variants, ev.spars
    per = {}
    for v in vs:
        txt, good = [], True
        for s in sp:
            b = ev.lin(v, s)['boundary']['paper']
            ks = [k for _, k in b]
            good &= all(k2 >= k1 for k1, k2 in zip(ks, ks[1:]))
            txt.append(f'{N[s]} {ks[0] * 1e3:.2f} → {ks[-1] * 1e3:.2f}e-3 s')
        per[v] = (good, f'eq. 14 boundary from T_i = {b[0][0]:g} to {b[-1][0]:g} s: ' + ', '.join(txt))
    return {'fig7_Ti': per}


#: s: the shortest analysed record (after the transient) that can show a platform-pitch limit cycle: from the steady
#: start it builds up over 600-900 s past the linear boundary (fwt_compose/motion_metrics.py)
LONG_RECORD = 1800.0


def _window(ev: Evidence, v) -> float:
    st = ev.doc(v)['settings']
    return st['duration'] - st['transient']


def _claim_beyond_boundary(ev: Evidence) -> dict:
    """The verdict of claim beyond_boundary: {variant: (bool|None, evidence)}.

    "Performs fairly well" past the linear boundary needs, on every spar: no run that left the physical range, no
    run in a platform-pitch limit cycle (fwt_compose.motion_metrics), and the best point there lower in J than the
    OC3 gains by more than two standard errors of the paired difference over the same seeds. Records shorter than
    LONG_RECORD after the transient cannot show the limit cycle: not checked."""
    from .seed_spread import text as spread
    vs, sp = ev.variants, ev.spars
    per = {}
    for v in vs:
        bb = ev.st[f'optimize-{v}']['beyond_boundary']
        ref = ev.doc(v)['reference']['per_spar']
        n = sum(x['points'] for x in bb.values())
        stopped = sum(x['stopped'] for x in bb.values())
        runs = sum(x.get('runs', 0) for x in bb.values())
        lc = sum(x.get('limit_cycles', 0) for x in bb.values())
        pair = {s: bb[s].get('best_vs_reference') for s in sp if s in bb}
        better = all(p is not None and p['counts'] and p['mean'] < 0 for p in pair.values())
        stds = [bb[s]['pitch_std_max'] for s in sp if s in bb and bb[s].get('pitch_std_max') is not None]
        amps = [bb[s]['amplitude_max'] for s in sp if s in bb and bb[s].get('amplitude_max') is not None]
        motion = (f'{lc} of {runs} runs there in a platform-pitch limit cycle'
                  + (f' (seed-mean pitch std up to {math.degrees(max(stds)):.2f}°, half-amplitude up to '
                     f'{math.degrees(max(amps)):.2f}°)' if stds and amps else ''))
        jtxt = '; best J there − OC3 J, paired over the seeds: ' + '; '.join(
            f'{N[s]} ' + ('—' if p is None else spread(p)) for s, p in pair.items())
        head = (f'{n} grid points above the DISCON-schedule boundary, {stopped} runs left the physical range; '
                f'{motion}{jtxt}')
        w = _window(ev, v)
        if w < LONG_RECORD:
            per[v] = (None, f'{w:g}-s records after the transient are too short to show the limit cycle (it builds '
                      f'up over 600-900 s; the full profile analyses >= {LONG_RECORD:g} s): not checked. {head}')
            continue
        ok = n > 0 and stopped == 0 and lc == 0 and better
        why = '' if ok else ('. Past the boundary the platform pitch goes into a limit cycle, which J (eq. 15) does '
                             'not see' if lc else '. Not lower than the OC3 gains by more than 2 standard errors'
                             if not better else '')
        per[v] = (ok, head + why)
    return {'beyond_boundary': per}


def _claim_fig8_trend(ev: Evidence) -> dict:
    """The verdict of claim fig8_trend: {variant: (bool|None, evidence)}."""
    vs, sp = ev.variants, ev.spars
    per = {}
    for v in vs:
        kp = [ev.opt(v, s)['kp'] for s in sp]
        Ti = [ev.opt(v, s)['Ti'] for s in sp]
        good = _mono(kp, False) and all(b <= a for a, b in zip(Ti, Ti[1:])) and Ti[0] > Ti[-1]
        others = []
        for name in ('grid', 'boundary-paper', 'boundary-discon', 'all'):
            ks = [ev.doc(v)['optimal'][s].get(name, {}).get('kp') for s in sp]
            if None not in ks:
                others.append(f'{SET_TEXT[name]}: k_p ' + ' / '.join(f'{k * 1e3:.2f}' for k in ks))
        per[v] = (good, f'{SET_TEXT[ev.use(v)]}: k_p ' + ' / '.join(f'{k * 1e3:.2f}' for k in kp) + 'e-3 s, T_i '
                  + ' / '.join(f'{t:.3g}' for t in Ti) + ' s; ' + ('; '.join(others)) +
                  ('' if good else '. k_p follows the linear boundary, which rises with the combi frequency '
                   'from spar 1 to 3'))
    return {'fig8_trend': per}


def _claim_oc3_like_spar2(ev: Evidence) -> dict:
    """The verdict of claim oc3_like_spar2: {variant: (bool|None, evidence)}."""
    if 'oc3' not in ev.st.get('linear-platform', {}):
        return {}                   # the linear stage ran without the OC3-Hywind reference
    sp = ev.spars
    o = ev.st['linear-platform']['oc3']
    per = {}
    for v in ev.variants:
        w = {s: ev.mode('platform', s, 'combi')['omega'] for s in sp}
        near = min(w, key=lambda s: abs(w[s] - o['combi']['omega']))
        per[v] = (near == 'spar2', f"OC3-Hywind combi {o['combi']['omega']:.3f} rad/s (ζ {o['combi']['zeta']:.3f}), "
                  f"nearest: {N[near]} ({w[near]:.3f} rad/s, strip theory)")
    return {'oc3_like_spar2': per}


def _claim_fig9_better(ev: Evidence) -> dict:
    """The verdict of claim fig9_better: {variant: (bool|None, evidence)}."""
    vs, sp = ev.variants, ev.spars
    per = {}
    for v in vs:
        track, settle = [], []
        for s in sp:
            g = ev.gust(v, s)
            r, o = g['reference'], g['optimal']
            track.append((s, o['rms_speed_error'] < r['rms_speed_error'],
                          f"{r['rms_speed_error'] * 30 / math.pi:.3f} → {o['rms_speed_error'] * 30 / math.pi:.3f} rpm"))
            settle.append((s, o['sigma_tower_top_abs_after'] < r['sigma_tower_top_abs_after'],
                           f"{r['sigma_tower_top_abs_after']:.3f} → {o['sigma_tower_top_abs_after']:.3f} m"))

        def say(lst, what):
            good = [N[s] for s, ok, _ in lst if ok]
            head = (f'{what} better on all spars' if len(good) == len(lst) else
                    f'{what} better on {", ".join(good) or "no spar"}, worse on '
                    + ', '.join(N[s] for s, ok, _ in lst if not ok))
            return head + ' (' + '; '.join(f'{N[s]} {t}' for s, _, t in lst) + ')'
        ok = all(x[1] for x in track) and all(x[1] for x in settle)
        why = '' if ok else ('. The optimum sits ON the linear boundary, where the combi mode has no linear damping '
                             'left: it trades platform damping for rotor-speed tracking')
        per[v] = (ok, say(track, 'rotor-speed tracking (RMS error from rated, OC3 → optimal)') + '; '
                  + say(settle, 'platform settling (σ of x_t,isys after the gust)') + why)
    return {'fig9_better': per}


def _claim_table2(ev: Evidence) -> dict:
    """The verdict of claims table2_omega, table2_zeta: {variant: (bool|None, evidence)}."""
    vs, sp = ev.variants, ev.spars
    per, perz = {}, {}
    for v in vs:
        wc = [ev.mode(v, s, 'combi')['omega'] for s in sp]
        zc = [ev.mode(v, s, 'combi')['zeta'] for s in sp]
        wd = [ev.dt(v, s)['omega'] for s in sp]
        zd = [ev.dt(v, s)['zeta'] for s in sp]
        order_w = sorted(range(len(sp)), key=lambda i: wc[i]) == sorted(range(len(sp)), key=lambda i: wd[i])
        per[v] = (order_w, 'combi ω ' + ' / '.join(f'{x:.3f}' for x in wc) + ', drivetrain ω '
                  + ' / '.join(f'{x:.3f}' for x in wd) + ' rad/s')
        same_order = sorted(range(len(sp)), key=lambda i: zc[i]) == sorted(range(len(sp)), key=lambda i: zd[i])
        falls = _mono(zc, False) and _mono(zd, False)
        perz[v] = (same_order and falls, 'combi ζ ' + ' / '.join(f'{x:.3f}' for x in zc) + ', drivetrain ζ '
                   + ' / '.join(f'{x:.2f}' for x in zd) + ('' if falls else
                                                          (': they move together but do not fall from spar 1 to 3'
                                                           if same_order else ': not in the same order')))
    return {'table2_omega': per, 'table2_zeta': perz}


def _claim_fig10(ev: Evidence) -> dict:
    """The verdict of claims fig10_spar1_best, fig10_damping: {variant: (bool|None, evidence)}."""
    vs, sp = ev.variants, ev.spars
    per, perd = {}, {}
    for v in vs:
        c = ev.cmp(v)
        if not c:
            per[v] = (None, 'not run for this variant (compare.variants)')
            perd[v] = (None, 'not run for this variant')
            continue
        prim = next(iter(c['summary']))          # the primary model (the study's first: 9-DOF as the paper)
        rk = c['ranking'][prim]
        ref = ev.cmp(v, 'reference')

        def line(runs, label, m=None):
            m = m or prim
            sm, r = runs['summary'][m], runs['ranking'][m]
            return (f"{label}: σ²(φ̇) = {' / '.join(_num(sm[s]['rotor_speed_var']) for s in sp)} (rad/s)², DEL = "
                    f"{' / '.join(_num(sm[s]['tower_base_del_unnormalized']) for s in sp)} N m (unnormalized) for "
                    f"spars {' / '.join(s[-1] for s in sp)}: lowest σ² {N[r['by_rotor_speed_var'][0]]}, lowest DEL "
                    f"{N[r['by_tower_base_del'][0]]}")
        text = line(c, f'{MODEL_TEXT.get(prim, prim)}, own optimal gains')
        for m in c['summary']:
            if m != prim:
                text += '; ' + line(c, f'{MODEL_TEXT.get(m, m)}, own optimal gains', m)
        if ref:
            rr = ref['ranking'][prim]
            text += '; ' + line(ref, f'{MODEL_TEXT.get(prim, prim)}, OC3 gains on every spar') + (
                ' (spar 1 best in both, as the paper): the higher optimal k_p of spars 2 and 3, which follow their '
                'higher linear boundary, buys them the lower rotor-speed variance'
                if rr['first_best_in_both'] and not rk['first_best_in_both'] else '')
        pr = c.get('paired', {}).get(prim)
        if pr is None:
            per[v] = (rk['first_best_in_both'], text)
        else:
            from .seed_spread import text as spread
            first = sp[0]
            qs = (('rotor_speed_var', 'σ²(φ̇)', 1.0, '(rad/s)²'), ('tower_base_del_unnormalized', 'DEL', 1e-6, 'MN m'))
            lower = all(p['counts'] and p['mean'] < 0 for q, _, _, _ in qs for p in pr[q].values())
            n_pairs = max((p['n'] for q, _, _, _ in qs for p in pr[q].values()), default=0)
            text += (f'. {N[first]} minus each other spar, paired over the same {n_pairs} cases (sea state, seed): '
                     + '; '.join(f'{lab} [{unit}] ' + ', '.join(f'{N[s]} {spread(p, sc)}' for s, p in pr[q].items())
                                 for q, lab, sc, unit in qs)
                     + ('' if lower else f': {N[first]} best in both counts only when lower than every other spar by '
                        'more than 2 standard errors'))
            per[v] = (rk['first_best_in_both'] and lower, text)
        zc = {s: ev.mode(v, s, 'combi')['zeta'] for s in sp}
        by_z = sorted(sp, key=lambda s: -zc[s])
        perd[v] = (by_z == rk['by_tower_base_del'] and by_z == rk['by_rotor_speed_var'],
                   f"open-loop ζ_combi, highest first: {', '.join(N[s] for s in by_z)} "
                   f"({' / '.join(f'{zc[s]:.3f}' for s in sp)})")
    return {'fig10_spar1_best': per, 'fig10_damping': perd}


#: the claims in the order of the report
_CLAIMS = (_claim_fig1_trends, _claim_fig4_modes, _claim_tower_above_onshore, _claim_rhp_zeros, _claim_fig6_poles,
           _claim_fig7_imag, _claim_fig7_Ti, _claim_beyond_boundary, _claim_fig8_trend, _claim_oc3_like_spar2,
           _claim_fig9_better, _claim_table2, _claim_fig10)


# ------------------------------------------------------------------------------------ blocks

def _table_summary(rows, vs) -> tuple[list, list]:
    head = ['quantity', 'paper'] + sum(([f'fwt, {LABEL.get(v, v)}', 'Δ'] for v in vs), []) + ['why they differ']
    body = []
    for r in rows:
        cells = [r['quantity'] + ('' if r['status'] == 'stated' else f' ({r["status"]})'),
                 _num(r['paper'], r['digits']) + (f' {r["unit"]}' if r['unit'] not in ('-', '') else '')]
        whys = {}
        prev = None
        for v in vs:
            x = r['values'].get(v)
            p = pct(x, r['paper'])
            if prev is not None and x == prev and x is not None:
                cells += ['=', '']
            else:
                cells += [_num(x, r['digits']), _pct_text(p)]
            prev = x
            if r['why'] and x is not None and (r['status'] != 'stated' or (p is not None and abs(p) > WHY_THRESHOLD)):
                w = r['why'](r, v, p) if callable(r['why']) else r['why']
                if w:
                    whys[v] = w
        if len(set(whys.values())) == 1 and (len(whys) == len(vs) or not callable(r['why'])):
            cells.append(next(iter(whys.values())))
        else:
            cells.append('; '.join(f'{LABEL.get(v, v)}: {w}' for v, w in whys.items()))
        body.append(cells)
    return head, body


def _verdict(b):
    return {True: 'reproduced', False: 'NOT reproduced', None: 'not checked'}[b]


def _claims_table(ev: Evidence) -> tuple[list, list]:
    vs = ev.variants
    head = ['claim (where)'] + [f'{LABEL.get(v, v)}' for v in vs] + ['evidence']
    body = []
    for c in claims(ev):
        texts = [c['verdict'][v][1] for v in vs]
        ev_text = texts[0] if len(set(texts)) == 1 else \
            ' | '.join(f'{LABEL.get(v, v)}: {t}' for v, t in zip(vs, texts))
        body.append([f'{c["text"]} ({c["where"]})'] + [_verdict(c['verdict'][v][0]) for v in vs] + [ev_text])
    return head, body


# ------------------------------------------------------------------------------------ the report's context

def summary_table(chain: dict) -> tuple[list, list]:
    """The summary table (paper vs fwt) as (head, body) cells."""
    ev = Evidence(chain)
    return _table_summary(summary_rows(ev), ev.variants)


def _relative(chain: dict, text: str) -> str:
    """``text`` with the output folder's absolute path taken out of the file names in it (paths in the
    report are relative to the output folder; a compare stage computed before that rule stored one)."""
    out = chain.get('out')
    return text.replace(out.rstrip(os.sep) + os.sep, '') if out else text


def _three_optima(ev: Evidence) -> dict:
    """The three optima of every variant and spar (issue 19: unconstrained, on the linear boundary of the sweep's
    schedule, under the platform-motion limit) with their platform-motion and pitch-duty figures, as table cells."""
    head = ['variant', 'spar', 'optimum', 'k_p [1e-3 s]', 'T_i [s]', 'J ± seed std', 'σβ_p [°]', 'max|β_p| [°]',
            'limit cycle (seeds)', 'pitch travel [rad/h]', 'at rate limit', 'at fine pitch']
    body, limits = [], {}
    for v in ev.variants:
        doc = ev.doc(v)
        sched = doc['grid']['schedule']
        lim = doc.get('motion_limit')
        limits[v] = None if lim is None else {'pitch_std_deg': math.degrees(lim['platform_pitch_std']),
                                              'no_limit_cycle': lim['no_limit_cycle'], 'window': _window(ev, v)}
        for s in ev.spars:
            o = doc['optimal'][s]
            for label, key in (('unconstrained', 'all'), (f'on the {sched} boundary', f'boundary-{sched}'),
                               ('under the platform-motion limit', 'motion-limit'), ('OC3 gains', None)):
                p = doc['reference']['per_spar'].get(s) if key is None else o.get(key)
                if p is None:
                    body.append([LABEL.get(v, v), N[s], label] + ['—'] * 9)
                    continue
                m = 'platform_pitch_std' in p and p['platform_pitch_std'] is not None
                deg = (lambda x: '—' if x is None else f'{math.degrees(x):.2f}')      # noqa: E731
                body.append([LABEL.get(v, v), N[s], label, f'{p["kp"] * 1e3:.2f}', f'{p["Ti"]:.3g}',
                             f'{_num(p["J"])} ± {_num(p.get("J_std"))}',
                             deg(p.get('platform_pitch_std')) if m else '—',
                             deg(p.get('platform_pitch_max_seeds')) if m else '—',
                             (f'{p["limit_cycles"]} of {p["n_seeds"]}' if _window(ev, v) >= LONG_RECORD
                              else 'not decided (short)') if m else '—',
                             _num(p.get('pitch_travel_per_hour')) if m else '—',
                             f'{100 * p["pitch_rate_limit_fraction"]:.2f} %' if m else '—',
                             f'{100 * p["fine_pitch_fraction"]:.1f} %' if m else '—'])
    return {'table': (head, body), 'limits': limits, 'long_record': LONG_RECORD}


def report_context(chain: dict, baseline_note: str | None = None) -> dict:
    """Everything the report templates show, section by section: numbers (SI units as in the stage data, unless
    a key names another), the summary and claims tables as cells, and the figures' paths."""
    ev = Evidence(chain)
    vs, sp, st = ev.variants, ev.spars, ev.st
    d0 = ev.doc(vs[0])
    cmp0 = next((st[k] for k in st if k.startswith('compare-')), None)
    design = st['design']
    t1_paper = {s: (value('table1', 'draft', s), value('table1', 'system_mass', s)) for s in sp}
    modes = [(name, key, ref) for name, key, ref in (
        ('surge ω [rad/s]', ('surge', 'omega'), [0.045]),
        ('combi ω [rad/s]', ('combi', 'omega'), value('table2', 'combi_omega')),
        ('combi ζ [-]', ('combi', 'zeta'), value('table2', 'combi_zeta')),
        ('tower ω [rad/s]', ('tower', 'omega'), [2.9]))]
    Tis = [t for t, _ in ev.lin(vs[0], sp[0])['boundary']['paper']]
    damping_fig = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'docs', 'figures',
                               'surge_limit_cycle.png')
    sets = ('grid', 'boundary-paper', 'boundary-discon', 'all')
    imp = [ev.t2(vs[0], s).get('implied_by_paper') for s in sp]
    return {
        'label': LABEL, 'N': N, 'set_text': SET_TEXT, 'variants': vs, 'spars': sp,
        'figures': {k: x.get('figures', {}) for k, x in st.items()},
        'run': {'quick': chain['quick'], 'fwt_version': chain['written_by']['fwt_version'],
                'code_sha256': chain['written_by']['code_sha256'], 'study': chain['config']['path'],
                'wall_time': chain['wall_time'], 'computed': sum(not x['reused'] for x in chain['log']),
                'reused': [x['stage'] for x in chain['log'] if x['reused']], 'log': chain['log'],
                'sweep': d0, 'compare_duration': cmp0['duration'] if cmp0 else None},
        'summary': _table_summary(summary_rows(ev), vs),
        'claims': _claims_table(ev),
        'design': {'C55': design['C55'],
                   'spars': [dict(design['spars'][s], spar=s, paper_draft=t1_paper[s][0], paper_mass=t1_paper[s][1])
                             for s in sp]},
        'linear': {'modes': [{'name': name, 'fwt': [ev.mode(v, s, key[0]).get(key[1], math.nan) for s in sp for v in vs],
                              'paper': ref} for name, key, ref in modes],
                   'Ti': Tis,
                   'boundary': [[ev.lin(v, s)['boundary'][sch][i][1] for v in vs for s in sp for sch in ('paper', 'discon')]
                                for i in range(len(Tis))]},
        'damping': {'rows': [{'variant': v, 'spar': s, 'surge': ev.lin(v, s)['surge_pole'],
                              'optimal': ev.t2(v, s)['sets'].get(ev.use(v), {}).get('surge_discon')}
                             for v in vs for s in sp if ev.lin(v, s).get('surge_pole')],
                    'figure': damping_fig if os.path.exists(damping_fig) else None},
        'three': _three_optima(ev),
        'optimize': {'sets': sets,
                     'rows': [{'variant': v, 'spar': s, 'optima': [ev.doc(v)['optimal'][s].get(n) for n in sets],
                               'reference': ev.doc(v)['reference']['per_spar'].get(s)} for v in vs for s in sp]},
        'table2': {'spars': [{'spar': s, 'paper_combi': (value('table2', 'combi_omega', s), value('table2', 'combi_zeta', s)),
                              'combi': [ev.mode(v, s, 'combi') for v in vs],
                              'paper_dt': (value('table2', 'drivetrain_omega', s), value('table2', 'drivetrain_zeta', s)),
                              'dt': [ev.dt(v, s) for v in vs]} for s in sp],
                   'implied': imp if all(imp) else None},
        'gust': [dict(ev.gust(v, s)[lab], variant=v, spar=s, gains='OC3' if lab == 'reference' else 'optimal',
                      rms_speed_error_rpm=ev.gust(v, s)[lab]['rms_speed_error'] * 30 / math.pi)
                 for v in vs for s in sp for lab in ('reference', 'optimal')],
        'compare': [dict(st[f'compare-{v}'], variant=v, gains_source=_relative(chain, st[f'compare-{v}']['gains_source']))
                    for v in vs if st.get(f'compare-{v}')],
        'codesign': codesign_context(st.get('codesign')),
        'baseline_note': baseline_note,
    }


# ------------------------------------------------------------------------------------ beyond the paper (issue 19)

def _se_text(v, se, scale, spec) -> str:
    s = format(v * scale, spec)
    return s + (f' ± {format(se * scale, spec)}' if se is not None and math.isfinite(se) else '')


def _violations(e: dict) -> list[str]:
    return [k for k, v in (e.get('constraints') or {}).items() if v is not None and v > 0]


def codesign_context(c: dict | None) -> dict | None:
    """The chapter "beyond the paper": the front table, the paper spars on the same axes with the paired comparisons
    that decide whether a retuned hull between them dominates them (a difference counts beyond 2 standard errors of
    the seed-paired differences, fwt_studies.codesign.paired), the re-evaluation with the second model."""
    if not c:
        return None
    from .codesign import paired
    objs = (('rotor_speed_var', 1e3, '.3f'), ('tower_base_del', 1e-8, '.4f'), ('hull_mass', 1e-6, '.3f'))
    free = c['settings']['free_variables']

    def row(tag, e):
        d, o, se, fg = e['design'], e['objectives'], e['std_error'], e['figures']
        return ([tag, f"{d['radius']:.3f}", f"{fg['draft']:.1f}"]
                + ([f"{d['C55'] / 1e9:.3f}"] if 'C55' in free else [])
                + [f"{d['kp'] * 1e3:.2f}", f"{d['Ti']:.1f}"] + ([f"{d['k_nv']:.4f}"] if 'k_nv' in free else [])
                + [_se_text(o[k], se.get(k) if k != 'hull_mass' else None, s, spec) for k, s, spec in objs]
                + [f"{math.degrees(fg['pitch_std']):.2f}", f"{fg['limit_cycle_growth']:.2f}"])
    head = (['design', 'R [m]', 'draft [m]'] + (['C55 [GN m/rad]'] if 'C55' in free else [])
            + ['k_p [1e-3 s]', 'T_i [s]'] + (['k_nv [rad/(m/s)]'] if 'k_nv' in free else [])
            + ['σ²(φ̇) [1e-3 (rad/s)²]', 'DEL [1e8 N m]', 'hull mass [1e6 kg]', 'pitch std [°]', 'envelope growth'])
    front = c['front']
    best = c['best_compromise']
    body = [row(f'#{i}' + (' (best compromise)' if i == best else ''), e) for i, e in enumerate(front)]
    radii = [p['design']['radius'] for p in c['paper_spars']]
    lo, hi = (min(radii), max(radii)) if radii else (math.nan, math.nan)
    spars, verdicts = [], []
    for p in c['paper_spars']:
        spars.append(row(N.get(p['spar'], p['spar']) + ' (own gains)', p))
        sig = p['significantly_dominated_by']
        between = [i for i in sig if lo < front[i]['design']['radius'] < hi]
        viol = _violations(p)
        if sig:
            # the strongest dominating design: the largest summed relative gain
            def gain(i):
                return sum((p['objectives'][k] - front[i]['objectives'][k]) / p['objectives'][k] for k, _, _ in objs)
            i = max(sig, key=gain)
            f = front[i]
            parts = []
            for k, s, spec in objs:
                pr = paired(f, p, k) if k != 'hull_mass' else {'diff': f['objectives'][k] - p['objectives'][k], 'se': 0.0}
                rel = 100 * pr['diff'] / p['objectives'][k]
                parts.append(f"{k.replace('_', ' ')} {rel:+.1f} %" + (f" (± {100 * pr['se'] / p['objectives'][k]:.1f} %)"
                                                                      if k != 'hull_mass' else ''))
            inside = (f', {len(between)} of them with a radius between the paper spars ({lo:g}-{hi:g} m)'
                      if between else '')
            text = (f"dominated beyond 2 paired standard errors by {len(sig)} front design(s){inside}; e.g. #{i} "
                    f"(R = {f['design']['radius']:.2f} m, k_p = {f['design']['kp'] * 1e3:.2f}e-3 s, "
                    f"T_i = {f['design']['Ti']:.1f} s): " + ', '.join(parts))
        elif p['dominated_by']:
            text = (f"dominated by {len(p['dominated_by'])} front design(s), none beyond 2 paired standard errors: "
                    'not a significant improvement')
        else:
            text = 'not dominated by any feasible design evaluated' + (' (on the front)' if p['on_front'] else '')
        if viol:
            text += f"; but the spar itself violates {', '.join(viol)}, so it is not on the (feasible) front"
        verdicts.append({'spar': N.get(p['spar'], p['spar']), 'text': text, 'feasible': p['feasible'],
                         'significantly_dominated': bool(sig), 'between': bool(between)})
    r = c.get('recheck')
    recheck = None
    if r:
        recheck = {'model': MODEL_TEXT.get(r['model'], r['model']), 'n': len(r['front']),
                   'feasible': r['still_feasible'], 'non_dominated': r['still_non_dominated'],
                   'rows': [row(f"#{x['index']}", x) for x in r['front']]
                   + [row(N.get(x['spar'], x['spar']) + ' (own gains)', x) for x in r['paper_spars']],
                   'spars': [{'spar': N.get(x['spar'], x['spar']), 'dominated': len(x['dominated_by']),
                              'significant': len(x['significantly_dominated_by'])} for x in r['paper_spars']]}
    s = c['settings']
    return {'head': head, 'front': body, 'spars': spars, 'verdicts': verdicts, 'recheck': recheck,
            'points': _scatter_points(front, c['paper_spars'], best),
            'best': row(f'#{best}', front[best]) if front else None,
            'model': MODEL_TEXT.get(c['model'], c['model']), 'evaluations': c['evaluations'],
            'population': s['optimizer']['population'], 'generations': s['optimizer']['generations'],
            'seeds': s['seeds'], 'cases': [f"{x['wind']:g} m/s, Hs {x['Hs']:g} m, Tp {x['Tp']:g} s"
                                           for x in s['sea_states']],
            'duration': s['duration'], 'transient': s['transient'], 'free': free, 'variables': s['variables'],
            'constraints': s['constraints'], 'wall_time': c['timings'].get('total'), 'results_file': c['results_file']}


def _scatter_points(front: list, spars: list, best: int) -> list[dict]:
    """The points of the report's hover plot (σ²(φ̇) against the DEL): x, y in [0, 1] over the shown points, the
    kind (front, best, spar) and the design behind the point as one line of text."""
    pts = [(f'#{i}' + (' best compromise' if i == best else ''), 'best' if i == best else 'front', e)
           for i, e in enumerate(front)] + [(N.get(p['spar'], p['spar']) + ' (own gains)', 'spar', p) for p in spars]
    pts = [(a, k, e) for a, k, e in pts if all(isinstance(e['objectives'][q], (int, float)) and
                                               math.isfinite(e['objectives'][q]) for q in ('rotor_speed_var',
                                                                                            'tower_base_del'))]
    if not pts:
        return []
    xs = [e['objectives']['rotor_speed_var'] for _, _, e in pts]
    ys = [e['objectives']['tower_base_del'] for _, _, e in pts]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    out = []
    for (label, kind, e), x, y in zip(pts, xs, ys):
        d = e['design']
        text = (f"{label}: R = {d['radius']:.3f} m, draft {e['figures']['draft']:.1f} m, k_p = {d['kp'] * 1e3:.2f}e-3 s, "
                f"T_i = {d['Ti']:.1f} s; σ²(φ̇) = {x * 1e3:.3f}e-3 (rad/s)², DEL = {y / 1e8:.4f}e8 N m, hull mass "
                f"{e['objectives']['hull_mass'] / 1e6:.3f}e6 kg")
        out.append({'x': (x - x0) / (x1 - x0) if x1 > x0 else 0.5, 'y': (y - y0) / (y1 - y0) if y1 > y0 else 0.5,
                    'kind': kind, 'text': text})
    return out
