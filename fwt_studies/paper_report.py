"""The report of ``fwt paper``: every number the paper states beside fwt's, every claim decided.

The report is built once as a list of blocks (headings, paragraphs, lists, tables, figures) and written
twice: ``report.md`` (figures as relative links) and a self-contained ``report.html`` (figures embedded
as base64 PNG), so that a reviewer opens one file.  The paper's numbers come from
config/paper/sandner2014.yaml (fwt_studies.paper_data), fwt's from the stages of fwt_studies.paper.
"""
from __future__ import annotations

import base64
import html
import math
import os
import re

from .paper_data import SPARS, leaf, paper, value

LABEL = {'platform': 'strip theory', 'strip_theory': 'strip theory', 'table1': 'Table 1 set'}
MODEL_TEXT = {'4dof': '4-DOF model', '9dof': '9-DOF model'}
SET_TEXT = {'grid': 'best on the grid', 'boundary-paper': 'on the eq. 14 boundary',
            'boundary-discon': 'on the DISCON-schedule boundary', 'all': 'overall'}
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
    rows = []
    d = ev.st['design']['spars']
    vs = ev.variants
    both = lambda f: {v: f(v) for v in vs}                      # noqa: E731
    same = lambda x: {v: x for v in vs}                         # noqa: E731
    t1 = paper()['table1']
    for s in ev.spars:
        rows.append(_row(f'draft_{s}', f'draft l_spar, {N[s]}', t1['draft']['where'],
                         value('table1', 'draft', s), same(d[s]['draft_hull_model']), 'm',
                         why='fwt\'s hull mass model (steel wall 0.06 m, ballast 2500 kg/m³), the paper publishes none'))
    for s in ev.spars:
        rows.append(_row(f'mass_{s}', f'system mass m_FWT, {N[s]}', t1['system_mass']['where'],
                         value('table1', 'system_mass', s), same(d[s]['system_mass']), 'kg',
                         why='hull mass model, as the draft'))
    rows.append(_row('c11', 'mooring stiffness c11', t1['mooring_c11']['where'], value('table1', 'mooring_c11'),
                     same(d[ev.spars[0]]['mooring_c11']), 'N/m'))
    rows.append(_row('cd', 'Morison drag coefficient C_D', t1['drag_coefficient']['where'],
                     value('table1', 'drag_coefficient'), same(d[ev.spars[0]]['drag_coefficient']), '-'))
    for s in ev.spars:
        rows.append(_row(f'A11_{s}', f'added mass A11, {N[s]}', t1['A11']['where'], value('table1', 'A11'),
                         both(lambda v: d[s]['added_mass'][v]['A11']), 'kg',
                         why='Table 1 gives one A11 for all spars (ρV of spar 1); strip theory gives each spar its own ρV·C_M'))
    for s in ev.spars:
        rows.append(_row(f'A55_{s}', f'added inertia A55 about the platform CM, {N[s]}', t1['A55']['where'],
                         value('table1', 'A55'), both(lambda v: d[s]['added_mass'][v]['A55_cm']), 'kg m²',
                         why='Table 1 gives one A55 for all spars; strip theory about each platform CM falls with the draft'))
    rows.append(_row('C55', 'hydrostatic stiffness C55 of the design space', leaf('fig1', 'C55')['where'],
                     value('fig1', 'C55'), same(ev.st['design']['C55']), 'N m/rad'))
    lin = paper()['linear']
    for s in ev.spars:
        rows.append(_row(f'surge_{s}', f'ω_surge, {N[s]}', lin['surge_omega']['where'], value('linear', 'surge_omega'),
                         both(lambda v: ev.mode(v, s, 'surge').get('omega')), 'rad/s',
                         why='2π/√((m + A11)/c11) with one c11: the paper\'s single value fits the heaviest spar 3 only'))
    t2 = paper()['table2']
    for s in ev.spars:
        rows.append(_row(f'combi_w_{s}', f'ω_combi (open loop), {N[s]}', t2['combi_omega']['where'],
                         value('table2', 'combi_omega', s), both(lambda v: ev.mode(v, s, 'combi').get('omega')),
                         'rad/s', why=_why_combi_w))
    ct = leaf('linear', 'combi_omega_text')
    rows.append(_row('combi_text', 'ω_combi, the text\'s round figure for all spars (mean of fwt\'s three)',
                     ct['where'], ct['value'],
                     both(lambda v: sum(ev.mode(v, s, 'combi')['omega'] for s in ev.spars) / len(ev.spars)),
                     'rad/s', why='the text rounds; its own Table 2 gives 0.19-0.23 rad/s (rows above)'))
    for s in ev.spars:
        rows.append(_row(f'combi_z_{s}', f'ζ_combi (open loop), {N[s]}', t2['combi_zeta']['where'],
                         value('table2', 'combi_zeta', s), both(lambda v: ev.mode(v, s, 'combi').get('zeta')),
                         '-', why=_why_combi_z))
    for s in ev.spars:
        rows.append(_row(f'tower_{s}', f'ω_tower (floating), {N[s]}', lin['tower_omega']['where'],
                         value('linear', 'tower_omega'), both(lambda v: ev.mode(v, s, 'tower').get('omega')),
                         'rad/s', why='one-DOF rigid tower on a hinge spring tuned to the fixed-base frequency; '
                         'afloat it couples with the platform pitch inertia, which differs by spar and variant'))
    rows.append(_row('tower_onshore', 'ω_tower, fixed base', lin['tower_omega_onshore']['where'],
                     value('linear', 'tower_omega_onshore'),
                     same(ev.lin(vs[0], ev.spars[0])['tower_fixed_base_omega']), 'rad/s'))
    f7 = leaf('linear', 'fig7_combi_imag_range')
    s1 = ev.spars[0]
    rows.append(_row('fig7_imag', f'Im(λ_combi) on the boundary, {N[s1]} (middle of the Fig. 7 axis)', f7['where'],
                     0.5 * sum(f7['value']), both(lambda v: _imag_on_boundary(ev, v, s1)), 'rad/s', status='read',
                     why='follows ω_combi (row above)'))
    for s in ev.spars:
        rows.append(_row(f'dt_w_{s}', f'drivetrain ω (closed loop, optimal gains), {N[s]}',
                         t2['drivetrain_omega']['where'], value('table2', 'drivetrain_omega', s),
                         both(lambda v: ev.dt(v, s)['omega']), 'rad/s', why=_why_dt))
    for s in ev.spars:
        rows.append(_row(f'dt_z_{s}', f'drivetrain ζ (closed loop, optimal gains), {N[s]}',
                         t2['drivetrain_zeta']['where'], value('table2', 'drivetrain_zeta', s),
                         both(lambda v: ev.dt(v, s)['zeta']), '-', why=_why_dt))
    f8 = paper()['fig8']
    for s in ev.spars:
        rows.append(_row(f'kp_{s}', f'optimal k_p, {N[s]}', f8['optimal_kp']['where'], value('fig8', 'optimal_kp', s),
                         both(lambda v: ev.opt(v, s)['kp']), 's', status='inferred', why=_why_kp, digits=4))
    for s in ev.spars:
        rows.append(_row(f'J_{s}', f'cost J at the optimum, {N[s]} (Fig. 8 axis 0.6 ... 1)', f8['cost_range']['where'],
                         0.5 * sum(f8['cost_range']['value']), both(lambda v: ev.opt(v, s)['J']), '-', status='read',
                         why=f"an axis range, not a value; J is a variance over {ev.doc(vs[0])['settings']['duration']:g}-s "
                         'records of fwt\'s own turbulence seeds: the order of magnitude agrees'))
    f9 = leaf('fig9', 'overshoot')
    for s in ev.spars:
        rows.append(_row(f'eog_ref_{s}', f'EOG rotor-speed overshoot, OC3 gains, {N[s]}', f9['where'], f9['value'],
                         both(lambda v: ev.gust(v, s)['reference']['overshoot']), '-'))
    for s in ev.spars:
        rows.append(_row(f'eog_opt_{s}', f'EOG rotor-speed overshoot, optimal gains, {N[s]}', f9['where'], f9['value'],
                         both(lambda v: ev.gust(v, s)['optimal']['overshoot']), '-',
                         why='the paper does not say which gains its "about 15 %" is for; fwt\'s optimal k_p is 2-3 times the '
                         'OC3 one and regulates the gust better'))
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
    out = []
    cl = paper().get('claims', {})
    vs = ev.variants
    sp = ev.spars

    def add(cid, per_variant: dict):
        c = cl[cid]
        out.append({'id': cid, 'text': c['text'], 'where': c['where'], 'verdict': per_variant})

    curve = ev.st['design']['curve']
    ok = (_mono([x['draft'] for x in curve], False) and _mono([x['system_mass'] for x in curve], True)
          and _mono([x['I22_total'] for x in curve], False) and _mono([x['T55'] for x in curve], False))
    t55 = [x['T55'] for x in curve]
    add('fig1_trends', {v: (ok, f'over R = {curve[0]["radius"]:g} ... {curve[-1]["radius"]:g} m: draft '
                            f'{curve[0]["draft"]:.0f} → {curve[-1]["draft"]:.0f} m, T55 {t55[0]:.1f} → {t55[-1]:.1f} s '
                            '(Fig. 1 uses strip theory for every variant)') for v in vs})
    per = {}
    for v in vs:
        have = all({'surge', 'combi', 'tower'} <= set(ev.lin(v, s)['modes']) for s in sp)
        per[v] = (have, 'surge, combi and tower modes for every spar: ' + '; '.join(
            f"{N[s]} {ev.mode(v, s, 'surge')['omega']:.3f} / {ev.mode(v, s, 'combi')['omega']:.3f} / "
            f"{ev.mode(v, s, 'tower')['omega']:.2f} rad/s" for s in sp))
    add('fig4_modes', per)
    per = {}
    for v in vs:
        r = [ev.mode(v, s, 'tower')['omega'] / ev.lin(v, s)['tower_fixed_base_omega'] for s in sp]
        per[v] = (all(x > 1.0 for x in r), f'floating/fixed-base ratio {min(r):.2f} ... {max(r):.2f} '
                  f'(paper 2.9/2.3 = {2.9 / 2.3:.2f})')
    add('tower_above_onshore', per)
    per = {}
    for v in vs:
        z = {s: [x for x in ev.lin(v, s)['rhp_zeros'] if x[1] > 0] for s in sp}
        wz = any(ev.lin(v, s)['wind_rhp_zeros'] for s in sp)
        near = '; '.join(f"{N[s]} " + ', '.join(f'{a:+.4f}±{b:.3f}j' for a, b in z[s]) for s in sp)
        per[v] = (all(z[s] for s in sp),
                  f'in the loop the PI closes (θ → φ̇): {near}, one pair next to the combi mode; '
                  + ('also' if wz else 'none') + ' in G(v → x_t,isys) of Fig. 4, whose open loop holds the pitch '
                  '(∂F_a/∂v > 0 there; ∂F_a/∂v < 0 only along the regulated operating curve)')
    add('rhp_zeros', per)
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
    add('fig6_poles', per)
    per = {}
    for v in vs:
        good = all(_mono([p[1] for p in c['poles']], True) for s in sp for c in ev.lin(v, s)['fig7'].values())
        per[v] = (good, 'Im(λ_combi) rises with k_p on every T_i curve of every spar' if good else
                  'Im(λ_combi) does not rise with k_p on every curve')
    add('fig7_imag', per)
    per = {}
    for v in vs:
        txt, good = [], True
        for s in sp:
            b = ev.lin(v, s)['boundary']['paper']
            ks = [k for _, k in b]
            good &= all(k2 >= k1 for k1, k2 in zip(ks, ks[1:]))
            txt.append(f'{N[s]} {ks[0] * 1e3:.2f} → {ks[-1] * 1e3:.2f}e-3 s')
        per[v] = (good, f'eq. 14 boundary from T_i = {b[0][0]:g} to {b[-1][0]:g} s: ' + ', '.join(txt))
    add('fig7_Ti', per)
    per = {}
    for v in vs:
        bb = ev.st[f'optimize-{v}']['beyond_boundary']
        ref = ev.doc(v)['reference']['per_spar']
        n = sum(x['points'] for x in bb.values())
        stopped = sum(x['stopped'] for x in bb.values())
        better = all(bb[s]['J_min'] is not None and bb[s]['J_min'] < ref[s]['J'] for s in sp if s in bb)
        per[v] = (n > 0 and stopped == 0 and better,
                  f'{n} grid points above the DISCON-schedule boundary, {stopped} runs left the physical range; the '
                  'best of them beats the OC3 gains on every spar' if better else 'not better than the OC3 gains')
    add('beyond_boundary', per)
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
    add('fig8_trend', per)
    per = {}
    if 'oc3' in ev.st.get('linear-platform', {}):
        o = ev.st['linear-platform']['oc3']
        for v in vs:
            w = {s: ev.mode('platform', s, 'combi')['omega'] for s in sp}
            near = min(w, key=lambda s: abs(w[s] - o['combi']['omega']))
            per[v] = (near == 'spar2', f"OC3-Hywind combi {o['combi']['omega']:.3f} rad/s (ζ {o['combi']['zeta']:.3f}), "
                      f"nearest: {N[near]} ({w[near]:.3f} rad/s, strip theory)")
        add('oc3_like_spar2', per)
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
    add('fig9_better', per)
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
    add('table2_omega', per)
    add('table2_zeta', perz)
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
        per[v] = (rk['first_best_in_both'], text)
        zc = {s: ev.mode(v, s, 'combi')['zeta'] for s in sp}
        by_z = sorted(sp, key=lambda s: -zc[s])
        perd[v] = (by_z == rk['by_tower_base_del'] and by_z == rk['by_rotor_speed_var'],
                   f"open-loop ζ_combi, highest first: {', '.join(N[s] for s in by_z)} "
                   f"({' / '.join(f'{zc[s]:.3f}' for s in sp)})")
    add('fig10_spar1_best', per)
    add('fig10_damping', perd)
    return out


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


