# NREL 5-MW baseline controller, OC3-Hywind variant (DISCON_OC3Hywind.F90, J. Jonkman).
# Sources are the keys of /work/shared/reference/model_data.md: [DISCON] = DISCON.F90, [DISCON-OC3] =
# DISCON_OC3Hywind.F90 (OpenFAST/r-test), [ED-OC3] = OC3-Hywind ElastoDyn file. SI units throughout.
# Loaded by fwt_controller.load_controller_params; every key is range-checked (fwt_controller/baseline.py).
name: nrel5mw_oc3
description: NREL 5-MW baseline, OC3-Hywind detuned gains, constant torque in region 3

# dt: fwt's choice (72 000 calls per simulated hour). [DISCON-OC3] PC_DT = VS_DT = 0.00125 s; in FAST the DLL
# acts every glue-code step, 0.0125 s in [FST-OC3].
dt: 0.05                      # s
gearbox_ratio: 97.0           # -; [ED-OC3] GBRatio
# [DISCON-OC3] "MAKE REGION 3 CONSTANT TORQUE INSTEAD OF CONSTANT POWER FOR HYWIND"; the 2.5 slope also uses PC_RefSpd
region3_law: constant_torque
# [DISCON] limits the pitch rate against its own previous command: PitRate = (PitComT - PitCom)/ElapTime
pitch_rate_reference: command

# generator-speed filter
CornerFreq: 1.570796          # rad/s (0.25 Hz); [DISCON] CornerFreq, unchanged in [DISCON-OC3]

# generator torque (HSS); all unchanged from [DISCON] in [DISCON-OC3]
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

# PI gains at zero pitch, paper notation (Sandner et al. 2014 eq. 14): KP = kp, KI = kp/Ti.
# [DISCON-OC3] PC_KP = 0.006275604 s, PC_KI = 0.0008965149 ("JASON:REDUCE GAINS FOR HYWIND");
# PC_KP/PC_KI = 6.9999997 s, so Ti = 7.0 s reproduces PC_KI to 5e-8 relative. Basis: zeta = 0.7, omega_n = 0.2 rad/s
# (model_data.md §2.5, derived). Give either {kp, Ti} or {KP, KI}, not both.
gains:
  kp: 0.006275604             # s; [DISCON-OC3] PC_KP
  Ti: 7.0                     # s; [DISCON-OC3] PC_KP/PC_KI

# nacelle-velocity feedback, used only by NacelleFeedbackController (not part of DISCON)
# (dP/dv)/(-dP/dtheta) at 16 m/s from the shipped Cp table; derivation in fwt_controller/floating_feedback.py
k_nv: 0.0265                  # rad/(m/s)
