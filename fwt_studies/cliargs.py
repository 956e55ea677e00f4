"""Argument types of the ``fwt`` command line: numbers with their accepted range in the message."""
from __future__ import annotations

import argparse
import math


def float_arg(lo: float, hi: float, unit: str = ''):
    """argparse type: a finite number in [lo, hi]; the error names the range and unit."""
    tail = f' {unit}' if unit else ''

    def parse(text: str) -> float:
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'{text!r} is not a number; expected [{lo:g}, {hi:g}]{tail}')
        if not (lo <= v <= hi) or not math.isfinite(v):
            raise argparse.ArgumentTypeError(f'{v:g} is out of range; expected [{lo:g}, {hi:g}]{tail}')
        return v
    return parse


def int_arg(lo: int, hi: int):
    """argparse type: an integer in [lo, hi]."""
    def parse(text: str) -> int:
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f'{text!r} is not an integer; expected [{lo}, {hi}]')
        if not lo <= v <= hi:
            raise argparse.ArgumentTypeError(f'{v} is out of range; expected [{lo}, {hi}]')
        return v
    return parse


def add_variant_args(s) -> None:
    """--model, --added-mass: the model variant for every platform of the command (fwt_sim.variant)."""
    from fwt_sim.variant import MODELS, added_mass_sets
    s.add_argument('--model', choices=MODELS, default=None,
                   help="degrees of freedom: 4dof (the paper's planar model: surge, pitch, tower fore-aft, rotor) "
                   "or 9dof (its full model: + sway, heave, roll, yaw, tower side-side); default: the "
                   "scenario's variant, else 4dof")
    s.add_argument('--added-mass', choices=('platform', 'strip_theory', *added_mass_sets()), default=None,
                   help="added-mass variant for every platform: as each platform file says (default), "
                   "strip theory, or a published set of config/added_mass/ (table1: the paper's Table 1)")
