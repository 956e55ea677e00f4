"""TurbSim full-field binary (.bts) files: reader, writer and rotor averaging.

Layout (little-endian, as written by TurbSim's WrBinTURBSIM and read by OpenFAST
InflowWind's IfW_TurbSim_Init / Read_TurbSim_FF):

    int16    file ID: 7 = not periodic, 8 = periodic
    int32    nz, ny, ntwr, nt           grid points vertically, laterally, tower points, time steps
    float32  dz, dy, dt                 m, m, s
    float32  uhub, zhub, zbottom        mean hub wind speed m/s, hub height m, height of the grid bottom m
    float32  slope_u, offset_u, slope_v, offset_v, slope_w, offset_w
    int32    nchar, then nchar bytes of ASCII description
    per time step:
        int16 grid data, component fastest, then y, then z:  [(u,v,w) for iy for iz]
        int16 tower data, [(u,v,w) for each tower point], tower point i at z = zbottom - i dz
    velocity = (int16 - offset) / slope

Grid coordinates: y = -(ny-1) dy / 2 + iy dy (centred on the tower axis), z = zbottom + iz dz.
Units: m, s, m/s.
"""
from __future__ import annotations

import struct
from typing import NamedTuple

import numpy as np

from fwt_config.schema import ConfigError

_HEADER = struct.Struct('<h4i6f6fi')   # up to and including nchar
_INT16_MIN, _INT16_MAX = -32768.0, 32767.0


class BtsData(NamedTuple):
    """Contents of a .bts file.  Velocity arrays are float64, shape (nt, ny, nz) for the grid."""

    t: np.ndarray            # s, file time of each step, n dt
    y: np.ndarray            # m, lateral grid coordinates
    z: np.ndarray            # m, heights of the grid rows
    u: np.ndarray            # m/s, longitudinal
    v: np.ndarray            # m/s, lateral
    w: np.ndarray            # m/s, vertical
    tower: np.ndarray        # m/s, shape (nt, ntwr, 3): (u, v, w) at the tower points
    z_tower: np.ndarray      # m, heights of the tower points
    dt: float                # s
    uhub: float              # m/s, mean hub wind speed from the header
    zhub: float              # m, hub height from the header
    periodic: bool           # file ID 8
    description: str


def _fail(path: str, msg: str):
    raise ConfigError(f'{path}: {msg}')


