"""One progress line on stderr for long runs: '<label>: 12/27 runs (44.4 %), 1.20 runs/s, elapsed 10 s,
ETA 12 s' (rewritten in place on a terminal, one line per update otherwise)."""
from __future__ import annotations

import math
import sys
import time


def fmt_seconds(sec: float) -> str:
    if not math.isfinite(sec):
        return '?'
    sec = int(round(sec))
    if sec < 60:
        return f'{sec} s'
    if sec < 3600:
        return f'{sec // 60} min {sec % 60:02d} s'
    return f'{sec // 3600} h {sec % 3600 // 60:02d} min'


class Progress:
    def __init__(self, label: str, total: int, done0: int = 0, unit: str = 'runs', stream=None,
                 every: float = 0.5):
        self.label, self.total, self.done0, self.unit = label, total, done0, unit
        self.n = 0
        self.stream = stream or sys.stderr
        self.every = every
        self.tty = bool(getattr(self.stream, 'isatty', lambda: False)())
        self.t0 = self.t_last = time.perf_counter()

    def update(self, k: int = 1, force: bool = False) -> None:
        self.n += k
        now = time.perf_counter()
        if not force and now - self.t_last < (self.every if self.tty else 10 * self.every):
            return
        self.t_last = now
        el = now - self.t0
        rate = self.n / el if el > 0 else 0.0
        done = self.done0 + self.n
        left = self.total - done
        eta = 0.0 if left <= 0 else (left / rate if rate > 0 else math.inf)
        pct = 100.0 * done / self.total if self.total else 100.0
        line = (f'{self.label}: {done}/{self.total} {self.unit} ({pct:5.1f} %), {rate:5.2f} {self.unit}/s, '
                f'elapsed {fmt_seconds(el)}, ETA {fmt_seconds(eta)}')
        if self.tty:
            self.stream.write('\r' + line + '   ' + ('\n' if force else ''))
        else:
            self.stream.write(line + '\n')
        self.stream.flush()

    def close(self) -> None:
        self.update(0, force=True)
