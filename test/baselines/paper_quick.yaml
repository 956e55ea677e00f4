# Regression baseline of `fwt paper --quick` (issue 8): its key numbers, SI units, each group with
# its relative tolerance and why. test/test_paper.py runs the quick chain and compares. A change that
# moves a number fails CI unless the same commit updates this file with
#     fwt paper --quick --update-baseline
# and its commit message says why the numbers moved (docs/results.md).
written_by:
  fwt_version: 0.1.0
  code_sha256: 6a29881780a5e4b63a9c4070b1642251e28b2e1b93f63d1fb85f29943c5de057
profile: quick
config:
  path: config/studies/paper.yaml
  sha256: 2c27140c491989d30040ff9b1d84fac3f298a51ea7c8f6bd87561c9949a75f09
tolerances:
  table1:
    rel: 1.0e-08
    why: 'drafts by brentq with xtol 1e-9 m on ~100 m (1e-11) and closed-form sums: only summation order can move
      them'
  modes:
    rel: 1.0e-06
    why: 'eigenvalues of central differences with fixed steps h = 1e-6 ... 1e-3: roundoff (1e-16) is amplified by
      at most 1/h = 1e6, i.e. <= 1e-10; 1e-6 leaves 1e4 of margin and catches any model change (the effects discussed
      are >= 0.1 %)'
  boundary:
    rel: 1.0e-06
    why: k_p on the imaginary axis by brentq with xtol 1e-9 s on ~1e-2 s (1e-7); same central differences as the
      modes
  reference_runs:
    rel: 1.0e-06
    why: 'statistics of deterministic 300-600 s runs with FIXED gains (the OC3 ones): perturbing the wind by 1e-13
      moves J, sigmas and the overshoot by <= 5e-13 (measured, spar 1), so roundoff from reordered float operations
      stays below 1e-9; 1e-6 catches any physical change'
  reference_dels:
    rel: 1.0e-05
    why: 'rainflow DELs of the fixed-gain runs: as reference_runs, plus the rare split of a cycle at a roundoff-level
      turning point, whose m = 4 weight is negligible'
  optimum:
    rel: 0.001
    why: 'the optimal gains are points of the grid or of the linear boundary, rounded to 4 significant digits: a
      1e-10 change of the boundary can flip that rounding by one unit of the 4th digit (<= 1e-3 relative); another
      optimum moves k_p by a grid step (>= 10 %) or T_i by >= 30 %, and fails'
  optimum_runs:
    rel: 0.001
    why: J, the overshoot, the drivetrain pole, the variance and the DELs of the optimal gains inherit the optimum
      tolerance (a 1e-3 change of k_p moves them by less)