def build_blocks(chain: dict, baseline_note: str | None = None) -> list:
    ev = Evidence(chain)
    vs = ev.variants
    B = []
    prof = 'quick (reduced: fewer seeds, shorter runs, coarser grid)' if chain['quick'] else 'full'
    B.append(('h', 1, 'fwt beside Sandner et al., "Integrated optimization of floating wind turbine systems" (OMAE 2014)'))
    reused = [x['stage'] for x in chain['log'] if x['reused']]
    ran = [x for x in chain['log'] if not x['reused']]
    B.append(('p', f'Profile: **{prof}**. fwt {chain["written_by"]["fwt_version"]}, source '
                   f'`{chain["written_by"]["code_sha256"][:12]}`, study `{chain["config"]["path"]}`. Added-mass '
                   f'variants side by side: ' + ', '.join(f'**{LABEL.get(v, v)}** (`added_mass: {v}`)' for v in vs)
                   + f'. Wall time of this call {chain["wall_time"]:.0f} s; {len(ran)} stages computed'
                   + (f', {len(reused)} reused (inputs unchanged): ' + ', '.join(reused) if reused else '') + '.'))
    if chain['quick']:
        d0 = ev.doc(vs[0])
        cmp0 = next((ev.st[k] for k in ev.st if k.startswith('compare-')), None)
        B.append(('p', 'The quick profile is a regression check (test/baselines/paper_quick.yaml), not the science: '
                       f"its {d0['settings']['duration']:g}-s sweeps with {len(d0['seeds'])} seed(s) on a "
                       f"{d0['grid']['n_kp']} × {d0['grid']['n_Ti']} grid"
                       + (f" and {cmp0['duration']:g}-s comparison runs" if cmp0 else '')
                       + ' move the optima and the DELs (the unnormalized DEL grows as T^(1/4)). Run `fwt paper` '
                       'for the full chain.'))
    B.append(('p', 'Every paper number comes from `config/paper/sandner2014.yaml`, with where it stands in the paper; '
                   '"read" marks a value read off a figure axis, "inferred" one deduced from the paper (the note in '
                   'the file says how). Δ = (fwt − paper)/paper. SI units; rpm and degrees only where labelled.'))
    B.append(('h', 2, 'Summary: the paper\'s numbers beside fwt\'s'))
    rows = summary_rows(ev)
    head, body = _table_summary(rows, vs)
    B.append(('table', head, body))
    B.append(('h', 2, 'The paper\'s claims: reproduced or not'))
    cl = claims(ev)
    head = ['claim (where)'] + [f'{LABEL.get(v, v)}' for v in vs] + ['evidence']
    body = []
    for c in cl:
        texts = [c['verdict'][v][1] for v in vs]
        ev_text = texts[0] if len(set(texts)) == 1 else \
            ' | '.join(f'{LABEL.get(v, v)}: {t}' for v, t in zip(vs, texts))
        body.append([f'{c["text"]} ({c["where"]})'] + [_verdict(c['verdict'][v][0]) for v in vs] + [ev_text])
    B.append(('table', head, body))
    B += _section_design(ev)
    B += _section_linear(ev)
    B += _section_damping(ev)
    B += _section_optimize(ev)
    B += _section_table2(ev)
    B += _section_gust(ev)
    B += _section_compare(ev)
    B += _section_provenance(chain)
    if baseline_note:
        B.append(('p', baseline_note))
    return B


