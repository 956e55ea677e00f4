"""TurbSim .bts reader/writer, rotor averaging and TurbSimWind (fwt_env.turbsim)."""
import struct

import numpy as np
import pytest

from fwt_env import turbsim as TS
from fwt_env.wind import TurbSimWind, wind_from_config
from fwt_config.schema import ConfigError

NT, NY, NZ, NTWR = 6, 5, 7, 3
DY, DZ, DT, ZBOT, ZHUB, UHUB = 10.0, 8.0, 0.25, 66.0, 90.0, 12.0


def field(nt=NT, ny=NY, nz=NZ, seed=0):
    rng = np.random.default_rng(seed)
    u = 12.0 + rng.normal(0, 1.5, (nt, ny, nz))
    v = rng.normal(0, 1.0, (nt, ny, nz))
    w = 0.3 + rng.normal(0, 0.5, (nt, ny, nz))
    tower = np.stack([11 + rng.normal(0, 1, (nt, NTWR)), rng.normal(0, 1, (nt, NTWR)),
                      rng.normal(0, 1, (nt, NTWR))], axis=-1)
    return u, v, w, tower


def independent_decode(path):
    """Decode following InflowWind's Read_TurbSim_FF loops (DO IT / DO IZ / DO IY / DO IC)."""
    raw = open(path, 'rb').read()
    fid, nz, ny, ntwr, nt = struct.unpack_from('<h4l', raw, 0)
    dz, dy, dt, uhub, zhub, zbot = struct.unpack_from('<6f', raw, 18)
    su, ou, sv, ov, sw, ow = struct.unpack_from('<6f', raw, 42)
    (nchar,) = struct.unpack_from('<l', raw, 66)
    pos = 70 + nchar
    slope, off = (su, sv, sw), (ou, ov, ow)
    grid = np.zeros((3, nt, ny, nz))
    twr = np.zeros((3, nt, ntwr))
    for it in range(nt):
        for iz in range(nz):
            for iy in range(ny):
                for ic in range(3):
                    (i2,) = struct.unpack_from('<h', raw, pos)
                    pos += 2
                    grid[ic, it, iy, iz] = (i2 - off[ic]) / slope[ic]
        for itw in range(ntwr):
            for ic in range(3):
                (i2,) = struct.unpack_from('<h', raw, pos)
                pos += 2
                twr[ic, it, itw] = (i2 - off[ic]) / slope[ic]
    assert pos == len(raw)
    return dict(fid=fid, nz=nz, ny=ny, ntwr=ntwr, nt=nt, dz=dz, dy=dy, dt=dt, uhub=uhub,
                zhub=zhub, zbot=zbot, slope=slope, grid=grid, twr=twr, desc=raw[70:70 + nchar])


@pytest.fixture
def bts(tmp_path):
    u, v, w, tower = field()
    p = str(tmp_path / 'x.bts')
    TS.write_bts(p, u, v, w, DY, DZ, DT, ZBOT, ZHUB, UHUB, periodic=False, tower=tower,
                 description='synthetic test field')
    return p, (u, v, w, tower)


def test_roundtrip_to_int16_quantisation(bts):
    p, (u, v, w, tower) = bts
    d = TS.read_bts(p)
    ref = independent_decode(p)
    assert ref['fid'] == 7 and not d.periodic                   # 7 = not periodic
    assert (ref['nz'], ref['ny'], ref['ntwr'], ref['nt']) == (NZ, NY, NTWR, NT)
    assert d.description == 'synthetic test field' and ref['desc'] == b'synthetic test field'
    # header floats are float32: exact for these binary-representable values
    assert (d.dt, d.uhub, d.zhub) == (DT, UHUB, ZHUB)
    np.testing.assert_array_equal(d.y, (np.arange(NY) - 2) * DY)          # centred on the tower
    np.testing.assert_array_equal(d.z, ZBOT + np.arange(NZ) * DZ)
    np.testing.assert_array_equal(d.z_tower, ZBOT - np.arange(NTWR) * DZ)
    np.testing.assert_array_equal(d.t, np.arange(NT) * DT)
    for k, (orig, got) in enumerate([(u, d.u), (v, d.v), (w, d.w)]):
        # same numbers as a loop-by-loop decode of the InflowWind layout (1e-12: same arithmetic)
        np.testing.assert_allclose(got, ref['grid'][k], rtol=0, atol=1e-12)
        # nearest-integer rounding: error <= 0.5 / slope; float32 slope/offset add < 0.02 of a step
        lsb = 1.0 / ref['slope'][k]
        assert np.abs(got - orig).max() <= 0.52 * lsb
        assert np.abs(d.tower[:, :, k] - tower[:, :, k]).max() <= 0.52 * lsb
        assert np.abs(got - orig).max() > 0.0                     # it is quantised, not copied


def test_periodic_flag(tmp_path):
    u, v, w, _ = field()
    p = str(tmp_path / 'p.bts')
    TS.write_bts(p, u, v, w, DY, DZ, DT, ZBOT, ZHUB, UHUB, periodic=True)
    assert independent_decode(p)['fid'] == 8 and TS.read_bts(p).periodic
    assert TS.read_bts(p).tower.shape == (NT, 0, 3)


