"""Hydrostatic design space (paper eq. 1-2, Fig. 1, Table 1)."""
import math

import pytest

from fwt_sim.hydrostatics import load_design_space, restoring_c55
from fwt_studies.design_space import design_space

TABLE1 = [(4.0, 138.5, 7.1e6), (5.0, 105.8, 8.5e6), (6.0, 85.7, 9.9e6)]


def test_table1_reproduced_at_c55_1p4e9(turbine):
    """Drafts and masses within 3 % of Table 1 (the issue's tolerance; the hull mass model is ours)."""
    cfg = load_design_space()
    designs = design_space(cfg, turbine, target_c55=1.4e9, radii=[r for r, _, _ in TABLE1])
    for d, (r, draft, mass) in zip(designs, TABLE1):
        assert d.C55 == pytest.approx(1.4e9, rel=1e-9)
        assert d.draft == pytest.approx(draft, rel=0.03)
        # Table 1 gives masses to 2 significant digits: 3 % covers that rounding too.
        assert d.system_mass == pytest.approx(mass, rel=0.03)


def test_c55_by_hand_for_a_point_mass_spar():
    """Eq. 1 for a hull with one mass: C55 = ρgI_wp + ρgV z_CB − g m z_G, written out."""
    from fwt_sim.hydrostatics import MassPart
    rho, g, R, l = 1025.0, 9.81, 5.0, 100.0
    V = math.pi * R**2 * l
    m = rho * V
    z_g = -70.0
    hand = rho * g * math.pi * R**4 / 4 + rho * g * V * (-l / 2) - g * m * z_g
    assert restoring_c55(V, -l / 2, math.pi * R**4 / 4, [MassPart('m', m, z_g, 0.0)], g, rho) == \
        pytest.approx(hand, rel=1e-14)
    # Free-floating: the pure-couple form m g (z_CB - z_G) + ρ g I_wp gives the same number.
    assert hand == pytest.approx(m * g * (-l / 2 - z_g) + rho * g * math.pi * R**4 / 4, rel=1e-12)


def test_design_space_trends(turbine):
    """Fig. 1: draft and pitch inertia fall, system mass rises with the radius."""
    designs = design_space(load_design_space(), turbine)
    drafts = [d.draft for d in designs]
    masses = [d.system_mass for d in designs]
    inertia = [d.I22 + d.I22a for d in designs]
    assert all(a > b for a, b in zip(drafts, drafts[1:]))
    assert all(a < b for a, b in zip(masses, masses[1:]))
    assert all(a > b for a, b in zip(inertia, inertia[1:]))
    for d in designs:  # eq. 2 by hand
        assert d.T55 == pytest.approx(2 * math.pi * math.sqrt((d.I22 + d.I22a) / d.C55), rel=1e-12)


def test_cli_design_space_writes_plot(tmp_path):
    import subprocess
    import sys
    png = tmp_path / 'fig1.png'
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'design-space', '--plot', str(png)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert png.stat().st_size > 10_000
    assert '138.2' in r.stdout  # R = 4 m draft, Table 1: 138.5 m
