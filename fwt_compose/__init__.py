"""fwt_compose: plant, inputs and controller put together (the composition layer).

Holds the scenario (what to simulate, built into a model, a wind, a sea and a controller), the wave
vectors of a sea at a hull's strips (wave_kinematics), the in-process run (simulate) and the compiled
closed loop (closed_loop). May import fwt_sim, fwt_env, fwt_controller and fwt_config; the nodes
(fwt_ros), the studies and the command line (fwt_studies) stand on it.
"""
from fwt_config import jitcache as _jitcache

_jitcache.configure()     # before any kernel is compiled or loaded (fwt_config/jitcache.py says why)
