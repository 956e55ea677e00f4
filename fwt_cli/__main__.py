"""The ``fwt`` program: the console script (:func:`run`) and ``python -m fwt_cli``.

:func:`fwt_cli.main.main` with the process's garbage collector paused for the start-up (fwt_config/collector.py:
0.1 s of a short ``fwt simulate``), then the end of the process without the interpreter's teardown of its
modules (:func:`leave`). In-process callers of fwt_cli.main.main or of :func:`main` (tests, studies) keep their
collector and their interpreter as they are.
"""
from __future__ import annotations

import os
import sys


def main(argv=None) -> int:
    """The exit status of the ``fwt`` command ``argv`` (default: the process's arguments)."""
    from fwt_config import collector
    collector.pause()                  # before the imports: they make most of the start-up's objects
    try:
        from fwt_cli.main import main as fwt_main
        return fwt_main(argv)
    finally:
        collector.resume()             # an exit that tears down scans only what the command made after it


def leave(status: int):
    """End the process with ``status`` once the command is done: what the interpreter's exit does for the
    program (the atexit functions, weakref finalizers and coverage's report among them; stdout and stderr
    flushed), without the teardown of every module, which frees numba's dispatchers and LLVM's modules one by one
    (25-40 ms of a short ``fwt simulate``; the system frees the memory at once). fwt's output files are closed
    and renamed before a command returns (fwt_config/files.py). With another Python thread still running the
    exit is the interpreter's own (it waits for that thread)."""
    import atexit
    import threading
    others = [t for t in threading.enumerate() if t is not threading.main_thread() and not t.daemon and t.is_alive()]
    if others or not isinstance(status, int):
        sys.exit(status)
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):      # a closed pipe, a closed stream: nothing left to write to
            pass
    os._exit(status)


def run():
    """The console script ``fwt``."""
    leave(main())


if __name__ == '__main__':
    run()