def _fig(ev, stage, key, caption):
    p = ev.st[stage].get('figures', {}).get(key)
    return [('fig', p, caption)] if p else []


def _section_design(ev):
    d = ev.st['design']
    B = [('h', 2, 'Table 1 and Fig. 1: spars of equal hydrostatic stiffness')]
    B.append(('p', f'C55 = {d["C55"]:.3g} N m/rad for every radius (eq. 1); drafts by root finding with fwt\'s hull mass '
                   'model; I22 + I22a about the system CM with strip-theory added inertia (C_M = 1) and T55 of eq. 2. '
                   'Fig. 1\'s garbled T55 axis (40-60 s) does not fit eq. 2 with its own inertia axis (20-29 s); fwt '
                   'follows eq. 2.'))
    head = ['', 'R [m]', 'draft: paper / fwt [m]', 'mass: paper / fwt [1e6 kg]', 'I22 + I22a [1e10 kg m²]', 'T55 [s]'] \
        + [f'A11 / A55,CM, {LABEL.get(v, v)} [1e6 kg / 1e10 kg m²]' for v in ev.variants]
    body = []
    for s in ev.spars:
        x = d['spars'][s]
        body.append([N[s], f'{x["radius"]:g}', f'{value("table1", "draft", s):.1f} / {x["draft_hull_model"]:.1f}',
                     f'{value("table1", "system_mass", s) / 1e6:.1f} / {x["system_mass"] / 1e6:.2f}',
                     f'{x["I22_total"] / 1e10:.2f}', f'{x["T55"]:.1f}']
                    + [f'{x["added_mass"][v]["A11"] / 1e6:.2f} / {x["added_mass"][v]["A55_cm"] / 1e10:.2f}'
                       for v in ev.variants])
    B.append(('table', head, body))
    B += _fig(ev, 'design', 'fig1', 'Fig. 1: draft, system mass, pitch inertia and eigenperiod over the radius; '
                                    'dots: the three spars of Table 1.')
    return B