def read_bts(path: str) -> BtsData:
    """Read a TurbSim .bts file.  A missing, truncated or malformed file raises ConfigError naming it."""
    from fwt_config.schema import MAX_BTS_BYTES, read_input
    raw = read_input(path, 'a TurbSim .bts file', MAX_BTS_BYTES, binary=True)
    if len(raw) < _HEADER.size:
        _fail(path, f'truncated: {len(raw)} bytes, shorter than the {_HEADER.size}-byte .bts header')
    fid, nz, ny, ntwr, nt, dz, dy, dt, uhub, zhub, zbot, su, ou, sv, ov, sw, ow, nchar = \
        _HEADER.unpack_from(raw)
    if fid not in (7, 8):
        _fail(path, f'file ID {fid} is not a TurbSim full-field file (expected 7 = not periodic '
                    f'or 8 = periodic; Bladed .wnd files use other IDs)')
    for name, val, lo in (('nz', nz, 1), ('ny', ny, 1), ('ntwr', ntwr, 0), ('nt', nt, 1)):
        if val < lo:
            _fail(path, f'header field {name} = {val} is invalid (expected >= {lo})')
    scales = (su, sv, sw)
    for name, val in zip(('dz', 'dy', 'dt', 'slope_u', 'slope_v', 'slope_w'),
                         (dz, dy, dt) + scales):
        if not np.isfinite(val) or val <= 0.0:
            _fail(path, f'header field {name} = {val!r} is invalid (expected a positive number)')
    if not all(np.isfinite(x) for x in (uhub, zhub, zbot, ou, ov, ow)):
        _fail(path, 'header contains a non-finite number')
    if not uhub > 0.0:          # too high a field is refused with its rotor-averaged speeds (fwt_env.wind)
        _fail(path, f'header field u_hub = {uhub:g} m/s is invalid (expected a positive mean hub-height speed)')
    if not 0.0 < zhub <= 1000.0:
        _fail(path, f'header field z_hub = {zhub:g} m is invalid (expected a hub height in (0, 1000] m)')
    if not 0 <= nchar <= 65536:
        _fail(path, f'description length {nchar} is invalid')
    data_start = _HEADER.size + nchar
    n_values = nt * 3 * (ny * nz + ntwr)
    expected = data_start + 2 * n_values
    if len(raw) < expected:
        _fail(path, f'truncated: {len(raw)} bytes, the header announces {expected} '
                    f'({nt} steps of a {ny} x {nz} grid and {ntwr} tower points)')
    if len(raw) > expected:
        _fail(path, f'{len(raw) - expected} unexpected bytes after the last time step; '
                    f'not a valid .bts file')
    description = raw[_HEADER.size:data_start].decode('ascii', errors='replace')
    ints = np.frombuffer(raw, dtype='<i2', count=n_values, offset=data_start)
    ints = ints.reshape(nt, 3 * (ny * nz + ntwr))
    grid = ints[:, :3 * ny * nz].reshape(nt, nz, ny, 3)       # z slowest, component fastest
    twr = ints[:, 3 * ny * nz:].reshape(nt, ntwr, 3)
    # header values are float32; convert them before the arithmetic to keep float32 rounding
    slope = np.array(scales, dtype=np.float32).astype(float)
    offset = np.array((ou, ov, ow), dtype=np.float32).astype(float)
    vel = (grid.astype(float) - offset) / slope               # (nt, nz, ny, 3)
    vel = vel.transpose(0, 2, 1, 3)                           # (nt, ny, nz, 3)
    tower = (twr.astype(float) - offset) / slope
    y = (np.arange(ny) - 0.5 * (ny - 1)) * float(dy)
    z = float(zbot) + np.arange(nz) * float(dz)
    z_tower = float(zbot) - np.arange(ntwr) * float(dz)
    return BtsData(t=np.arange(nt) * float(dt), y=y, z=z,
                   u=np.ascontiguousarray(vel[..., 0]), v=np.ascontiguousarray(vel[..., 1]),
                   w=np.ascontiguousarray(vel[..., 2]), tower=tower, z_tower=z_tower,
                   dt=float(dt), uhub=float(uhub), zhub=float(zhub), periodic=fid == 8,
                   description=description)


