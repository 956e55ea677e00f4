"""Steady state at constant wind."""
import math

import numpy as np
import pytest

from fwt_sim.oppoint import operating_point


def test_rated_speed_and_power_at_16(models, oc3_controller):
    """16 m/s is above rated: the PI holds 1173.7 rpm and the constant torque gives 5 MW.

    Both follow from the solved equations (Ω fixed at PC_RefSpd, T_g = VS_RtPwr/PC_RefSpd,
    electrical power = T_g Ω_g η); the 1e-4 tolerances only cover the 5-digit rounding of
    1173.7 rpm and of 5 MW = 5,296,610 W × 0.944.
    """
    for m in models.values():
        op = operating_point(m, oc3_controller, 16.0)
        assert op.region == 'above rated'
        assert op.gen_speed * 30 / math.pi == pytest.approx(1173.7, rel=1e-4)
        assert op.gen_power == pytest.approx(5.0e6, rel=1e-4)
        # Torque balance: aerodynamic torque equals N T_g (solver residual ~1e-6 relative).
        assert op.aero_torque == pytest.approx(97.0 * op.gen_torque, rel=1e-6)
        assert 0.15 < op.blade_pitch < 0.25  # NREL 5-MW: about 12 deg at 16 m/s


def test_static_offsets_agree_with_hand_equilibrium(models, oc3_controller, turbine):
    """Hand calculation of the static equilibrium of spar 1 under the steady thrust F.

    Tower, in platform coordinates: the spring carries the thrust plus the weight
    component of the RNA and of the tower's tip-equivalent mass along the tilted platform
    normal, g sin β (m_n + m_t d_t/L); gravity also softens the spring (P-delta),
    k_eff = k_t − g (m_n (L + z_n) + m_t d_t)/L².  Overhang and small-angle terms: < 2 %.
    Pitch, moment balance about the mooring point z_m (system CM): the hydrostatic couple
    C55 β balances the thrust moment F (z_hub − z_m) plus the RNA weight moment from its
    upwind CM offset x_n and the tower-top deflection: β = [F(z_hub − z_m) + m_n g (x_n + x_t)] / C55
    (small angles, tower mass neglected; these omissions are < 1 %).
    Surge: the mooring spring carries F, c11 (x_p + z_m sin β) = F.
    """
    from fwt_sim.hydrostatics import restoring_c55, turbine_parts
    m = models['spar1']
    p = m.platform
    op = operating_point(m, oc3_controller, 16.0)
    F = op.thrust
    tw, rna, g = turbine.tower, turbine.rna, turbine.env['gravity']
    L, d_t = tw.length, tw.cm_from_base
    k_eff = tw.tip_stiffness - g * (rna['mass'] * (L + rna['cm_z']) + tw.mass * d_t) / L**2
    x_t = (F + g * math.sin(op.platform_pitch) * (rna['mass'] + tw.mass * d_t / L)) / k_eff
    assert op.tower_top == pytest.approx(x_t, rel=0.02)
    parts = list(p.parts) + turbine_parts(turbine)
    c55 = restoring_c55(p.volume, p.cb_z, p.waterplane_inertia, parts, turbine.env['gravity'],
                        turbine.env['water_density'])
    z_m = m.param('z_P')
    z_hub = turbine.hub_height
    m_n, g = turbine.rna['mass'], turbine.env['gravity']
    beta = (F * (z_hub - z_m) + m_n * g * (turbine.rna['cm_x'] + op.tower_top)) / c55
    assert op.platform_pitch == pytest.approx(beta, rel=0.01)
    surge = F / p.mooring_stiffness - z_m * math.sin(op.platform_pitch)
    assert op.surge == pytest.approx(surge, rel=0.01)


@pytest.mark.parametrize('platform', ['spar1', 'oc3_hywind'])
def test_every_wind_speed_from_cut_in_to_cut_out(models, oc3_controller, platform):
    """A steady state exists from 3 to 25 m/s; power and pitch follow the known NREL 5-MW trends."""
    winds = np.arange(3.0, 25.01, 0.5)
    ops = [operating_point(models[platform], oc3_controller, float(v)) for v in winds]
    power = np.array([o.gen_power for o in ops])
    pitch = np.array([o.blade_pitch for o in ops])
    below = winds < 11.0
    assert np.all(np.diff(power[below]) > 0)            # power rises below rated
    assert np.all(pitch[below] == 0.0)                  # minimum pitch below rated
    assert np.all(np.abs(power[winds >= 12.0] - 5e6) < 5e6 * 1e-4)   # rated power above
    assert np.all(np.diff(pitch[winds >= 12.0]) > 0)    # pitch to feather with wind
    thrust = np.array([o.thrust for o in ops])
    assert thrust[winds == 11.5][0] == pytest.approx(thrust.max(), rel=0.1)  # thrust peaks at rated