def _section_linear(ev):
    vs, sp = ev.variants, ev.spars
    B = [('h', 2, 'Fig. 4, 6, 7 and Table 2 (open loop): the linearized model at 16 m/s')]
    head = ['mode'] + [f'{N[s]}, {LABEL.get(v, v)}' for s in sp for v in vs] + ['paper']
    body = []
    for name, key in (('surge ω [rad/s]', ('surge', 'omega')), ('combi ω [rad/s]', ('combi', 'omega')),
                      ('combi ζ [-]', ('combi', 'zeta')), ('tower ω [rad/s]', ('tower', 'omega'))):
        refs = {('surge', 'omega'): '0.045', ('tower', 'omega'): '2.9',
                ('combi', 'omega'): ' / '.join(f'{x:g}' for x in value('table2', 'combi_omega')),
                ('combi', 'zeta'): ' / '.join(f'{x:g}' for x in value('table2', 'combi_zeta'))}
        body.append([name] + [f'{ev.mode(v, s, key[0]).get(key[1], math.nan):.3f}' for s in sp for v in vs]
                    + [refs[key]])
    B.append(('table', head, body))
    B.append(('p', 'Which paper trends each variant reproduces: with **strip theory** the combi frequencies match '
                   'Table 2 (within 6 %) and rise from spar 1 to 3 as in the paper, but ζ_combi is flat (about 0.11); '
                   'with the **Table 1 set** ζ_combi falls from spar 1 to 3 as the paper\'s 0.108 / 0.094 / 0.087 '
                   'does, but ω_combi is 14-18 % low (the same A55 about each platform CM is a larger inertia about '
                   'the system CM than strip theory gives).'))
    head = ['T_i [s]'] + [f'{N[s]}, {LABEL.get(v, v)}, {sch}' for v in vs for s in sp for sch in ('eq. 14', 'DISCON')]
    body = []
    Tis = [t for t, _ in ev.lin(vs[0], sp[0])['boundary']['paper']]
    for i, Ti in enumerate(Tis):
        body.append([f'{Ti:g}'] + [f"{ev.lin(v, s)['boundary'][sch][i][1] * 1e3:.2f}" for v in vs for s in sp
                                   for sch in ('paper', 'discon')])
    B.append(('p', 'Stability boundary: k_p [1e-3 s] that puts the combi pole on the imaginary axis (eq. 14 schedule '
                   'factor 1/(1 + θ0/θ_K) as the paper, and the DISCON one 1/(1 + 2θ0/θ_K) that the simulation runs). '
                   'The paper publishes no boundary values.'))
    B.append(('table', head, body))
    for v in vs:
        st = f'linear-{v}'
        B += _fig(ev, st, 'fig4', f'Fig. 4 ({LABEL.get(v, v)}): open-loop wind → absolute tower-top displacement.')
        B += _fig(ev, st, 'fig6', f'Fig. 6 ({LABEL.get(v, v)}): closed-loop poles of spar 1 for k_p = 0.004 ... 0.05 s, '
                                  'T_i = 10 s, with the open-loop zeros of θ → φ̇.')
        B += _fig(ev, st, 'fig7', f'Fig. 7 ({LABEL.get(v, v)}): the combi pole of spar 1 near the imaginary axis, one '
                                  'curve per T_i.')
        B += _fig(ev, st, 'boundary', f'Stability boundary ({LABEL.get(v, v)}), both schedules.')
    return B


