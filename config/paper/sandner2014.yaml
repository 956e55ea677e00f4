# The numbers that Sandner, Schlipf, Matha, Cheng, "Integrated optimization of floating wind turbine
# systems", OMAE 2014 (text: /work/shared/paper/) states, each with where it stands in the paper.
# ONE place: `fwt paper` (fwt_studies/paper_data.py), `fwt linearize` / `fwt stability` and the docs
# read them from here. SI units (rad/s, s, m, kg, N m); the paper's own units are noted where it used
# others. `status`: stated (a number printed in a table or the text), read (read off a figure's axis),
# inferred (deduced from the paper; how is said in `note`).
#
# Every leaf is {value, where, status[, note]}; `value` may be a list (one entry per spar 1, 2, 3).
source: "Sandner F, Schlipf D, Matha D, Cheng PW. Integrated optimization of floating wind turbine systems. OMAE2014-24244"

table1:                      # Table 1, "Parameters of the simplified FWT model"
  radius:        {value: [4.0, 5.0, 6.0], unit: m, where: "Table 1, spar radius R_spar", status: stated}
  draft:         {value: [138.5, 105.8, 85.7], unit: m, where: "Table 1, spar draft l_spar", status: stated}
  system_mass:   {value: [7.1e+6, 8.5e+6, 9.9e+6], unit: kg, where: "Table 1, FWT mass m_FWT", status: stated}
  mooring_c11:   {value: 41180.0, unit: N/m, where: "Table 1, mooring line stiffness c11", status: stated}
  A11:           {value: 7.1e+6, unit: kg, where: "Table 1, added mass A11,inf", status: stated}
  A55:           {value: 2.1e+10, unit: kg m^2, where: "Table 1, added mass A55,inf", status: stated}
  A15:           {value: 0.0, unit: kg m, where: "Table 1, added mass A15,inf = A51,inf", status: stated}
  drag_coefficient: {value: 0.6, unit: '-', where: "Table 1, Morison damping coefficient C_D", status: stated}

fig1:                        # Fig. 1 and the text around it (p. 2-3)
  C55:           {value: 1.4e+9, unit: N m/rad, where: "p. 3, text under eq. 1 and Fig. 1: C55 = 1.4e9 Nm/rad for all geometries", status: stated}
  added_mass_coefficient: {value: 1.0, unit: '-', where: "p. 3, 'an added mass constant of C_M = 1'", status: stated}
  radius_range:  {value: [4.0, 6.0], unit: m, where: "Fig. 1, x axis 4 ... 6 m", status: read}
  draft_range:   {value: [80.0, 140.0], unit: m, where: "Fig. 1, l_spar axis 80 ... 140 m", status: read}
  mass_range:    {value: [7.0e+6, 10.0e+6], unit: kg, where: "Fig. 1, m_FWT axis 7 ... 10 (1000 t)", status: read}
  inertia_range: {value: [1.5e+10, 3.0e+10], unit: kg m^2, where: "Fig. 1, I22 + I22a axis 1.5 ... 3 (1e10 kg m^2)", status: read}
  T55_range:     {value: [40.0, 60.0], unit: s, where: "Fig. 1, T_eig55 axis 40 ... 60 s (the extracted axis is garbled)", status: read,
                  note: "eq. 2 with Fig. 1's own inertia axis and C55 = 1.4e9 gives 20-29 s; the 40-60 s axis does not fit eq. 2"}
  wave_period_range: {value: [10.0, 25.0], unit: s, where: "p. 3, 'a common wave spectrum with T_p = 10 ... 25 s'", status: stated}