def test_rotor_average_known_fields():
    y = (np.arange(41) - 20) * 4.0              # 160 m wide, 4 m grid
    z = 10.0 + np.arange(41) * 4.0              # 10 .. 170 m; hub 90 m at the centre row
    Y, Z = np.meshgrid(y, z, indexing='ij')
    R = 63.0
    # uniform field -> itself (weights sum to 1; 1e-12)
    u = np.full((2, y.size, z.size), 11.0)
    np.testing.assert_allclose(TS.rotor_average(u, y, z, 0.0, 90.0, R), 11.0, atol=1e-12)
    # linear shear/veer: the disc mean of a linear field is its centre value; the weights are
    # mirror-symmetric about the centre, so exact up to rounding (1e-12)
    lin = 12.0 + 0.05 * Y + 0.02 * (Z - 90.0)
    got = TS.rotor_average(np.stack([lin, 2 * lin]), y, z, 0.0, 90.0, R)
    np.testing.assert_allclose(got, [12.0, 24.0], atol=1e-12)
    # quadratic r^2 field: disc mean of r^2 is R^2/2.  Point values stand for their cells, whose
    # own mean of r^2 is larger by (dy^2 + dz^2)/12 = 2.67 m^2 (0.13 %); with that, what is left is
    # the 20x20 sub-cell sampling of the rim cells: measured 2e-5, assert 2e-4
    quad = ((Y - 0.0) ** 2 + (Z - 90.0) ** 2)[None]
    assert TS.rotor_average(quad, y, z, 0.0, 90.0, R)[0] == pytest.approx(
        R**2 / 2 + (4.0**2 + 4.0**2) / 12, rel=2e-4)
    # off-centre disc on the linear field: value at the new centre.  In general the weights'
    # centroid may be off by up to a sub-cell (0.2 m -> 1e-2 m/s here); this case is symmetric
    # about the sub-cell lattice and comes out to 1e-15
    got = TS.rotor_average(lin[None], y, z, 10.0, 96.0, 60.0)[0]
    assert got == pytest.approx(12.0 + 0.05 * 10.0 + 0.02 * 6.0, abs=1e-2)
    with pytest.raises(ValueError, match='outside the grid'):
        TS.rotor_average(u, y, z, 0.0, 90.0, 90.0)


def test_turbsim_wind_time_convention(tmp_path):
    # uniform-in-space field whose u rises linearly in time: rotor average = that ramp
    nt, ny, nz = 40, 9, 9
    t = np.arange(nt) * 0.5
    ramp = 10.0 + 0.1 * t
    u = np.broadcast_to(ramp[:, None, None], (nt, ny, nz)).copy()
    zeros = np.zeros_like(u)
    for periodic in (False, True):
        p = str(tmp_path / f'r{periodic}.bts')
        TS.write_bts(p, u, zeros, zeros, 20.0, 20.0, 0.5, 10.0, 90.0, 12.0, periodic=periodic)
        wind = TurbSimWind(p, radius=63.0)
        lsb = (ramp.max() - ramp.min()) / 65535
        if periodic:
            # no shift; wraps with period nt dt = 20 s
            np.testing.assert_allclose(wind.speed(t), ramp, atol=0.52 * lsb)
            assert wind.speed(20.0 + 3.0) == pytest.approx(wind.speed(3.0), abs=1e-12)
        else:
            # InflowWind: grid starts half its width (80 m) upstream -> file time t + 80/12 s
            shift = 0.5 * (ny - 1) * 20.0 / 12.0
            tq = np.array([0.0, 2.0, 5.0])
            np.testing.assert_allclose(wind.speed(tq), 10.0 + 0.1 * (tq + shift), atol=0.52 * lsb)
            assert wind.speed(1e4) == pytest.approx(ramp[-1], abs=0.52 * lsb)   # held after the end
    w = wind_from_config({'type': 'turbsim', 'file': 'rTrue.bts'}, 'scen.yaml', base_dir=str(tmp_path))
    assert isinstance(w, TurbSimWind) and w.mean == pytest.approx(ramp.mean(), abs=1e-3)


def test_bad_files_raise_config_error_naming_file(tmp_path, bts):
    p, _ = bts
    raw = open(p, 'rb').read()
    cases = {
        'truncated.bts': (raw[:-7], 'truncated'),
        'header.bts': (raw[:30], 'truncated'),
        'id.bts': (struct.pack('<h', -99) + raw[2:], 'file ID -99'),
        'tail.bts': (raw + b'\0\0', 'unexpected bytes'),
        'nz.bts': (raw[:2] + struct.pack('<l', 0) + raw[6:], 'nz = 0'),
    }
    for name, (content, words) in cases.items():
        q = tmp_path / name
        q.write_bytes(content)
        with pytest.raises(ConfigError) as e:
            TS.read_bts(str(q))
        assert str(e.value).startswith(str(q)) and words in str(e.value), str(e.value)
    with pytest.raises(ConfigError, match='file not found'):
        TS.read_bts(str(tmp_path / 'none.bts'))
    # a disc larger than the grid is a user error on the file/radius pair
    with pytest.raises(ConfigError) as e:
        wind_from_config({'type': 'turbsim', 'file': p, 'rotor_radius': 100.0}, 'scen.yaml')
    assert "key 'wind.file'" in str(e.value) and 'outside the grid' in str(e.value)
