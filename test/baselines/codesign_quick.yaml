# Regression baseline of `fwt codesign --quick` (issue 19): test/test_codesign.py runs the quick study and
# compares. A change that moves a number fails CI unless the same commit updates this file with
#     fwt codesign --quick --update-baseline test/baselines/codesign_quick.yaml
# and says why in its message.
written_by:
  fwt_version: 0.1.0
  code_sha256: efeaaced97d0e563aff2842bbe5e49a59c6c8be093ee1aaf8a412fe48b56e027
tolerances:
  counts: 'exact: NSGA-II with a fixed seed and deterministic records'
  paper_spars_rel: 1.0e-06
front_size: 4
designs: 16
feasible: 12
paper_spars:
  spar1:
    rotor_speed_var: 0.00905359402189931
    tower_base_del: 114587589.25368616
    hull_mass: 6536778.191447135
  spar2:
    rotor_speed_var: 0.008791248938029314
    tower_base_del: 162914389.52756524
    hull_mass: 7918215.021046908
  spar3:
    rotor_speed_var: 0.0074706655704818645
    tower_base_del: 185029683.9154129
    hull_mass: 9335717.334309889