values:
  table1:
    spar1.T55: 33.25944818919517
    spar1.draft: 138.23482928170208
    spar1.platform.A11: 7135813.553363856
    spar1.platform.A55_cm: 20012445991.097305
    spar1.system_mass: 7135813.553363856
    spar1.table1.A11: 7100000.0
    spar1.table1.A55_cm: 21000000000.00003
    spar2.T55: 28.311146434546938
    spar2.draft: 105.51314185032155
    spar2.platform.A11: 8517250.382963628
    spar2.platform.A55_cm: 14355054823.434723
    spar2.system_mass: 8517250.38296363
    spar2.table1.A11: 7100000.0
    spar2.table1.A55_cm: 21000000000.0
    spar3.T55: 25.238764130943274
    spar3.draft: 85.38437567516225
    spar3.platform.A11: 9934752.69622661
    spar3.platform.A55_cm: 11157677397.228127
    spar3.system_mass: 9934752.69622661
    spar3.table1.A11: 7100000.0
    spar3.table1.A55_cm: 21000000000.000004
  modes:
    platform.spar1.combi.omega: 0.18205655193534567
    platform.spar1.combi.zeta: 0.1069099616514894
    platform.spar1.rhp_zero.im: 0.1905124264899541
    platform.spar1.rhp_zero.re: 0.010205013996535835
    platform.spar1.surge.omega: 0.05312800750984016
    platform.spar1.surge.zeta: 0.022930675288114825
    platform.spar1.surge_pole.oc3_discon.re: 0.0008846725269117826
    platform.spar1.surge_pole.oc3_paper.re: 0.0010394296587829168
    platform.spar1.surge_pole.open_loop.re: -0.0012182610889126706
    platform.spar1.tower.omega: 2.9485411668683135
    platform.spar1.tower.zeta: 0.0318269886632076
    platform.spar2.combi.omega: 0.21523194009283025
    platform.spar2.combi.zeta: 0.10933804592595302
    platform.spar2.rhp_zero.im: 0.22424442276553114
    platform.spar2.rhp_zero.re: 0.011412559656829963
    platform.spar2.surge.omega: 0.0487215130993537
    platform.spar2.surge.zeta: 0.019653174364441948
    platform.spar2.surge_pole.oc3_discon.re: 0.0007375628694314953
    platform.spar2.surge_pole.oc3_paper.re: 0.0008454680978652825
    platform.spar2.surge_pole.open_loop.re: -0.0009575323922410407
    platform.spar2.tower.omega: 3.0205558171221707
    platform.spar2.tower.zeta: 0.03074909417907004
    platform.spar3.combi.omega: 0.24245944245105652
    platform.spar3.combi.zeta: 0.11049548674075355
    platform.spar3.rhp_zero.im: 0.25173692953269944
    platform.spar3.rhp_zero.re: 0.012393851564500851
    platform.spar3.surge.omega: 0.04517391910845829
    platform.spar3.surge.zeta: 0.01742894507008248
    platform.spar3.surge_pole.oc3_discon.re: 0.0006342153393664256
    platform.spar3.surge_pole.oc3_paper.re: 0.0007133062685104581
    platform.spar3.surge_pole.open_loop.re: -0.0007873337547416688
    platform.spar3.tower.omega: 3.084334005645876
    platform.spar3.tower.zeta: 0.02988372568689685
    table1.spar1.combi.omega: 0.16270123365304792
    table1.spar1.combi.zeta: 0.11276954875732823
    table1.spar1.rhp_zero.im: 0.17131305206133088
    table1.spar1.rhp_zero.re: 0.01019632558161527
    table1.spar1.surge.omega: 0.0533216322789628
    table1.spar1.surge.zeta: 0.01895199291133106
    table1.spar1.surge_pole.oc3_discon.re: 0.0007479000504454917
    table1.spar1.surge_pole.oc3_paper.re: 0.000870474720998703
    table1.spar1.surge_pole.open_loop.re: -0.0010105511969715044
    table1.spar1.tower.omega: 2.940147256613729
    table1.spar1.tower.zeta: 0.03204479267393018
    table1.spar2.combi.omega: 0.1787551907298367
    table1.spar2.combi.zeta: 0.0998688929397951
    table1.spar2.rhp_zero.im: 0.18653946142869393
    table1.spar2.rhp_zero.re: 0.009389087444614258
    table1.spar2.surge.omega: 0.05093531224377786
    table1.spar2.surge.zeta: 0.018349365342406256
    table1.spar2.surge_pole.oc3_discon.re: 0.0007085115660359414
    table1.spar2.surge_pole.oc3_paper.re: 0.0008178881466342405
    table1.spar2.surge_pole.open_loop.re: -0.0009346306531906184
    table1.spar2.tower.omega: 2.8648044995955164
    table1.spar2.tower.zeta: 0.033011857489246024
    table1.spar3.combi.omega: 0.18935612657087283
    table1.spar3.combi.zeta: 0.09045102075351154
    table1.spar3.rhp_zero.im: 0.1964565174112997
    table1.spar3.rhp_zero.re: 0.008724017583127228
    table1.spar3.surge.omega: 0.048793202932270414
    table1.spar3.surge.zeta: 0.0175619998894054
    table1.spar3.surge_pole.oc3_discon.re: 0.0006656643688274753
    table1.spar3.surge_pole.oc3_paper.re: 0.0007610288996113138
    table1.spar3.surge_pole.open_loop.re: -0.0008569062245002683
    table1.spar3.tower.omega: 2.807034862319796
    table1.spar3.tower.zeta: 0.03386640897229932
  boundary:
    platform.spar1.discon.Ti=115: 0.017506033037149326
    platform.spar1.discon.Ti=15: 0.014140843223068847
    platform.spar1.discon.Ti=65: 0.01715185577322842
    platform.spar1.paper.Ti=115: 0.010581707919692781
    platform.spar1.paper.Ti=15: 0.008547583120251853
    platform.spar1.paper.Ti=65: 0.010367621681915764
    platform.spar2.discon.Ti=115: 0.0200248682953911
    platform.spar2.discon.Ti=15: 0.016699417035667068
    platform.spar2.discon.Ti=65: 0.01967307325036041
    platform.spar2.paper.Ti=115: 0.012103327546517592
    platform.spar2.paper.Ti=15: 0.010093375457652638
    platform.spar2.paper.Ti=65: 0.011890697402275984
    platform.spar3.discon.Ti=115: 0.022124821891346444
    platform.spar3.discon.Ti=15: 0.018825508840278043
    platform.spar3.discon.Ti=65: 0.02177438360813201
    platform.spar3.paper.Ti=115: 0.013371980276589802
    platform.spar3.paper.Ti=15: 0.011377914544875198
    platform.spar3.paper.Ti=65: 0.013160179532530495
    table1.spar1.discon.Ti=115: 0.015990408452373324
    table1.spar1.discon.Ti=15: 0.01258509092092081
    table1.spar1.discon.Ti=65: 0.015632395679694596
    table1.spar1.paper.Ti=115: 0.009665572519355322
    table1.spar1.paper.Ti=15: 0.007607192085786522
    table1.spar1.paper.Ti=65: 0.00944916785335717
    table1.spar2.discon.Ti=115: 0.01719443199325594
    table1.spar2.discon.Ti=15: 0.013846277146979682
    table1.spar2.discon.Ti=65: 0.016841825950648787
    table1.spar2.paper.Ti=115: 0.010392569837216831
    table1.spar2.paper.Ti=15: 0.008368895350252089
    table1.spar2.paper.Ti=65: 0.010179449519720295
    table1.spar3.discon.Ti=115: 0.018005346635200044
    table1.spar3.discon.Ti=15: 0.01469545373206806
    table1.spar3.discon.Ti=65: 0.017656335071707666
    table1.spar3.paper.Ti=115: 0.01088221823510279
    table1.spar3.paper.Ti=15: 0.008881758176175042
    table1.spar3.paper.Ti=65: 0.010671279791962187
  reference_runs:
    platform.spar1.eog.oc3.overshoot: 0.14494209708864103
    platform.spar1.oc3.J: 2.056123886829677
    platform.spar2.eog.oc3.overshoot: 0.14383131362547474
    platform.spar2.oc3.J: 1.6167202897724355
    platform.spar3.eog.oc3.overshoot: 0.14283603529984124
    platform.spar3.oc3.J: 1.6021112882535757
    table1.spar1.eog.oc3.overshoot: 0.1452339041941857
    table1.spar1.oc3.J: 1.8050265254558422
    table1.spar2.eog.oc3.overshoot: 0.14590095914558576
    table1.spar2.oc3.J: 2.097393354289846
    table1.spar3.eog.oc3.overshoot: 0.14647097318733304
    table1.spar3.oc3.J: 1.88135519154725
  reference_dels: {}
  optimum:
    platform.spar1.all.Ti: 5.0
    platform.spar1.all.kp: 0.02267
    platform.spar1.boundary-discon.Ti: 100.0
    platform.spar1.boundary-discon.kp: 0.01744
    platform.spar1.boundary-paper.Ti: 100.0
    platform.spar1.boundary-paper.kp: 0.01054
    platform.spar1.grid.Ti: 5.0
    platform.spar1.grid.kp: 0.02267
    platform.spar2.all.Ti: 5.0
    platform.spar2.all.kp: 0.01796
    platform.spar2.boundary-discon.Ti: 36.67
    platform.spar2.boundary-discon.kp: 0.01902
    platform.spar2.boundary-paper.Ti: 100.0
    platform.spar2.boundary-paper.kp: 0.01206
    platform.spar2.grid.Ti: 5.0
    platform.spar2.grid.kp: 0.01796
    platform.spar3.all.Ti: 36.67
    platform.spar3.all.kp: 0.02867
    platform.spar3.boundary-discon.Ti: 100.0
    platform.spar3.boundary-discon.kp: 0.02206
    platform.spar3.boundary-paper.Ti: 100.0
    platform.spar3.boundary-paper.kp: 0.01333
    platform.spar3.grid.Ti: 36.67
    platform.spar3.grid.kp: 0.02867
    table1.spar1.all.Ti: 100.0
    table1.spar1.all.kp: 0.0207
    table1.spar1.boundary-discon.Ti: 100.0
    table1.spar1.boundary-discon.kp: 0.01592
    table1.spar1.boundary-paper.Ti: 100.0
    table1.spar1.boundary-paper.kp: 0.009624
    table1.spar1.grid.Ti: 100.0
    table1.spar1.grid.kp: 0.0207
    table1.spar2.all.Ti: 36.67
    table1.spar2.all.kp: 0.02227
    table1.spar2.boundary-discon.Ti: 100.0
    table1.spar2.boundary-discon.kp: 0.01713
    table1.spar2.boundary-paper.Ti: 100.0
    table1.spar2.boundary-paper.kp: 0.01035
    table1.spar2.grid.Ti: 36.67
    table1.spar2.grid.kp: 0.02227
    table1.spar3.all.Ti: 5.0
    table1.spar3.all.kp: 0.02332
    table1.spar3.boundary-discon.Ti: 100.0
    table1.spar3.boundary-discon.kp: 0.01794
    table1.spar3.boundary-paper.Ti: 100.0
    table1.spar3.boundary-paper.kp: 0.01084
    table1.spar3.grid.Ti: 5.0
    table1.spar3.grid.kp: 0.02332
  optimum_runs:
    platform.4dof.spar1.own.del: 34930084.08604258
    platform.4dof.spar1.own.del_unnormalized: 168382933.38511762
    platform.4dof.spar1.own.rotor_speed_var: 0.008963267926000535
    platform.4dof.spar2.own.del: 49267292.20418594
    platform.4dof.spar2.own.del_unnormalized: 237496456.08775964
    platform.4dof.spar2.own.rotor_speed_var: 0.008407919438383649
    platform.4dof.spar3.own.del: 59065284.77714324
    platform.4dof.spar3.own.del_unnormalized: 284728370.1780948
    platform.4dof.spar3.own.rotor_speed_var: 0.008001335393369965
    platform.9dof.spar1.own.del: 35130490.75477659
    platform.9dof.spar1.own.del_unnormalized: 169349007.86315918
    platform.9dof.spar1.own.rotor_speed_var: 0.008927285363946276
    platform.9dof.spar1.own.tower_base_moment_ss.del: 1321744.76201928
    platform.9dof.spar1.own.tower_base_moment_ss.del_unnormalized: 6371563.826385151
    platform.9dof.spar2.own.del: 49241051.65085319
    platform.9dof.spar2.own.del_unnormalized: 237369961.65010145
    platform.9dof.spar2.own.rotor_speed_var: 0.008297912428915012
    platform.9dof.spar2.own.tower_base_moment_ss.del: 2823982.817525444
    platform.9dof.spar2.own.tower_base_moment_ss.del_unnormalized: 13613208.301267982
    platform.9dof.spar3.own.del: 60044620.222604655
    platform.9dof.spar3.own.del_unnormalized: 289449325.74947596
    platform.9dof.spar3.own.rotor_speed_var: 0.008111617153164651
    platform.9dof.spar3.own.tower_base_moment_ss.del: 4710295.733291029
    platform.9dof.spar3.own.tower_base_moment_ss.del_unnormalized: 22706312.722558502
    platform.spar1.all.J: 0.646523036173524
    platform.spar1.boundary-discon.J: 0.9062064572962406
    platform.spar1.boundary-paper.J: 1.4771645697857996
    platform.spar1.drivetrain.omega: 0.05707633812009953
    platform.spar1.drivetrain.zeta: 2.853816906004977
    platform.spar1.eog.optimal.overshoot: 0.12807123957938682
    platform.spar1.grid.J: 0.646523036173524
    platform.spar2.all.J: 0.43385902939325993
    platform.spar2.boundary-discon.J: 0.6691553946894954
    platform.spar2.boundary-paper.J: 1.2202819946044552
    platform.spar2.drivetrain.omega: 0.0984174010999838
    platform.spar2.drivetrain.zeta: 1.8044830491682031
    platform.spar2.eog.optimal.overshoot: 0.1255264509348193
    platform.spar2.grid.J: 0.43385902939325993
    platform.spar3.all.J: 0.4649291630175556
    platform.spar3.boundary-discon.J: 0.6254816185029466
    platform.spar3.boundary-paper.J: 1.0996291021162614
    platform.spar3.drivetrain.omega: 0.06417847509219249
    platform.spar3.drivetrain.zeta: 3.208923754609625
    platform.spar3.eog.optimal.overshoot: 0.12072239483340197
    platform.spar3.grid.J: 0.4649291630175556
    table1.spar1.all.J: 0.7329315574305717
    table1.spar1.boundary-discon.J: 0.9687042679592289
    table1.spar1.boundary-paper.J: 1.5626657771082537
    table1.spar1.drivetrain.omega: 0.05453237260356683
    table1.spar1.drivetrain.zeta: 2.726618630178341
    table1.spar1.eog.optimal.overshoot: 0.13025237086139674
    table1.spar1.grid.J: 0.7329315574305717
    table1.spar2.all.J: 0.6938185906057157
    table1.spar2.boundary-discon.J: 0.9227186456227136
    table1.spar2.boundary-paper.J: 1.4987905758201545
    table1.spar2.drivetrain.omega: 0.056558876330215384
    table1.spar2.drivetrain.zeta: 2.827943816510769
    table1.spar2.eog.optimal.overshoot: 0.1293087109507589
    table1.spar2.grid.J: 0.6938185906057157
    table1.spar3.all.J: 0.3840708143760481
    table1.spar3.boundary-discon.J: 0.8060790827834982
    table1.spar3.boundary-paper.J: 1.401451028866386
    table1.spar3.drivetrain.omega: 0.05787591353721947
    table1.spar3.drivetrain.zeta: 2.8937956768609734
    table1.spar3.eog.optimal.overshoot: 0.12884247621089884
    table1.spar3.grid.J: 0.3840708143760481
