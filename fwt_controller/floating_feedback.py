"""Baseline PI plus nacelle-velocity feedback to collective pitch (Sandner et al. 2014, refs [12, 13]).

    θ_cmd = GK·(K_P·e + K_I·∫e) + k_nv·ẋ_nacelle      (then DISCON's pitch and rate limits)

ẋ_nacelle (m/s) is the fore-aft nacelle velocity, positive downwind. k_nv is in rad/(m/s). The term is added
before the pitch-position and rate limits, as ROSCO's ``Fl_Mode`` does. So the limits still hold, and the
anti-windup of the PI integral is unchanged. The last command, which GK and the region-3 switch use, includes
the term.

Sign: when the nacelle moves downwind (ẋ > 0), the relative wind drops. The speed-regulating PI would then pitch
towards fine pitch, which raises thrust while the nacelle moves downwind: the negative damping of the platform
pitch mode. With k_nv > 0 the pitch goes towards feather instead, and thrust falls. This is the same sign as
ROSCO's floating feedback (ROSCO writes Δθ = −Fl_Kp·ẋ with Fl_Kp < 0).

Default k_nv = 0.0265 rad/(m/s), about 1.5°/(m/s). This is the pitch change per m/s of relative wind with which
an ideal speed regulator holds aerodynamic torque, k = (∂P/∂v)/(−∂P/∂θ)
(:func:`fwt_controller.gains.nacelle_feedback_gain`; the same rule as ROSCO's automatic Fl_Kp tuning). It is
evaluated at the paper's design point v0 = 16 m/s, with rated rotor speed and the trim pitch θ0 = 11.97°. The
values come from the shipped NREL 5-MW Cp table (/work/shared/reference/Cp_Ct_Cq.NREL5MW.txt, ρ = 1.225 kg/m³,
R = 63 m): ∂P/∂v = 1.396 MW/(m/s) and ∂P/∂θ = −52.74 MW/rad. Above the PI bandwidth this
term reverses the PI's pitch reaction to the relative wind. The thrust sensitivity to nacelle velocity then goes
from the closed-loop −26 kN/(m/s) towards the fixed-pitch +77 kN/(m/s). Well below the bandwidth the PI integral
cancels the term, so it adds no steady pitch offset. The same rule gives 0.041 at 13 m/s and 0.021 at 20 m/s, so a
constant gain under-compensates near rated and over-compensates in high winds; over the 16–20 m/s band of the
paper's load cases it stays within 25 % of the chosen value.

test/test_controller.py uses a linearised two-DOF model (rotor and nacelle surge, platform mode 0.21 rad/s).
With the OC3 gains the feedback cuts the residual platform amplitude after 300–400 s from about 5 % to below
1 % of the initial offset. The price is a larger rotor-speed excursion. With the onshore gains (ω_n = 0.6 rad/s)
the platform mode stays unstable with or without the feedback: the feedback complements the detuning of the
gains and does not replace it.

A round 0.1 rad/(m/s) would be about 4 times this value, i.e. 5.7° of pitch per m/s of nacelle speed.
"""
from __future__ import annotations

from dataclasses import replace

from fwt_config.schema import check_value

from .baseline import CONTROLLER_SPEC, BaselineController, BaselineParams

__all__ = ['NacelleFeedbackController', 'DEFAULT_K_NV']

DEFAULT_K_NV = 0.0265  # rad/(m/s); derivation in the module docstring


class NacelleFeedbackController(BaselineController):
    """DISCON baseline plus θ_cmd += k_nv·ẋ_nacelle. Same API as :class:`BaselineController`.

    k_nv (rad/(m/s)) comes from ``params.k_nv`` (YAML key ``k_nv``; default 0.0265) unless given here.
    """

    _k_nv_active = True

    def __init__(self, params: BaselineParams, dt: float | None = None, k_nv: float | None = None):
        if k_nv is not None:
            params = replace(params, k_nv=check_value('NacelleFeedbackController', 'k_nv', k_nv,
                                                      CONTROLLER_SPEC['k_nv']))
        super().__init__(params, dt)

    @property
    def k_nv(self) -> float:
        """Nacelle-velocity feedback gain, rad/(m/s)."""
        return self._knv