linear:                      # Fig. 4 and its text (p. 6), Fig. 6 and 7 (p. 7)
  wind:          {value: 16.0, unit: m/s, where: "p. 6, 'reference wind speed v0 = 16 m/s'", status: stated}
  surge_omega:   {value: 0.045, unit: rad/s, where: "p. 6, 'omega_surge = 0.045 rad/s'", status: stated}
  combi_omega_text: {value: 0.25, unit: rad/s, where: "p. 6, 'combined eigenmode ... at about omega_combi = 0.25 rad/s'", status: stated,
                  note: "Table 2 gives 0.19 / 0.21 / 0.23 rad/s per spar; the text's 0.25 is a round figure for all"}
  tower_omega:   {value: 2.9, unit: rad/s, where: "p. 6, 'omega_tower = 2.9 rad/s'", status: stated}
  tower_omega_onshore: {value: 2.3, unit: rad/s, where: "p. 6, 'fixed tower base omega_tower,onshore = 2.3 rad/s'", status: stated}
  theta_K:       {value: 0.10995574287564276, unit: rad, where: "p. 7, under Fig. 5: theta_K = 6.3 deg", status: stated}
  fig6_Ti:       {value: 10.0, unit: s, where: "Fig. 6 caption and p. 7: T_i = 10 s", status: stated}
  fig6_kp:       {value: [0.004, 0.05], unit: s, where: "Fig. 6 caption: k_p = 0.004 ... 0.05", status: stated}
  fig7_Ti:       {value: [15.0, 25.0, 35.0, 45.0, 55.0, 65.0, 75.0, 85.0, 95.0, 105.0, 115.0], unit: s, where: "Fig. 7 legend", status: stated}
  fig7_combi_imag_range: {value: [0.188, 0.194], unit: rad/s, where: "Fig. 7, Im(lambda_combi) axis of platform 1", status: read}

table2:                      # Table 2, "Comparison of open loop platform poles with the optimal closed loop controller poles"
  combi_omega:   {value: [0.19, 0.21, 0.23], unit: rad/s, where: "Table 2, FWT (OL) omega_combi", status: stated}
  combi_zeta:    {value: [0.108, 0.094, 0.087], unit: '-', where: "Table 2, FWT (OL) xi_combi", status: stated}
  drivetrain_omega: {value: [0.068, 0.092, 0.12], unit: rad/s, where: "Table 2, Drivetrain (CL) omega", status: stated}
  drivetrain_zeta:  {value: [2.55, 1.9, 1.47], unit: '-', where: "Table 2, Drivetrain (CL) xi", status: stated}

fig8:                        # Fig. 8 and its text (p. 8)
  wind:          {value: 16.0, unit: m/s, where: "p. 8, 'turbulent wind speed of v0 = 16 m/s without waves'", status: stated}
  k_phi:         {value: 10.0, unit: '-', where: "p. 8, eq. 15, k_phi = 10", status: stated}
  k_xt:          {value: 1.0, unit: '-', where: "p. 8, eq. 15, k_xt = 1", status: stated}
  cost_range:    {value: [0.6, 1.0], unit: '-', where: "Fig. 8, cost function J axis 0.6 ... 1", status: read}
  Ti_range:      {value: [0.0, 100.0], unit: s, where: "Fig. 8, T_i axis 0 ... 100 s", status: read}
  optimal_kp:    {value: [0.012367, 0.0087582, 0.0075637], unit: s, where: "Fig. 8, k_p axis tick labels 7.5637, 8.7582, 12.367 (x 1e-3)", status: inferred,
                  note: "the k_p axis carries three non-round tick labels beside the round 6, 10, 11; the caption says the optimal gains are marked with vertical lines, so they are read as the optima, assigned to the spars by the text (spar 1 highest k_p)"}

fig9:                        # Fig. 9 and its text (p. 8)
  wind:          {value: 16.0, unit: m/s, where: "Fig. 9 caption: EOG at v0 = 16 m/s", status: stated}
  overshoot:     {value: 0.15, unit: '-', where: "p. 8, 'The maximum overshoot of the rotor speed is about 15 % of the rated rotor speed'", status: stated,
                  note: "Fig. 9's rotor-speed axis spans 11.8 ... 12.2 rpm, which cannot show a 15 % overshoot of 12.1 rpm (13.9 rpm)"}
  rotor_speed_axis: {value: [11.8, 12.2], unit: rpm, where: "Fig. 9, rotor speed axis", status: read}

