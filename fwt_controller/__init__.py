"""fwt controllers: the NREL 5-MW baseline (DISCON and its OC3-Hywind variant) and a floating variant.

Plain Python, no ROS imports. SI units throughout: rad, rad/s, N·m, s.
"""
import fwt_sim  # noqa: F401  - first: it points numba's cache at the current sources (fwt_sim/jitcache.py)
from .baseline import (BaselineController, BaselineParams, Command, Measurement,
                       load_controller_params)
from .floating_feedback import NacelleFeedbackController
from .gains import (closed_loop_drivetrain, kp_ki_to_kp_ti, kp_ti_to_kp_ki, nacelle_feedback_gain,
                    pole_placement_gains)

__all__ = ['BaselineController', 'BaselineParams', 'Command', 'Measurement', 'load_controller_params',
           'NacelleFeedbackController', 'closed_loop_drivetrain', 'kp_ki_to_kp_ti', 'kp_ti_to_kp_ki',
           'nacelle_feedback_gain', 'pole_placement_gains']