def _section_damping(ev):
    B = [('h', 2, 'Linear hydrodynamic damping and the surge pole (issue 8 §2)')]
    B.append(('p', 'The paper keeps no linear hydrodynamic damping; nor do fwt\'s spars (OC3-Hywind ships its '
                   'published AddBLin). With quadratic Morison drag alone the surge mode is damped in open loop by '
                   'the aerodynamics, and the pitch controller removes that damping and more: Re > 0 below means '
                   'negatively damped (linear model at 16 m/s).'))
    head = ['variant', 'spar', 'open loop', 'OC3 gains, eq. 14', 'OC3 gains, DISCON', 'optimal gains, DISCON']
    body = []
    for v in ev.variants:
        for s in ev.spars:
            sp = ev.lin(v, s).get('surge_pole')
            if not sp:
                continue
            o = ev.t2(v, s)['sets'].get(ev.use(v), {}).get('surge_discon')
            body.append([LABEL.get(v, v), N[s]] + [f'{sp[k][0]:+.5f} 1/s' for k in ('open_loop', 'oc3_paper', 'oc3_discon')]
                        + [f'{o[0]:+.5f} 1/s' if o else '—'])
    B.append(('table', head, body))
    B.append(('p', 'In the nonlinear model only the quadratic drag bounds the motion: after a wind step spar 1\'s '
                   'surge grows into a limit cycle at the surge frequency (0.0085 Hz); an equivalent linearized drag '
                   'at U_a = 0.1 m/s makes the mode neutral, at 0.3 m/s it decays in a few cycles '
                   '(docs/model.md §7, `python -m fwt_studies.damping`; the figure below is from there, not '
                   'recomputed by `fwt paper`).'))
    fig = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'docs', 'figures',
                       'surge_limit_cycle.png')
    if os.path.exists(fig):
        B.append(('fig', fig, 'The surge limit cycle of spar 1 after a wind step, with and without an equivalent '
                              'linear damping (docs/model.md §7).'))
    return B


