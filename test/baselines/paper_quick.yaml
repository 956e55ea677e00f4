# Regression baseline of `fwt paper --quick` (issue 8): its key numbers, SI units, each group with
# its relative tolerance and why. test/test_paper.py runs the quick chain and compares. A change that
# moves a number fails CI unless the same commit updates this file with
#     fwt paper --quick --update-baseline
# and its commit message says why the numbers moved (docs/results.md).
written_by:
  fwt_version: 0.1.0
  code_sha256: 8c4cb3204e1a78ce8a44e87d2a674955d1416f74efec04da5efa541aaae21f6d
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
    platform.spar1.combi.omega: 0.18206160065409802
    platform.spar1.combi.zeta: 0.10691876017280105
    platform.spar1.rhp_zero.im: 0.19051835174447126
    platform.spar1.rhp_zero.re: 0.010206041692333363
    platform.spar1.surge.omega: 0.053128840780187564
    platform.spar1.surge.zeta: 0.022930634585157237
    platform.spar1.tower.omega: 2.94862606946249
    platform.spar1.tower.zeta: 0.03182585973775459
    platform.spar2.combi.omega: 0.21523944201273196
    platform.spar2.combi.zeta: 0.10934870935672622
    platform.spar2.rhp_zero.im: 0.22425298888003484
    platform.spar2.rhp_zero.re: 0.011413949938408125
    platform.spar2.surge.omega: 0.04872247662947637
    platform.spar2.surge.zeta: 0.019653292956296253
    platform.spar2.tower.omega: 3.0206783580139267
    platform.spar2.tower.zeta: 0.03074764050532256
    platform.spar3.combi.omega: 0.242469321013609
    platform.spar3.combi.zeta: 0.11050811270853418
    platform.spar3.rhp_zero.im: 0.25174805336766015
    platform.spar3.rhp_zero.re: 0.012395637255613835
    platform.spar3.surge.omega: 0.04517502390483288
    platform.spar3.surge.zeta: 0.01742917044598462
    platform.spar3.tower.omega: 3.0845001866944135
    platform.spar3.tower.zeta: 0.029881947029511205
    table1.spar1.combi.omega: 0.16270694384844808
    table1.spar1.combi.zeta: 0.11278031129800771
    table1.spar1.rhp_zero.im: 0.17131983560294337
    table1.spar1.rhp_zero.re: 0.010197524373829087
    table1.spar1.surge.omega: 0.05332240055697571
    table1.spar1.surge.zeta: 0.018951677296342978
    table1.spar1.tower.omega: 2.940244740167936
    table1.spar1.tower.zeta: 0.03204348478388146
    table1.spar2.combi.omega: 0.17876168268401216
    table1.spar2.combi.zeta: 0.09987967110231127
    table1.spar2.rhp_zero.im: 0.18654700422795065
    table1.spar2.rhp_zero.re: 0.009390323362033175
    table1.spar2.surge.omega: 0.050936358892444876
    table1.spar2.surge.zeta: 0.01834925764829224
    table1.spar2.tower.omega: 2.8648976774752875
    table1.spar2.tower.zeta: 0.03301042256544211
    table1.spar3.combi.omega: 0.18936286827325838
    table1.spar3.combi.zeta: 0.0904619445823265
    table1.spar3.rhp_zero.im: 0.19646429927175058
    table1.spar3.rhp_zero.re: 0.008725282063815074
    table1.spar3.surge.omega: 0.04879455216029856
    table1.spar3.surge.zeta: 0.017562067433251036
    table1.spar3.tower.omega: 2.80712479357438
    table1.spar3.tower.zeta: 0.033864870911470404
  boundary:
    platform.spar1.discon.Ti=115: 0.017506405857925157
    platform.spar1.discon.Ti=15: 0.014141204796492812
    platform.spar1.discon.Ti=65: 0.017152227001593683
    platform.spar1.paper.Ti=115: 0.01058193328852413
    platform.spar1.paper.Ti=15: 0.008547801755398014
    platform.spar1.paper.Ti=65: 0.010367846087919942
    platform.spar2.discon.Ti=115: 0.020025428127075726
    platform.spar2.discon.Ti=15: 0.016699961096329957
    platform.spar2.discon.Ti=65: 0.019673630918302057
    platform.spar2.paper.Ti=115: 0.012103665940294226
    platform.spar2.paper.Ti=15: 0.010093704315340634
    platform.spar2.paper.Ti=65: 0.011891034487838924
    platform.spar3.discon.Ti=115: 0.022125560233128592
    platform.spar3.discon.Ti=15: 0.01882622643176702
    platform.spar3.discon.Ti=65: 0.021775119172607812
    platform.spar3.paper.Ti=115: 0.013372426559484979
    platform.spar3.paper.Ti=15: 0.01137834828087346
    platform.spar3.paper.Ti=65: 0.013160624136263548
    table1.spar1.discon.Ti=115: 0.015990827481790197
    table1.spar1.discon.Ti=15: 0.012585497594668585
    table1.spar1.discon.Ti=65: 0.015632813018414057
    table1.spar1.paper.Ti=115: 0.009665825853684947
    table1.spar1.paper.Ti=15: 0.007607438014221767
    table1.spar1.paper.Ti=65: 0.009449420130085661
    table1.spar2.discon.Ti=115: 0.01719491171037098
    table1.spar2.discon.Ti=15: 0.013846743532308262
    table1.spar2.discon.Ti=65: 0.01684230378323256
    table1.spar2.paper.Ti=115: 0.010392859805263412
    table1.spar2.paper.Ti=15: 0.008369177256454703
    table1.spar2.paper.Ti=65: 0.01017973834833481
    table1.spar3.discon.Ti=115: 0.018005846154364617
    table1.spar3.discon.Ti=15: 0.014695938625172975
    table1.spar3.discon.Ti=65: 0.017656832560858145
    table1.spar3.paper.Ti=115: 0.010882520169223562
    table1.spar3.paper.Ti=15: 0.008882051264941102
    table1.spar3.paper.Ti=65: 0.01067158049872457
  reference_runs:
    platform.spar1.eog.oc3.overshoot: 0.14494123464223407
    platform.spar1.oc3.J: 2.056132905734345
    platform.spar2.eog.oc3.overshoot: 0.14383010218145897
    platform.spar2.oc3.J: 1.6167273151600376
    platform.spar3.eog.oc3.overshoot: 0.1428345190596152
    platform.spar3.oc3.J: 1.602154907958442
    table1.spar1.eog.oc3.overshoot: 0.14523292611126837
    table1.spar1.oc3.J: 1.8053039282218002
    table1.spar2.eog.oc3.overshoot: 0.145899941098792
    table1.spar2.oc3.J: 2.0974193447658105
    table1.spar3.eog.oc3.overshoot: 0.14646992669220316
    table1.spar3.oc3.J: 1.8813111074737228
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
    platform.spar2.boundary-discon.Ti: 5.0
    platform.spar2.boundary-discon.kp: 0.01112
    platform.spar2.boundary-paper.Ti: 100.0
    platform.spar2.boundary-paper.kp: 0.01206
    platform.spar2.grid.Ti: 5.0
    platform.spar2.grid.kp: 0.01796
    platform.spar3.all.Ti: 36.67
    platform.spar3.all.kp: 0.02868
    platform.spar3.boundary-discon.Ti: 100.0
    platform.spar3.boundary-discon.kp: 0.02206
    platform.spar3.boundary-paper.Ti: 100.0
    platform.spar3.boundary-paper.kp: 0.01333
    platform.spar3.grid.Ti: 36.67
    platform.spar3.grid.kp: 0.02868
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
    platform.4dof.spar1.own.del: 34923338.23681257
    platform.4dof.spar1.own.del_unnormalized: 168350414.54322976
    platform.4dof.spar1.own.rotor_speed_var: 0.00896145758996977
    platform.4dof.spar2.own.del: 55149455.80667279
    platform.4dof.spar2.own.del_unnormalized: 265851840.5064784
    platform.4dof.spar2.own.rotor_speed_var: 0.010717952758412244
    platform.4dof.spar3.own.del: 59159905.1880124
    platform.4dof.spar3.own.del_unnormalized: 285184494.54072183
    platform.4dof.spar3.own.rotor_speed_var: 0.008044147244603355
    platform.spar1.all.J: 0.6465985954158675
    platform.spar1.boundary-discon.J: 0.9062081635487683
    platform.spar1.boundary-paper.J: 1.4771782791521268
    platform.spar1.drivetrain.omega: 0.057076338252980086
    platform.spar1.drivetrain.zeta: 2.853816912649004
    platform.spar1.eog.optimal.overshoot: 0.1280704706170599
    platform.spar1.grid.J: 0.6465985954158675
    platform.spar2.all.J: 0.4342733874972058
    platform.spar2.boundary-discon.J: 0.6411433799018419
    platform.spar2.boundary-paper.J: 1.220298336756573
    platform.spar2.drivetrain.omega: 0.20379310399389833
    platform.spar2.drivetrain.zeta: 0.5094827599847458
    platform.spar2.eog.optimal.overshoot: 0.13840691864433796
    platform.spar2.grid.J: 0.4342733874972058
    platform.spar3.all.J: 0.464918937738744
    platform.spar3.boundary-discon.J: 0.6255362534530622
    platform.spar3.boundary-paper.J: 1.09964448559778
    platform.spar3.drivetrain.omega: 0.06417847542844776
    platform.spar3.drivetrain.zeta: 3.2089237714223886
    platform.spar3.eog.optimal.overshoot: 0.12072109282776089
    platform.spar3.grid.J: 0.464918937738744
    table1.spar1.all.J: 0.732969026942559
    table1.spar1.boundary-discon.J: 0.9687390435485345
    table1.spar1.boundary-paper.J: 1.562699340857287
    table1.spar1.drivetrain.omega: 0.05453237273052472
    table1.spar1.drivetrain.zeta: 2.7266186365262355
    table1.spar1.eog.optimal.overshoot: 0.13025146966991308
    table1.spar1.grid.J: 0.732969026942559
    table1.spar2.all.J: 0.6938515196977426
    table1.spar2.boundary-discon.J: 0.9227478267994995
    table1.spar2.boundary-paper.J: 1.49881985686516
    table1.spar2.drivetrain.omega: 0.05655887653060761
    table1.spar2.drivetrain.zeta: 2.8279438265303805
    table1.spar2.eog.optimal.overshoot: 0.1293077909228677
    table1.spar2.grid.J: 0.6938515196977426
    table1.spar3.all.J: 0.3839906981121717
    table1.spar3.boundary-discon.J: 0.8060455383768513
    table1.spar3.boundary-paper.J: 1.4014364294463313
    table1.spar3.drivetrain.omega: 0.05787591384045325
    table1.spar3.drivetrain.zeta: 2.8937956920226626
    table1.spar3.eog.optimal.overshoot: 0.12884151008716271
    table1.spar3.grid.J: 0.3839906981121717
