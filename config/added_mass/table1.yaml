# The added mass published in Table 1 of Sandner et al. (OMAE 2014), "Parameters of the simplified FWT
# model": A11,inf = 7.1e6 kg, A55,inf = 2.1e10 kg m^2, A15,inf = A51,inf = 0. The paper gives one set for all
# three spars (A11 = 7.1e6 kg is rho*V of spar 1) and states it about no point; eq. 3 refers the Morison
# moment to the platform CM, so fwt reads it about each platform's CM (docs/model.md section 1).
# Select it for every platform of a run at once with `variant: {added_mass: table1}` in a scenario or
# study file (or --added-mass table1 on the command line); a platform file cannot pick it alone.
name: table1
description: "Sandner et al. 2014, Table 1: A11 = 7.1e6 kg, A55 = 2.1e10 kg m^2, A15 = 0 about the platform CM"
A11: 7.1e+6                 # kg
A15: 0.0                    # kg m
A55: 2.1e+10                # kg m^2
about: platform_cm