table3:                      # Table 3, "Wind wave climate for final selection of FWT", and p. 9
  wind:          {value: [16.0, 18.0, 20.0], unit: m/s, where: "Table 3, reference wind speed v0", status: stated}
  Hs:            {value: [4.3, 4.7, 5.1], unit: m, where: "Table 3, significant wave height Hs", status: stated}
  Tp:            {value: [13.5, 15.1, 14.0], unit: s, where: "Table 3, peak spectral period Tp", status: stated}
  duration:      {value: 3600.0, unit: s, where: "p. 9, 'a one-hour simulation has been performed'", status: stated}
  turbulence_class: {value: A, unit: '-', where: "p. 9, 'turbulent wind fields of IEC Class A'", status: stated}

fig10:                       # Fig. 10 (p. 9)
  rotor_speed_var_axis: {value: [0.0, 0.015], unit: (rad/s)^2, where: "Fig. 10, sigma^2(phi-dot) axis 0 ... 0.015", status: read}
  del_axis:      {value: [0.0, 3.0e+8], unit: N m, where: "Fig. 10, Delta S_eq tower-base axis 0 ... 3 (x 1e8 N m)", status: read}

# The paper's qualitative statements that `fwt paper` checks (fwt_studies/paper_report.py decides each
# one, by id, and says why).
claims:
  fig1_trends:   {where: "p. 3, Fig. 1", text: "the spar draft decreases and the system mass increases with the radius; I22 + I22a and the pitch eigenperiod T_eig55 decrease"}
  fig4_modes:    {where: "p. 6, Fig. 4", text: "G(v -> x_t,isys) shows the surge resonance, the combined platform mode and the tower mode"}
  tower_above_onshore: {where: "p. 6", text: "the floating tower mode (2.9 rad/s) is slightly higher than the fixed-base one (2.3 rad/s)"}
  rhp_zeros:     {where: "p. 6-7, Fig. 4 and 6", text: "a zero in the right half plane, from dF_a/dv < 0, is the main challenge for the PI controller"}
  fig6_poles:    {where: "p. 7, Fig. 6", text: "as k_p grows the rotor pole moves left (more stable), the combi pole moves right until it crosses the imaginary axis; the surge pole stays fairly constant"}
  fig7_imag:     {where: "p. 7, Fig. 7", text: "the imaginary part of the combi pole increases with k_p"}
  fig7_Ti:       {where: "p. 7, Fig. 7", text: "a larger T_i allows a larger k_p (the stability boundary rises with T_i)"}
  beyond_boundary: {where: "p. 7", text: "the nonlinear model still performs fairly well with gains that put the linear combi pole in the right half plane"}
  fig8_trend:    {where: "p. 8, Fig. 8", text: "platform 1 has the highest optimal k_p and the highest T_i; both decrease for platforms 2 and 3"}
  oc3_like_spar2: {where: "p. 8", text: "the OC3 gains are roughly comparable to (the optimum of) platform 2"}
  fig9_better:   {where: "p. 8-9, Fig. 9", text: "in the EOG the adapted gains give better rotor-speed tracking and platform damping than the OC3 gains, for all platforms"}
  table2_omega:  {where: "p. 9, Table 2", text: "the optimal controller's drivetrain frequency rises with the platform (combi) frequency"}
  table2_zeta:   {where: "p. 9, Table 2", text: "the controller's drivetrain damping falls together with the platform's open-loop damping"}
  fig10_spar1_best: {where: "p. 9, Fig. 10", text: "platform 1 (largest draft) is best in both rotor-speed variance and tower-base DEL; the others are worse in both"}
  fig10_damping: {where: "p. 9", text: "the Fig. 10 results correlate with the open-loop damping of the platform (Table 2)"}
