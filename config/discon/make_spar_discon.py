"""Write the spar-tuned ROSCO parameter files of config/discon/ from ROSCO's NREL-5MW DISCON.IN.

    .venv/bin/python config/discon/make_spar_discon.py

ROSCO's NREL-5MW DISCON.IN (rosco wheel, Examples/Test_Cases/NREL-5MW) is tuned for a fixed base:
at 16 m/s its pitch loop is about three times as fast as the OC3-Hywind detuned DISCON, fast
enough to drive the spar's platform-pitch mode unstable (the paper's point; docs/interfaces.md,
"DISCON controllers"). The spar files keep everything of ROSCO's file except:

* the pitch gain schedule PC_GS_KP, PC_GS_KI: the OC3-Hywind detuned gains of
  config/controller/nrel5mw_oc3.yaml (kp = PC_KP = 0.006275604 s, Ti = 7 s, i.e. PC_KI = kp/Ti)
  times DISCON's schedule GK(theta) = 1/(1 + theta/PC_KK), PC_KK = 0.1099965 rad, at ROSCO's own
  PC_GS_angles, with ROSCO's sign (negative gains). So ROSCO's pitch loop has the bandwidth that
  `fwt stability` places inside the stable region for the spars (the OC3 point kp = 0.0063 s lies
  below the platform-pitch boundary of every spar, 0.0076-0.0134 s);
* VS_ConstPower = 0: constant generator torque above rated, as the OC3-Hywind DISCON (constant power
  adds negative damping to the platform-pitch mode);
* LoggingLevel 0 (no .dbg files), PerfFileName pointing at config/rotor/Cp_Ct_Cq.NREL5MW.txt (the
  same table, byte for byte);
* DISCON_spar_floating.IN only: ROSCO's floating feedback, Fl_Mode = 1 (translational nacelle
  velocity from the integrated, filtered tower-top acceleration avrSWAP(53)) with
  Fl_Kp = -0.0265 s (ROSCO's sign for fwt's k_nv = 0.0265 rad/(m/s), fwt_controller/floating_feedback.py),
  F_FlCornerFreq = 2.0 rad/s, damping 1.0 (below the 2.9-3.1 rad/s floating tower mode),
  F_FlHighPassFreq kept.

ROSCO (Apache-2.0, NREL) - see config/discon/NOTICE.md.
"""
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(os.path.dirname(HERE)))

KP, TI, KK = 0.006275604, 7.0, 0.1099965


def set_value(text, key, value):
    pat = re.compile(rf'^(\S.*?)(\s+! {re.escape(key)}\b.*)$', re.M)
    if not pat.search(text):
        raise SystemExit(f'{key} not found')
    return pat.sub(lambda m: f'{value:<20s}{m.group(2)}', text, count=1)


def main():
    from fwt_controller.discon import ROSCO_DISCON_IN, rosco_file
    src = rosco_file(ROSCO_DISCON_IN)
    if src is None:
        raise SystemExit('the rosco wheel is not installed (bash setup.sh)')
    text = open(src, encoding='utf-8').read()
    angles = None
    for line in text.splitlines():
        if '! PC_GS_angles' in line:
            angles = [float(v) for v in line.split('!')[0].split()]
    gk = [1.0 / (1.0 + a / KK) for a in angles]
    kp = ' '.join(f'{-KP * g:.6e}' for g in gk)
    ki = ' '.join(f'{-KP / TI * g:.6e}' for g in gk)
    base = set_value(text, 'PC_GS_KP', kp)
    base = set_value(base, 'PC_GS_KI', ki)
    base = set_value(base, 'LoggingLevel', '0')
    base = set_value(base, 'VS_ConstPower', '0')
    base = set_value(base, 'PerfFileName', '"../rotor/Cp_Ct_Cq.NREL5MW.txt"')
    head = ('! fwt: ROSCO NREL-5MW DISCON.IN with the OC3-Hywind detuned pitch gains for the spars\n'
            '! (written by config/discon/make_spar_discon.py; ROSCO is Apache-2.0, see NOTICE.md)\n')
    with open(os.path.join(HERE, 'DISCON_spar.IN'), 'w', encoding='utf-8') as fh:
        fh.write(head + base)
    fl = set_value(base, 'Fl_Mode', '1')
    fl = set_value(fl, 'Fl_Kp', '-0.0265')
    fl = set_value(fl, 'F_FlCornerFreq', '2.0000   1.0000')
    with open(os.path.join(HERE, 'DISCON_spar_floating.IN'), 'w', encoding='utf-8') as fh:
        fh.write(head.replace('for the spars', 'for the spars, floating feedback on') + fl)
    print('wrote DISCON_spar.IN and DISCON_spar_floating.IN; PC_GS_KP at', angles[0], 'rad:', -KP * gk[0])


if __name__ == '__main__':
    main()
