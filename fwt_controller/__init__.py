"""fwt_controller: the controllers: the NREL 5-MW baseline (DISCON and its OC3-Hywind variant), a floating
variant (nacelle feedback), the gain rules and a host for Bladed-style DISCON libraries.

Plain Python and numba, no ROS. SI units throughout: rad, rad/s, N·m, s. Imports only fwt_config: never
the plant (fwt_sim), the inputs (fwt_env) or anything above them.
"""
from fwt_config import jitcache as _jitcache

_jitcache.configure()     # before any kernel is compiled or loaded (fwt_config/jitcache.py says why)
from .baseline import (BaselineController, BaselineParams, Command, Measurement,
                       load_controller_params)
from .floating_feedback import NacelleFeedbackController
from .gains import (closed_loop_drivetrain, kp_ki_to_kp_ti, kp_ti_to_kp_ki, nacelle_feedback_gain,
                    pole_placement_gains)

__all__ = ['BaselineController', 'BaselineParams', 'Command', 'Measurement', 'load_controller_params',
           'NacelleFeedbackController', 'closed_loop_drivetrain', 'kp_ki_to_kp_ti', 'kp_ti_to_kp_ki',
           'nacelle_feedback_gain', 'pole_placement_gains']
