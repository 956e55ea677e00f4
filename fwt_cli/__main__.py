"""The ``fwt`` program: the console script and ``python -m fwt_cli``.

:func:`fwt_cli.main.main` with the process's garbage collector paused for the start-up (fwt_config/collector.py:
0.1 s of a short ``fwt simulate``); in-process callers of fwt_cli.main.main (tests, studies) keep theirs as it is.
"""
from __future__ import annotations

import sys


def main(argv=None) -> int:
    from fwt_config import collector
    collector.pause()                  # before the imports: they make most of the start-up's objects
    try:
        from fwt_cli.main import main as fwt_main
        return fwt_main(argv)
    finally:
        collector.resume()             # the exit scans only what the command made after its start-up


if __name__ == '__main__':
    sys.exit(main())