def _section_optimize(ev):
    B = [('h', 2, 'Fig. 8: the optimal gains (J = σ²(10 φ̇) + σ²(x_t), eq. 15)')]
    d0 = ev.doc(ev.variants[0])
    s0 = d0['settings']
    B.append(('p', f"Turbulent {s0['wind_mean']:g} m/s class {s0['wind_class']}, no waves, {s0['duration']:g}-s runs "
                   f"(first {s0['transient']:g} s dropped), seeds {d0['seeds']}, a {d0['grid']['n_kp']} × "
                   f"{d0['grid']['n_Ti']} grid plus the gains on both linear boundaries and the OC3 gains. The chain "
                   f"hands on the optimum **{SET_TEXT[d0['use']]}** (the paper's candidates are the gains on the "
                   'imaginary axis; the boundary of the controller actually simulated is the DISCON one). Results '
                   'file format: docs/results.md.'))
    head = ['variant', 'spar'] + [SET_TEXT[n] + ' k_p [1e-3 s], T_i [s], J' for n in
                                  ('grid', 'boundary-paper', 'boundary-discon', 'all')] + ['OC3 gains J']
    body = []
    for v in ev.variants:
        doc = ev.doc(v)
        for s in ev.spars:
            cells = [LABEL.get(v, v), N[s]]
            for n in ('grid', 'boundary-paper', 'boundary-discon', 'all'):
                p = doc['optimal'][s].get(n)
                cells.append('—' if p is None else f"{p['kp'] * 1e3:.2f}, {p['Ti']:.3g}, {p['J']:.3f}")
            r = doc['reference']['per_spar'].get(s)
            cells.append(f"{r['J']:.3f}" if r else '—')
            body.append(cells)
    B.append(('table', head, body))
    B.append(('p', 'Paper (Fig. 8, inferred from its k_p tick labels): k_p = 12.37 / 8.76 / 7.56e-3 s for spars 1 / 2 / 3, '
                   'spar 1 with the highest T_i. Inverting the paper\'s Table 2 drivetrain poles with fwt\'s ∂P/∂θ '
                   '(Table 2 section) gives another estimate of the paper\'s gains.'))
    for v in ev.variants:
        B += _fig(ev, f'optimize-{v}', 'fig8', f'Fig. 8 ({LABEL.get(v, v)}): J over the grid (top), along the linear '
                                               'boundaries over T_i and over k_p.')
    return B


def _section_table2(ev):
    B = [('h', 2, 'Table 2: open-loop platform mode and the closed-loop drivetrain of the optimal gains')]
    head = ['', 'paper'] + [f'fwt {LABEL.get(v, v)}' for v in ev.variants]
    body = []
    for s in ev.spars:
        body.append([f'{N[s]}: combi ω / ζ (OL)',
                     f"{value('table2', 'combi_omega', s):g} / {value('table2', 'combi_zeta', s):g}"]
                    + [f"{ev.mode(v, s, 'combi')['omega']:.3f} / {ev.mode(v, s, 'combi')['zeta']:.3f}" for v in ev.variants])
        body.append([f'{N[s]}: drivetrain ω / ζ (CL, optimal gains)',
                     f"{value('table2', 'drivetrain_omega', s):g} / {value('table2', 'drivetrain_zeta', s):g}"]
                    + [f"{ev.dt(v, s)['omega']:.3f} / {ev.dt(v, s)['zeta']:.2f}" for v in ev.variants])
    B.append(('table', head, body))
    imp = [ev.t2(ev.variants[0], s).get('implied_by_paper') for s in ev.spars]
    if all(imp):
        B.append(('p', 'The paper\'s Table 2, inverted with the rigid-drivetrain design formula '
                       '(fwt_controller.gains.pole_placement_gains) on fwt\'s ∂P/∂θ at 16 m/s and the eq. 14 schedule, '
                       'implies k_p = ' + ' / '.join(f"{x['kp'] * 1e3:.2f}" for x in imp) + 'e-3 s and T_i = '
                       + ' / '.join(f"{x['Ti']:.0f}" for x in imp) + ' s for spars 1 / 2 / 3: T_i falls from spar 1 '
                       'to 3 as the text says, but k_p is the same within 2 % (the paper\'s ζ·ω = '
                       + ' / '.join(f"{x['zeta_omega']:.3f}" for x in imp) + ' rad/s), so Table 2 itself does not show '
                       'the falling k_p of Fig. 8\'s text.'))
    B.append(('p', 'fwt\'s drivetrain values use the DISCON schedule factor of the simulated controller at the '
                   'operating pitch; with the eq. 14 factor they are higher in ω and ζ (stage data).'))
    return B


def _section_gust(ev):
    B = [('h', 2, 'Fig. 9: extreme operating gust at 16 m/s')]
    head = ['variant', 'spar', 'gains k_p [1e-3 s], T_i [s]', 'overshoot', 'RMS φ̇ error [rpm]', 'σ(x_t,isys) after [m]']
    body = []
    for v in ev.variants:
        for s in ev.spars:
            for lab in ('reference', 'optimal'):
                g = ev.gust(v, s)[lab]
                body.append([LABEL.get(v, v), N[s], f"{'OC3' if lab == 'reference' else 'optimal'}: "
                             f"{g['kp'] * 1e3:.2f}, {g['Ti']:.3g}", f"{100 * g['overshoot']:.1f} %",
                             f"{g['rms_speed_error'] * 30 / math.pi:.3f}", f"{g['sigma_tower_top_abs_after']:.3f}"])
    B.append(('table', head, body))
    B.append(('p', 'Paper: "about 15 %" overshoot of the rated rotor speed. Its Fig. 9 rotor-speed axis (11.8-12.2 rpm) '
                   'cannot show a 15 % overshoot of 12.1 rpm (13.9 rpm): the text and the figure disagree.'))
    for v in ev.variants:
        B += _fig(ev, f'gust-{v}', 'fig9', f'Fig. 9 ({LABEL.get(v, v)}): OC3 gains dashed, optimal gains solid.')
    return B


