"""fwt_sim/potential_flow.py: the infinite-frequency added mass of a body of revolution by Capytaine's panel method,
against closed forms (a floating hemisphere at omega = inf), the mesh of OC3-Hywind's hull against its volume, and
the geometries it refuses with one line naming the section. The OC3-Hywind values against WAMIT's and the periods
they give: test/test_import_openfast.py."""
import math

import numpy as np
import pytest

from fwt_config.schema import ConfigError
from fwt_sim.potential_flow import _mesh, added_mass, profile_points

RHO = 1025.0
OC3 = [(-120.0, -12.0, 9.4, 9.4), (-12.0, -4.0, 9.4, 6.5), (-4.0, 10.0, 6.5, 6.5)]


def _hemisphere(a, n):
    """A hemisphere of radius a below MSL as n conical sections (vertices on the sphere, equal angles)."""
    t = np.linspace(-math.pi / 2, 0.0, n + 1)
    z, d = a * np.sin(t), 2 * a * np.cos(t)
    return [(z[i], z[i + 1], d[i], d[i + 1]) for i in range(n)]


def test_floating_hemisphere_heave_at_infinite_frequency_is_half_the_sphere_value():
    """At omega = inf the free surface is phi = 0 on z = 0. A sphere translating along z in unbounded fluid has the
    potential -U a^3 cos(theta) / (2 r^2), odd in z, so it is zero on z = 0: the floating hemisphere's heave flow
    is the sphere's lower half and A33 = half of the sphere's (1/2) rho (4/3) pi a^3 = (1/3) pi rho a^3 exactly.
    Rotations about the centre (at MSL) move no water: A15 = A55 = 0. The facets lie inside the sphere: 32 panels
    around leave the cross-sections 0.64 % short of the circle's area, which is about 1 % of a^3; the panel method
    is within 1.5 % at 32 panels around and its error falls at least 3-fold from 16 to 32 (second order: 4-fold;
    measured -3.6 %, -0.87 %). A15 within 1 % of rho V a, A55 within 0.1 % of rho V a^2 (measured 0.1 %, 5e-6)."""
    a = 5.0
    exact = math.pi * RHO * a**3 / 3
    coarse = added_mass(_hemisphere(a, 16), RHO, math.inf, 16)
    fine = added_mass(_hemisphere(a, 16), RHO, math.inf, 32)
    assert fine.A33 == pytest.approx(exact, rel=0.015)
    assert abs(fine.A33 / exact - 1) < abs(coarse.A33 / exact - 1) / 3
    v = RHO * 2 / 3 * math.pi * a**3
    assert abs(fine.A15) < 0.01 * v * a and abs(fine.A55) < 1e-3 * v * a**2
    assert fine.panels == 16 * 32 and fine.version == '3.0.0'


def test_oc3_mesh_encloses_the_hull_volume_with_outward_normals():
    """The profile of OC3-Hywind's hull below MSL (keel disc, column, taper, column to the waterline), turned 16
    times: its volume (Capytaine's, from the outward normals: negative if they pointed in) is the displaced
    volume 8,029 m^3 (HydroDyn PtfmVol0: 8029.21) times the inscribed 16-gon's area ratio (16 / 2 pi) sin(2 pi / 16)
    = 0.97450, to 1e-9 (a polyhedron of flat faces: exact, the taper's frustum included)."""
    pts = profile_points(OC3, 16)
    assert pts[0].tolist() == [0.0, 0.0, -120.0] and pts[-1].tolist() == [3.25, 0.0, 0.0]
    assert np.all(np.diff(pts[:, 2]) >= 0)
    mesh = _mesh(pts, 16)
    v_hull = math.pi / 4 * (9.4**2 * 108 + 6.5**2 * 4) + math.pi / 12 * 8 * (9.4**2 + 9.4 * 6.5 + 6.5**2)
    assert v_hull == pytest.approx(8029.21, rel=1e-5)
    assert mesh.volume == pytest.approx(v_hull * 16 / (2 * math.pi) * math.sin(2 * math.pi / 16), rel=1e-9)
    assert mesh.nb_faces == 16 * (len(pts) - 1) == 1120


def test_profile_of_a_step_and_of_a_submerged_top():
    """A step between sections becomes a horizontal ring, a hull whose top is below MSL gets its top disc, and
    pieces are at most 2 pi r_max / n_theta long."""
    pts = profile_points([(-20.0, -10.0, 10.0, 10.0), (-10.0, -2.0, 4.0, 4.0)], 8)
    r, z = pts[:, 0], pts[:, 2]
    assert (r[0], z[0], r[-1], z[-1]) == (0.0, -20.0, 0.0, -2.0)
    ring = (z == -10.0)
    assert set(np.round(r[ring], 9)) >= {5.0, 2.0}
    h = 2 * math.pi * 5.0 / 8
    assert np.all(np.hypot(np.diff(r), np.diff(z)) <= h + 1e-9)


@pytest.mark.parametrize('sections, depth, message', [
    ([(-10.0, -5.0, 2.0, 2.0), (-4.0, 0.0, 2.0, 2.0)], math.inf,
     'm2: starts at z = -4 m, the section below ends at -5'),
    ([(-10.0, -12.0, 2.0, 2.0)], math.inf, 'm1: [-10, -12, 2, 2] cannot be meshed'),
    ([(-10.0, 0.0, 0.0, 0.0)], math.inf, 'm1: [-10, 0, 0, 0] cannot be meshed'),
    ([(1.0, 5.0, 2.0, 2.0)], math.inf, 'the hull has no part below MSL'),
    ([(-50.0, 5.0, 2.0, 2.0)], 40.0, 'm1: keel at z = -50 m is not above the sea bed (water depth 40 m)'),
])
def test_bad_geometry_one_line_error_naming_the_section(sections, depth, message):
    with pytest.raises(ConfigError) as exc:
        added_mass(sections, RHO, depth, source='deck.dat', names=['m1', 'm2'])
    assert str(exc.value).startswith('deck.dat: ') and message in str(exc.value) and '\n' not in str(exc.value)
