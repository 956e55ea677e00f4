"""fwt_cli: the ``fwt`` command line (the top layer).

__main__ is the program (the console script: main with the start-up's garbage collector paused); main builds
the parser and dispatches; each area registers its own subcommands (run: the node graph and
bags; linear: linearize, stability, tune; optimize: optimize and gust; compare: compare-spars; paper: the
chain); args holds the shared option types. Parses and prints only: the work is in fwt_studies and below.
"""