def _relative(ev, text: str) -> str:
    """``text`` with the output folder's absolute path taken out of the file names in it (paths in the
    report are relative to the output folder; a compare stage computed before that rule stored one)."""
    out = ev.c.get('out')
    return text.replace(out.rstrip(os.sep) + os.sep, '') if out else text


def _section_compare(ev):
    B = [('h', 2, 'Table 3 and Fig. 10: the spars under wind and waves, each with its own gains')]
    for v in ev.variants:
        st = ev.st.get(f'compare-{v}')
        if not st:
            continue
        B.append(('p', f"{LABEL.get(v, v)}: Table 3 cases (" + ', '.join(
            f"{x['wind']:g} m/s with Hs {x['Hs']:g} m, Tp {x['Tp']:g} s" for x in st['sea_states'])
            + f"), IEC class A, {st['duration']:g} s each, seeds {st['seeds']}, model(s) {', '.join(st['models'])}; "
            f"gains: {_relative(ev, st['gains_source'])}. DEL with m = {st['wohler_exponent']:g}: normalized to N_eq = "
            f"{st['equivalent_frequency']:g} Hz × analysed duration, and the unnormalized (Σ n_i S_i^m)^(1/m)."))
        head = ['gains', 'model', 'spar', 'k_p [1e-3 s], T_i [s]', 'σ²(φ̇) [(rad/s)²]', 'fore-aft DEL 1 Hz [MN m]',
                'fore-aft DEL unnormalized [1e8 N m]', 'side-side DEL 1 Hz / unnormalized', 'power [MW]']
        body = []
        for which, runs in st['runs'].items():
            for m, sm in runs['summary'].items():
                for s, x in sm.items():
                    ss = (f"{x['tower_base_del_ss'] / 1e6:.1f} MN m / {x['tower_base_del_ss_unnormalized'] / 1e8:.2f}e8"
                          if 'tower_base_del_ss' in x else '—')
                    body.append(['own optimal' if which == 'own' else 'OC3', m, N.get(s, s),
                                 f"{x['kp'] * 1e3:.2f}, {x['Ti']:.3g}", f"{x['rotor_speed_var']:.3e}",
                                 f"{x['tower_base_del'] / 1e6:.1f}", f"{x['tower_base_del_unnormalized'] / 1e8:.2f}",
                                 ss, f"{x['mean_power'] / 1e6:.2f}"])
        B.append(('table', head, body))
        B += _fig(ev, f'compare-{v}', 'fig10', f'Fig. 10 ({LABEL.get(v, v)}): rotor-speed variance and tower-base DEL '
                                               '(dotted: the top of the paper\'s axes).')
    B.append(('p', '**Which DEL the paper\'s axis matches.** The Fig. 10 axis reaches 3e8 N m. The 1 Hz-normalized DEL '
                   '(m = 4, N_eq = 3540 for the analysed 3540 s of a 1-h run) of fwt\'s 4-DOF model is a few 1e7 N m; the '
                   'unnormalized sum (Σ n_i S_i^m)^(1/m) is N_eq^(1/4) ≈ 7.7 times larger and reaches the paper\'s '
                   'scale: the paper\'s axis matches the unnormalized form (docs/model.md §5).'))
    B.append(('p', '**9-DOF and 4-DOF side by side.** The paper\'s Fig. 10 uses its 9-DOF model ("vertical Froude-Krylov '
                   'forces and the horizontal velocity- and acceleration-dependent terms of Morison Equation"); fwt runs '
                   'its 9-DOF model (issue 9, docs/model.md §6) as the primary one and the planar 4-DOF model beside it '
                   '(`models:` of config/studies/fig10.yaml), both with the gains optimized on the 4-DOF model, as the '
                   'paper. With waves along the wind the planar response dominates, so the two models agree closely; '
                   'the 9-DOF model adds the side-side tower-base DEL (the drivetrain torque reaction and the gyroscopic '
                   'moments).'))
    return B


def _section_provenance(chain):
    B = [('h', 2, 'Provenance: the stages of this report')]
    head = ['stage', 'inputs sha256', 'computed in [s]', 'this call']
    body = [[x['stage'], f"`{x['sha256'][:16]}`", f"{x['wall_time']:.1f}", 'reused' if x['reused'] else 'computed']
            for x in chain['log']]
    B.append(('table', head, body))
    B.append(('p', 'Each stage\'s inputs hash covers fwt\'s source and pinned requirements, the platform, turbine, '
                   'rotor-table, hull-mass-model, added-mass-set and controller files (content), the stage\'s settings '
                   'and the stages it reads; the stage data are in stages/<stage>/stage.json.'))
    return B


