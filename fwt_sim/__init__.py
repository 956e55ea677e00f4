"""fwt_sim: the floating wind turbine plant (reduced nonlinear model of Sandner et al., OMAE 2014).

Modules: schema (validated YAML), aero (rotor tables, eq. 11-12), tower (equivalent tower),
turbine, hydrostatics (eq. 1-2, hull mass model), platform (hulls, added mass, Morison strips),
derive (symbolic EOM, eq. 4-7) and _eom4 (generated code), model (forces and RK4),
plant (stepping object), oppoint (steady state), scenario, simulate; jitcache (where numba's
compiled kernels are kept).
The studies and the command line are in fwt_studies; nothing here imports them.
"""
__version__ = '0.1.0'

from . import jitcache as _jitcache

_jitcache.configure()     # before any kernel is compiled or loaded (fwt_sim/jitcache.py says why)
