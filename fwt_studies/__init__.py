"""fwt_studies: the paper's studies and the ``fwt`` command line.

The top layers of fwt (command line -> studies -> nodes -> plant, controller, inputs -> config):
design space (Fig. 1, Table 1), linear analysis (Fig. 4, 6, 7, Table 2), gain optimization
(Fig. 8), gust (Fig. 9), the spar comparison (Fig. 10, Table 3), fatigue, bag analysis and the
launcher of the node graph (``fwt run``).  Nothing below this package imports it.
"""