# ------------------------------------------------------------------------------------ writers

def _md_inline(t: str) -> str:
    return t.replace('|', '\\|')


def to_markdown(blocks, base_dir: str | None = None) -> str:
    """Markdown of the blocks; a figure outside the report folder is linked relative to ``base_dir``."""
    out = []
    for b in blocks:
        if b[0] == 'h':
            out.append('#' * b[1] + ' ' + b[2])
        elif b[0] == 'p':
            out.append(b[1])
        elif b[0] == 'ul':
            out.append('\n'.join(f'- {x}' for x in b[1]))
        elif b[0] == 'table':
            head, body = b[1], b[2]
            out.append('| ' + ' | '.join(_md_inline(h) for h in head) + ' |\n|' + '---|' * len(head) + '\n'
                       + '\n'.join('| ' + ' | '.join(_md_inline(str(c)) for c in row) + ' |' for row in body))
        elif b[0] == 'fig':
            link = os.path.relpath(b[1], base_dir) if base_dir and os.path.isabs(b[1]) else b[1]
            out.append(f'![{b[2]}]({link})\n\n*{b[2]}*')
        out.append('')
    return '\n'.join(out)


def _html_inline(t: str) -> str:
    t = html.escape(t)
    t = re.sub(r'\*\*(.+?)\*\*', r'<b>\1</b>', t)
    t = re.sub(r'`(.+?)`', r'<code>\1</code>', t)
    t = re.sub(r'(?<![\w*])_(.+?)_(?![\w*])', r'<i>\1</i>', t)
    return t


def to_html(blocks, base_dir: str) -> str:
    css = ('body{font-family:sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;line-height:1.4}'
           'table{border-collapse:collapse;margin:1em 0;font-size:0.85em}td,th{border:1px solid #bbb;padding:3px 6px;'
           'vertical-align:top}th{background:#eee}img{max-width:100%;border:1px solid #ddd}'
           'figcaption{font-style:italic;font-size:0.9em}code{background:#f4f4f4}'
           'td.ok{background:#e6f4e6}td.no{background:#f8e0e0}')
    out = ['<!DOCTYPE html><html><head><meta charset="utf-8"><title>fwt paper report</title>'
           f'<style>{css}</style></head><body>']
    for b in blocks:
        if b[0] == 'h':
            out.append(f'<h{b[1]}>{_html_inline(b[2])}</h{b[1]}>')
        elif b[0] == 'p':
            out.append(f'<p>{_html_inline(b[1])}</p>')
        elif b[0] == 'ul':
            out.append('<ul>' + ''.join(f'<li>{_html_inline(x)}</li>' for x in b[1]) + '</ul>')
        elif b[0] == 'table':
            rows = ['<tr>' + ''.join(f'<th>{_html_inline(h)}</th>' for h in b[1]) + '</tr>']
            for row in b[2]:
                cells = []
                for c in row:
                    c = str(c)
                    cls = ' class="ok"' if c == 'reproduced' else (' class="no"' if c == 'NOT reproduced' else '')
                    cells.append(f'<td{cls}>{_html_inline(c)}</td>')
                rows.append('<tr>' + ''.join(cells) + '</tr>')
            out.append('<table>' + ''.join(rows) + '</table>')
        elif b[0] == 'fig':
            path = os.path.join(base_dir, b[1])
            with open(path, 'rb') as fh:
                data = base64.b64encode(fh.read()).decode()
            out.append(f'<figure><img src="data:image/png;base64,{data}" alt="{html.escape(b[2])}">'
                       f'<figcaption>{_html_inline(b[2])}</figcaption></figure>')
    out.append('</body></html>')
    return '\n'.join(out)


def write_report(chain: dict, out_dir: str, baseline_note: str | None = None) -> tuple[str, str]:
    """Write report.md and report.html into ``out_dir`` (atomically); returns their paths."""
    from .provenance import write_atomic
    blocks = build_blocks(chain, baseline_note)
    # a figure from outside the output folder (docs/figures) is copied in: every path the report names
    # is inside the folder and relative to it, so the folder can be moved or shared as it is
    root = os.path.abspath(out_dir)
    for i, b in enumerate(blocks):
        if b[0] == 'fig' and os.path.isabs(b[1]) and os.path.commonpath([root, os.path.abspath(b[1])]) != root:
            dst = os.path.join(root, 'figures', os.path.basename(b[1]))
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            with open(b[1], 'rb') as fh:
                write_atomic(dst, fh.read())
            blocks[i] = (b[0], dst) + tuple(b[2:])
    md = write_atomic(os.path.join(out_dir, 'report.md'), to_markdown(blocks, out_dir))
    ht = write_atomic(os.path.join(out_dir, 'report.html'), to_html(blocks, out_dir))
    return md, ht


def summary_table_markdown(chain: dict) -> str:
    """Only the summary table (paper vs fwt), as Markdown: for the closing note."""
    ev = Evidence(chain)
    head, body = _table_summary(summary_rows(ev), ev.variants)
    return to_markdown([('table', head, body)])
