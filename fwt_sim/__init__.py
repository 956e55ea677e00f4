"""fwt_sim: the floating wind turbine plant (reduced nonlinear models of Sandner et al., OMAE 2014).

Holds the turbine and hull data (aero, tower, turbine, hydrostatics, platform), the equations of motion
(derive and the generated _eom4/_eom9, model: forces and RK4), the stepping plant (plant), the steady
state (oppoint), the model variants (variant) and the RK4 step limit (stepsize). Imports only fwt_config:
never the inputs (fwt_env), the controllers (fwt_controller) or anything above them.
"""
__version__ = '0.1.0'

from fwt_config import jitcache as _jitcache

_jitcache.configure()     # before any kernel is compiled or loaded (fwt_config/jitcache.py says why)
