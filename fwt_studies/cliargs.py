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
