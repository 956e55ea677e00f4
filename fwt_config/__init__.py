"""fwt_config: the rules under every other package of fwt (the bottom layer).

Holds the validated YAML reading (schema: fields, ranges, file-size and nesting limits, where config/
lives), the output-file rule (files: checked paths, temporary names, atomic renames), the numba
cache key (jitcache), the result cache (diskcache) and the garbage collector's pause during the start-up of
the ``fwt`` program (collector). Imports nothing of fwt: plant, inputs and controllers all stand on it.
"""
