"""Argument types of the ``fwt`` command line: numbers with their accepted range in the message."""
from __future__ import annotations

import argparse
import math
import os


class OneLineParser(argparse.ArgumentParser):
    """argparse with one-line errors: ``fwt CMD: error: argument --x: ... (fwt CMD --help)``, and values
    such as -inf, -nan or -1e5 taken as values (argparse takes them for options: "expected one argument")
    so that the option's own range check answers."""

    def __init__(self, *args, **kwargs):
        import re
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(
            r'^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$', re.IGNORECASE)

    def error(self, message):
        import sys
        sys.stderr.write(f'{self.prog}: error: {message} (see {self.prog} --help)\n')
        sys.exit(2)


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
    parse.lo, parse.hi = lo, hi          # for the bad-input tests, which generate values outside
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
    parse.lo, parse.hi, parse.integer = lo, hi, True
    return parse


def add_variant_args(s, model_default: str = "the scenario's or study's variant, else 4dof") -> None:
    """--model, --added-mass: the model variant for every platform of the command (fwt_sim.variant)."""
    from fwt_sim.variant import MODELS, added_mass_sets
    s.add_argument('--model', choices=MODELS, default=None,
                   help="degrees of freedom: 4dof (the paper's planar model: surge, pitch, tower fore-aft, rotor) "
                   f"or 9dof (its full model: + sway, heave, roll, yaw, tower side-side); default: {model_default}")
    s.add_argument('--added-mass', choices=('platform', 'strip_theory', *added_mass_sets()), default=None,
                   help="added-mass variant for every platform: as each platform file says (default), "
                   "strip theory, or a published set of config/added_mass/ (table1: the paper's Table 1)")


def _strip(exc, what='@') -> str:
    msg = str(exc)
    return msg[len(what) + 2:] if msg.startswith(what + ': ') else msg


def text_arg(what: str = 'a value'):
    """argparse type: a non-empty string."""
    def parse(text: str) -> str:
        if not text.strip():
            raise argparse.ArgumentTypeError(f'an empty string; expected {what}')
        return text
    return parse


def input_file_arg(what: str):
    """argparse type: an existing regular file (what: what it must be, for the message)."""
    import os

    def parse(text: str) -> str:
        if not text.strip():
            raise argparse.ArgumentTypeError(f'an empty string; expected {what}')
        if os.path.isdir(text):
            raise argparse.ArgumentTypeError(f'{text}: is a directory; expected {what}')
        if not os.path.exists(text):
            raise argparse.ArgumentTypeError(f'{text}: no such file; expected {what}')
        if not os.path.isfile(text):          # read without end (/dev/zero) or blocking (FIFO)
            raise argparse.ArgumentTypeError(f'{text}: not a regular file (a device, pipe or socket); expected {what}')
        return text
    return parse


def name_arg(what: str):
    """argparse type: a file stem: not empty, no path separator, not '.' or '..'."""
    import os

    def parse(text: str) -> str:
        if not text.strip():
            raise argparse.ArgumentTypeError(f'an empty string; expected {what}')
        if os.sep in text or (os.altsep and os.altsep in text) or text in ('.', '..') or '\0' in text:
            raise argparse.ArgumentTypeError(f"{text!r}: expected {what} (a file stem without '/'), not a path")
        return text
    return parse


def named_arg(subdir: str, kind: str):
    """argparse type: a shipped name of config/<subdir>/ or a path to an existing YAML file."""
    import os

    from fwt_config.schema import ConfigError, resolve_named

    def parse(text: str) -> str:
        if not text.strip():
            raise argparse.ArgumentTypeError(f'an empty string; expected a shipped {kind} name or a YAML path')
        try:
            path = resolve_named(text, subdir, kind)
        except ConfigError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None
        if os.path.isdir(path):
            raise argparse.ArgumentTypeError(f'{text}: is a directory; expected a shipped {kind} name or a YAML path')
        if os.path.exists(path) and not os.path.isfile(path):     # read without end (/dev/zero) or blocking (FIFO)
            raise argparse.ArgumentTypeError(f'{text}: not a regular file (a device, pipe or socket); expected a '
                                             f'shipped {kind} name or a YAML path')
        if not os.path.isfile(path):
            raise argparse.ArgumentTypeError(f'{text}: no such file; expected a shipped {kind} name or a YAML path')
        return text
    return parse


def output_arg(*suffixes: str):
    """argparse type: an output file path that passes fwt_config.files.check_output (rule 1, README)."""
    from fwt_config.files import check_output
    from fwt_config.schema import ConfigError

    def parse(text: str) -> str:
        try:
            check_output(text, '@', suffixes=suffixes or None)
        except ConfigError as exc:
            raise argparse.ArgumentTypeError(_strip(exc)) from None
        return text
    return parse


def output_dir_arg():
    """argparse type: a directory for output files: not empty, not a file, creatable."""
    from fwt_config.files import check_output
    from fwt_config.schema import ConfigError
    import os

    def parse(text: str) -> str:
        if not text.strip():
            raise argparse.ArgumentTypeError('an empty string; expected a directory path')
        if os.path.exists(text) and not os.path.isdir(text):
            raise argparse.ArgumentTypeError(f'{text} exists and is not a directory')
        try:
            check_output(os.path.join(text, 'probe.png'), '@')
        except ConfigError as exc:
            raise argparse.ArgumentTypeError(_strip(exc).replace(os.sep + 'probe.png', '')) from None
        return text
    return parse


def require_utf8(args, why: str, positional=()) -> None:
    """ConfigError unless every string option of ``args`` is valid UTF-8 (a path given as raw bytes that are
    not arrives with surrogate escapes); why: what needs UTF-8 (the ROS parameters of the nodes, say)."""
    from fwt_config.schema import ConfigError
    for dest, value in sorted(vars(args).items()):
        for v in (value if isinstance(value, list) else [value]):
            if not isinstance(v, str):
                continue
            try:
                v.encode('utf-8')
            except UnicodeEncodeError:
                raw = os.fsencode(v)
                try:
                    raw.decode('utf-8')
                    bad = raw[0]                    # pragma: no cover - a lone surrogate typed as such
                except UnicodeDecodeError as exc:
                    bad = raw[exc.start]
                name = dest if dest in positional else '--' + dest.replace('_', '-')
                raise ConfigError(f'{name}: {raw.decode("utf-8", "backslashreplace")} is not valid UTF-8 (byte '
                                  f'0x{bad:02x}); {why}; give a UTF-8 path') from None