def write_bts(path: str, u, v, w, dy: float, dz: float, dt: float, z_bottom: float,
              zhub: float, uhub: float, periodic: bool = False, tower=None,
              description: str = 'Generated by fwt_env.turbsim.write_bts') -> None:
    """Write a .bts file like TurbSim does.

    u, v, w: velocities in m/s, shape (nt, ny, nz).  tower: optional (nt, ntwr, 3).
    Per component, the int16 range [-32768, 32767] is mapped linearly on the min..max of
    grid and tower values (slope = 65535 / range, offset = -32768 - slope * min) and values
    are rounded to the nearest integer, so the quantisation error is at most 0.5 / slope.
    """
    comps = [np.asarray(a, dtype=float) for a in (u, v, w)]
    nt, ny, nz = comps[0].shape
    if any(c.shape != (nt, ny, nz) for c in comps):
        raise ValueError('u, v, w must have the same shape (nt, ny, nz)')
    twr = np.zeros((nt, 0, 3)) if tower is None else np.asarray(tower, dtype=float)
    if twr.ndim != 3 or twr.shape[0] != nt or twr.shape[2] != 3:
        raise ValueError('tower must have shape (nt, ntwr, 3)')
    ntwr = twr.shape[1]
    slopes, offsets, grid_ints, twr_ints = [], [], [], []
    for k, c in enumerate(comps):
        vals = np.concatenate([c.ravel(), twr[:, :, k].ravel()])
        vmin, vmax = vals.min(), vals.max()
        slope = np.float32(1.0 if vmax == vmin else (_INT16_MAX - _INT16_MIN) / (vmax - vmin))
        offset = np.float32(_INT16_MIN - float(slope) * vmin)
        slopes.append(slope)
        offsets.append(offset)
        def q(a):
            return np.clip(np.rint(a * float(slope) + float(offset)),
                           _INT16_MIN, _INT16_MAX).astype('<i2')
        grid_ints.append(q(c))
        twr_ints.append(q(twr[:, :, k]))
    grid = np.stack(grid_ints, axis=-1).transpose(0, 2, 1, 3)   # (nt, nz, ny, 3)
    tw = np.stack(twr_ints, axis=-1)                             # (nt, ntwr, 3)
    body = np.concatenate([grid.reshape(nt, -1), tw.reshape(nt, -1)], axis=1)
    desc = description.encode('ascii', errors='replace')
    header = _HEADER.pack(8 if periodic else 7, nz, ny, ntwr, nt, dz, dy, dt, uhub, zhub, z_bottom,
                          slopes[0], offsets[0], slopes[1], offsets[1], slopes[2], offsets[2],
                          len(desc))
    with open(path, 'wb') as fh:
        fh.write(header)
        fh.write(desc)
        fh.write(np.ascontiguousarray(body, dtype='<i2').tobytes())


def disc_weights(y, z, hub_y: float, hub_z: float, radius: float, n_sub: int = 20) -> np.ndarray:
    """Weights (ny, nz), summing to 1, of the grid points for the rotor-disc average.

    Each point stands for its cell (dy x dz, centred on the point); its weight is the
    area of the cell inside the disc, estimated on n_sub x n_sub sub-cell points.  So
    interior points weigh equally and rim points by their covered fraction.
    Raises ValueError if the disc reaches outside the cells of the grid.
    """
    y = np.asarray(y, dtype=float)
    z = np.asarray(z, dtype=float)
    dy = y[1] - y[0] if y.size > 1 else 2.0 * radius
    dz = z[1] - z[0] if z.size > 1 else 2.0 * radius
    tol = 1e-9 * max(dy, dz)
    if (hub_y - radius < y[0] - 0.5 * dy - tol or hub_y + radius > y[-1] + 0.5 * dy + tol
            or hub_z - radius < z[0] - 0.5 * dz - tol or hub_z + radius > z[-1] + 0.5 * dz + tol):
        raise ValueError(f'rotor disc (centre y={hub_y:g}, z={hub_z:g} m, radius {radius:g} m) '
                         f'reaches outside the grid y {y[0] - 0.5 * dy:g}..{y[-1] + 0.5 * dy:g} m, '
                         f'z {z[0] - 0.5 * dz:g}..{z[-1] + 0.5 * dz:g} m')
    sub = (np.arange(n_sub) + 0.5) / n_sub - 0.5
    ys = (y[:, None] + sub[None, :] * dy)[:, None, :, None]   # (ny, 1, n_sub, 1)
    zs = (z[:, None] + sub[None, :] * dz)[None, :, None, :]   # (1, nz, 1, n_sub)
    inside = (ys - hub_y) ** 2 + (zs - hub_z) ** 2 <= radius**2
    w = inside.sum(axis=(2, 3)).astype(float)
    if w.sum() == 0:
        raise ValueError('no grid cell lies inside the rotor disc')
    return w / w.sum()


def rotor_average(u, y, z, hub_y: float, hub_z: float, radius: float) -> np.ndarray:
    """Rotor-effective longitudinal wind speed (m/s), shape (nt,): area-weighted mean of u
    (nt, ny, nz) over the disc of `radius` (m) centred at (hub_y, hub_z) (m); see disc_weights."""
    w = disc_weights(y, z, hub_y, hub_z, radius)
    return np.einsum('tyz,yz->t', np.asarray(u, dtype=float), w)

