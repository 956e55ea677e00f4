# NREL 5-MW baseline controller, onshore / fixed-bottom version (DISCON.F90, J. Jonkman).
# Sources are the keys of /work/shared/reference/model_data.md: [DISCON] = DISCON.F90 (OpenFAST/r-test),
# [ED-OC3] = ElastoDyn file (same drivetrain as onshore). SI units throughout.
# Loaded by fwt_controller.load_controller_params; every key is range-checked (fwt_controller/baseline.py).
name: nrel5mw_onshore
description: NREL 5-MW baseline, onshore gains, constant power in region 3

# dt: fwt's choice (72 000 calls per simulated hour). [DISCON] PC_DT = VS_DT = 0.000125 s in r-test; in FAST the
# DLL acts every glue-code step.
dt: 0.05                      # s
gearbox_ratio: 97.0           # -; [ED-OC3] GBRatio (NREL 5-MW drivetrain)
region3_law: constant_power   # [DISCON] GenTrq = VS_RtPwr/GenSpeedF in region 3
# [DISCON] limits the pitch rate against its own previous command: PitRate = (PitComT - PitCom)/ElapTime
pitch_rate_reference: command

# generator-speed filter
CornerFreq: 1.570796          # rad/s (0.25 Hz); [DISCON] CornerFreq

# generator torque (HSS)
VS_CtInSp: 70.16224           # rad/s (670 rpm); region 1 / 1.5; [DISCON] VS_CtInSp
VS_Rgn2Sp: 91.21091           # rad/s (871 rpm); region 1.5 / 2; [DISCON] VS_Rgn2Sp
VS_RtGnSp: 121.6805           # rad/s (99 % of PC_RefSpd); region 2.5 / 3; [DISCON] VS_RtGnSp
VS_Rgn2K: 2.332287            # N*m/(rad/s)^2; region-2 torque constant; [DISCON] VS_Rgn2K
VS_SlPc: 10.0                 # %; region-2.5 slip; [DISCON] VS_SlPc
VS_RtPwr: 5296610.0           # W; 5 MW / 0.944 generator efficiency; [DISCON] VS_RtPwr
VS_MaxTq: 47402.91            # N*m; 10 % above 43 093.55 N*m; [DISCON] VS_MaxTq
VS_MaxRat: 15000.0            # N*m/s; [DISCON] VS_MaxRat
VS_Rgn3MP: 0.01745329         # rad (1 deg); pitch that forces region 3; [DISCON] VS_Rgn3MP

# collective pitch
PC_RefSpd: 122.9096           # rad/s (1173.7 rpm); [DISCON] PC_RefSpd
PC_KK: 0.1099965              # rad (6.302336 deg); gain-scheduling corner; [DISCON] PC_KK
PC_MinPit: 0.0                # rad; [DISCON] PC_MinPit
PC_MaxPit: 1.570796           # rad (90 deg); [DISCON] PC_MaxPit
PC_MaxRat: 0.1396263          # rad/s (8 deg/s); [DISCON] PC_MaxRat

# PI gains at zero pitch, DISCON notation (equivalently kp = 0.01882681 s, Ti = 2.333333 s).
# Basis: zeta = 0.7, omega_n = 0.6 rad/s (model_data.md §1.3, derived). Give either {kp, Ti} or {KP, KI}, not both.
gains:
  KP: 0.01882681              # s; [DISCON] PC_KP
  KI: 0.008068634             # -; [DISCON] PC_KI

# nacelle-velocity feedback, used only by NacelleFeedbackController (not part of DISCON); 0 for a fixed-bottom turbine
k_nv: 0.0                     # rad/(m/s)
