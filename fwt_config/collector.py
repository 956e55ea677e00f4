"""Python's cyclic garbage collector during the start-up of an ``fwt`` process (issue 18.3).

The start-up of ``fwt simulate`` makes about 50 000 container objects that live as long as the process (numpy,
numba's type system and dispatchers, fwt's modules, the loaded kernels). The collector scanned them again and
again while they were being made (about 120 collections, one or two of them of the whole heap) and twice more
at the exit, finding next to nothing: 0.1-0.15 s of CPU of a 0.8 s process (bench/README.md).

The ``fwt`` program (fwt_cli/__main__.py) calls :func:`pause` before its imports. :func:`resume` moves every
object alive then into the collector's permanent generation (``gc.freeze``: never scanned again; freed by the
exit like any module-level object) and turns the collector back on: for what the command makes from then on it
works as always. It is called where the start-up ends (``fwt simulate``: after the run, before the result is
written or plotted; any other command: before it starts), before numba compiles anything (fwt_config/jitcache.py:
a compilation makes cyclic garbage by the megabyte), and at the latest when the program returns. A process
that did not pause (a test or a study calling fwt_cli.main.main, a node) is left as it is.
"""
from __future__ import annotations

import gc

_paused = False


def pause() -> None:
    """Turn the collector off for the start-up (if it is on)."""
    global _paused
    if gc.isenabled():
        gc.disable()
        _paused = True


def resume() -> None:
    """End of the start-up: freeze what is alive and turn the collector on again (only after :func:`pause`)."""
    global _paused
    if _paused:
        _paused = False
        gc.freeze()
        gc.enable()


def paused() -> bool:
    return _paused
