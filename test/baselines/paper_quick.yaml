# Regression baseline of `fwt paper --quick` (issue 8): its key numbers, SI units, each group with
# its relative tolerance and why. test/test_paper.py runs the quick chain and compares. A change that
# moves a number fails CI unless the same commit updates this file with
#     fwt paper --quick --update-baseline
# and its commit message says why the numbers moved (docs/results.md).
written_by:
  fwt_version: 0.1.0
  code_sha256: 674d44b7999c48c487cbf2b667e988a2b03c1c73bfd56c3ae0143c1befeb74d0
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
    platform.spar1.combi.omega: 0.18205655193547082
    platform.spar1.combi.zeta: 0.10690996165153194
    platform.spar1.rhp_zero.im: 0.19051242649007716
    platform.spar1.rhp_zero.re: 0.010205013996515792
    platform.spar1.surge.omega: 0.05312800750983388
    platform.spar1.surge.zeta: 0.0229306752881912
    platform.spar1.surge_pole.oc3_discon.re: 0.0008846725269142147
    platform.spar1.surge_pole.oc3_paper.re: 0.0010394296587860159
    platform.spar1.surge_pole.open_loop.re: -0.0012182610889165844
    platform.spar1.tower.omega: 2.9485411668674564
    platform.spar1.tower.zeta: 0.03182698866369572
    platform.spar2.combi.omega: 0.21523194009270247
    platform.spar2.combi.zeta: 0.10933804592599021
    platform.spar2.rhp_zero.im: 0.2242444227654062
    platform.spar2.rhp_zero.re: 0.011412559656829841
    platform.spar2.surge.omega: 0.048721513099371144
    platform.spar2.surge.zeta: 0.019653174364433208
    platform.spar2.surge_pole.oc3_discon.re: 0.000737562869431295
    platform.spar2.surge_pole.oc3_paper.re: 0.0008454680978655302
    platform.spar2.surge_pole.open_loop.re: -0.0009575323922409577
    platform.spar2.tower.omega: 3.020555817121793
    platform.spar2.tower.zeta: 0.030749094179073982
    platform.spar3.combi.omega: 0.24245944245091494
    platform.spar3.combi.zeta: 0.11049548674079038
    platform.spar3.rhp_zero.im: 0.25173692953256105
    platform.spar3.rhp_zero.re: 0.012393851564500385
    platform.spar3.surge.omega: 0.04517391910844208
    platform.spar3.surge.zeta: 0.017428945070090778
    platform.spar3.surge_pole.oc3_discon.re: 0.0006342153393665119
    platform.spar3.surge_pole.oc3_paper.re: 0.0007133062685107816
    platform.spar3.surge_pole.open_loop.re: -0.0007873337547417611
    platform.spar3.tower.omega: 3.084334005646055
    platform.spar3.tower.zeta: 0.029883725686895284
    table1.spar1.combi.omega: 0.16270123365287323
    table1.spar1.combi.zeta: 0.11276954875744105
    table1.spar1.rhp_zero.im: 0.17131305206115946
    table1.spar1.rhp_zero.re: 0.0101963255816198
    table1.spar1.surge.omega: 0.05332163227895927
    table1.spar1.surge.zeta: 0.018951992911229728
    table1.spar1.surge_pole.oc3_discon.re: 0.0007479000504419762
    table1.spar1.surge_pole.oc3_paper.re: 0.0008704747209943116
    table1.spar1.surge_pole.open_loop.re: -0.0010105511969660344
    table1.spar1.tower.omega: 2.9401472566137317
    table1.spar1.tower.zeta: 0.03204479267393015
    table1.spar2.combi.omega: 0.17875519072966417
    table1.spar2.combi.zeta: 0.09986889293984966
    table1.spar2.rhp_zero.im: 0.18653946142852354
    table1.spar2.rhp_zero.re: 0.00938908744461494
    table1.spar2.surge.omega: 0.05093531224377758
    table1.spar2.surge.zeta: 0.0183493653423928
    table1.spar2.surge_pole.oc3_discon.re: 0.0007085115660352926
    table1.spar2.surge_pole.oc3_paper.re: 0.0008178881466336749
    table1.spar2.surge_pole.open_loop.re: -0.000934630653189928
    table1.spar2.tower.omega: 2.8648044995951634
    table1.spar2.tower.zeta: 0.03301185748925018
    table1.spar3.combi.omega: 0.18935612657080117
    table1.spar3.combi.zeta: 0.09045102075356458
    table1.spar3.rhp_zero.im: 0.19645651741123038
    table1.spar3.rhp_zero.re: 0.008724017583130024
    table1.spar3.surge.omega: 0.04879320293226963
    table1.spar3.surge.zeta: 0.01756199988933706
    table1.spar3.surge_pole.oc3_discon.re: 0.0006656643688250988
    table1.spar3.surge_pole.oc3_paper.re: 0.0007610288996084858
    table1.spar3.surge_pole.open_loop.re: -0.0008569062244969199
    table1.spar3.tower.omega: 2.8070348623197967
    table1.spar3.tower.zeta: 0.033866408972299554
  boundary:
    platform.spar1.discon.Ti=115: 0.01750603303719922
    platform.spar1.discon.Ti=15: 0.01414084322310593
    platform.spar1.discon.Ti=65: 0.017151855773276332
    platform.spar1.paper.Ti=115: 0.010581707919722913
    platform.spar1.paper.Ti=15: 0.008547583187736768
    platform.spar1.paper.Ti=65: 0.010367621681944831
    platform.spar2.discon.Ti=115: 0.020024868295381006
    platform.spar2.discon.Ti=15: 0.016699417035656708
    platform.spar2.discon.Ti=65: 0.019673073250350406
    platform.spar2.paper.Ti=115: 0.0121033275465116
    platform.spar2.paper.Ti=15: 0.010093375457646606
    platform.spar2.paper.Ti=65: 0.011890697402270308
    platform.spar3.discon.Ti=115: 0.02212482189133471
    platform.spar3.discon.Ti=15: 0.0188255088402666
    platform.spar3.discon.Ti=65: 0.021774383608121558
    platform.spar3.paper.Ti=115: 0.013371980276582665
    platform.spar3.paper.Ti=15: 0.011377914544868275
    platform.spar3.paper.Ti=65: 0.013160179532524128
    table1.spar1.discon.Ti=115: 0.015990408392213905
    table1.spar1.discon.Ti=15: 0.012585090920907102
    table1.spar1.discon.Ti=65: 0.01563239567968149
    table1.spar1.paper.Ti=115: 0.009665572519347162
    table1.spar1.paper.Ti=15: 0.007607192186381189
    table1.spar1.paper.Ti=65: 0.009449167853349117
    table1.spar2.discon.Ti=115: 0.01719443199324247
    table1.spar2.discon.Ti=15: 0.013846277146966193
    table1.spar2.discon.Ti=65: 0.016841825950636307
    table1.spar2.paper.Ti=115: 0.010392569837209237
    table1.spar2.paper.Ti=15: 0.008368895350243958
    table1.spar2.paper.Ti=65: 0.010179449519712048
    table1.spar3.discon.Ti=115: 0.0180053466351934
    table1.spar3.discon.Ti=15: 0.014695453732062273
    table1.spar3.discon.Ti=65: 0.017656335071701924
    table1.spar3.paper.Ti=115: 0.010882218235099106
    table1.spar3.paper.Ti=15: 0.008881758176171263
    table1.spar3.paper.Ti=65: 0.01067127979195872
  reference_runs:
    platform.spar1.eog.oc3.overshoot: 0.14494209708864125
    platform.spar1.oc3.J: 2.056123886829675
    platform.spar2.eog.oc3.overshoot: 0.14383131362547474
    platform.spar2.oc3.J: 1.616720289772436
    platform.spar3.eog.oc3.overshoot: 0.142836035299841
    platform.spar3.oc3.J: 1.6021112882535764
    table1.spar1.eog.oc3.overshoot: 0.14523390419418591
    table1.spar1.oc3.J: 1.8050265254558457
    table1.spar2.eog.oc3.overshoot: 0.14590095914558576
    table1.spar2.oc3.J: 2.0973933542898453
    table1.spar3.eog.oc3.overshoot: 0.14647097318733282
    table1.spar3.oc3.J: 1.881355191547249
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
    platform.spar2.boundary-discon.kp: 0.01111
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
    platform.4dof.spar1.own.del: 34930084.08604259
    platform.4dof.spar1.own.del_unnormalized: 168382933.38511762
    platform.4dof.spar1.own.rotor_speed_var: 0.008963267926000528
    platform.4dof.spar2.own.del: 54994224.927011795
    platform.4dof.spar2.own.del_unnormalized: 265103539.10517392
    platform.4dof.spar2.own.rotor_speed_var: 0.010695629614039704
    platform.4dof.spar3.own.del: 59065284.77714322
    platform.4dof.spar3.own.del_unnormalized: 284728370.1780947
    platform.4dof.spar3.own.rotor_speed_var: 0.008001335393369953
    platform.9dof.spar1.own.del: 35130490.75477659
    platform.9dof.spar1.own.del_unnormalized: 169349007.86315918
    platform.9dof.spar1.own.rotor_speed_var: 0.008927285363946276
    platform.9dof.spar1.own.tower_base_moment_ss.del: 1321744.76201928
    platform.9dof.spar1.own.tower_base_moment_ss.del_unnormalized: 6371563.826385151
    platform.9dof.spar2.own.del: 56724208.13682196
    platform.9dof.spar2.own.del_unnormalized: 273443045.1555254
    platform.9dof.spar2.own.rotor_speed_var: 0.011058845615769164
    platform.9dof.spar2.own.tower_base_moment_ss.del: 3154533.9755677623
    platform.9dof.spar2.own.tower_base_moment_ss.del_unnormalized: 15206653.466985563
    platform.9dof.spar3.own.del: 60044620.222604655
    platform.9dof.spar3.own.del_unnormalized: 289449325.74947596
    platform.9dof.spar3.own.rotor_speed_var: 0.008111617153164651
    platform.9dof.spar3.own.tower_base_moment_ss.del: 4710295.733291029
    platform.9dof.spar3.own.tower_base_moment_ss.del_unnormalized: 22706312.722558502
    platform.spar1.all.J: 0.6465230361735224
    platform.spar1.boundary-discon.J: 0.9062064572962407
    platform.spar1.boundary-paper.J: 1.4771645697857998
    platform.spar1.drivetrain.omega: 0.05707633812009953
    platform.spar1.drivetrain.zeta: 2.853816906004977
    platform.spar1.eog.optimal.overshoot: 0.12807123957938726
    platform.spar1.grid.J: 0.6465230361735224
    platform.spar2.all.J: 0.43385902939325843
    platform.spar2.boundary-discon.J: 0.6421799617329583
    platform.spar2.boundary-paper.J: 1.220281994604456
    platform.spar2.drivetrain.omega: 0.20370144907189877
    platform.spar2.drivetrain.zeta: 0.5092536226797468
    platform.spar2.eog.optimal.overshoot: 0.13842049346751684
    platform.spar2.grid.J: 0.43385902939325843
    platform.spar3.all.J: 0.46492916301755377
    platform.spar3.boundary-discon.J: 0.6254816185029486
    platform.spar3.boundary-paper.J: 1.099629102116262
    platform.spar3.drivetrain.omega: 0.06417847509219249
    platform.spar3.drivetrain.zeta: 3.208923754609625
    platform.spar3.eog.optimal.overshoot: 0.12072239483340219
    platform.spar3.grid.J: 0.46492916301755377
    table1.spar1.all.J: 0.7329315574305724
    table1.spar1.boundary-discon.J: 0.968704267959228
    table1.spar1.boundary-paper.J: 1.5626657771082533
    table1.spar1.drivetrain.omega: 0.05453237260356683
    table1.spar1.drivetrain.zeta: 2.726618630178341
    table1.spar1.eog.optimal.overshoot: 0.13025237086139674
    table1.spar1.grid.J: 0.7329315574305724
    table1.spar2.all.J: 0.693818590605714
    table1.spar2.boundary-discon.J: 0.9227186456227119
    table1.spar2.boundary-paper.J: 1.498790575820155
    table1.spar2.drivetrain.omega: 0.056558876330215384
    table1.spar2.drivetrain.zeta: 2.827943816510769
    table1.spar2.eog.optimal.overshoot: 0.12930871095075913
    table1.spar2.grid.J: 0.693818590605714
    table1.spar3.all.J: 0.3840708143760485
    table1.spar3.boundary-discon.J: 0.8060790827834985
    table1.spar3.boundary-paper.J: 1.4014510288663862
    table1.spar3.drivetrain.omega: 0.05787591353721947
    table1.spar3.drivetrain.zeta: 2.8937956768609734
    table1.spar3.eog.optimal.overshoot: 0.12884247621089884
    table1.spar3.grid.J: 0.3840708143760485
