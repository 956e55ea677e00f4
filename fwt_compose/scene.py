"""The 3-D scene of a turbine: frames, their transforms from the state, and drawable parts (no ROS).

Frames (REP-103: x downwind, z up, SI units), the same kinematics as the equations of motion
(fwt_sim/derive.py):

    world       origin at the mean sea level (MSL) on the undisplaced platform axis
    platform    the platform reference point O (the axis point at MSL), rotated R = Rz(yaw) Ry(pitch) Rx(roll)
    tower_base  on the platform axis at z_tb (turbine tower.base_z); platform orientation (static)
    tower_top   the tower's hinge-axis point at L = tower length along e_t, orientation R_t (the minimal
                rotation that turns e_z into e_t = (x_t/L, y_t/L, c))
    nacelle     at the tower top, turned by the shaft tilt τ about y: x is the shaft axis (static)
    hub         the rotor apex, r_top + R R_t (hub_x, 0, hub_z), spun by the rotor azimuth about the shaft
                axis (positive clockwise seen from upwind, as the model)

Transforms are (parent, child, [x, y, z, qx, qy, qz, qw]): the child's origin and orientation in the
parent's frame (m; unit quaternion, ROS order). Functions take a batch of states, the rows of
/fwt/state positions ``q`` (B × n) with the model's coordinate names; coordinates a model lacks are 0.

Marker parts (hull sections, tower, nacelle, hub, three blades) are boxes, cylinders and a sphere fixed
in one of the frames; their sizes come from the platform and turbine (where the physics has them) and
config/ros/scene.yaml (drawing sizes and colours).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fwt_config.schema import Field, config_path, load_validated

COORDINATES = ('platform_surge', 'platform_sway', 'platform_heave', 'platform_roll', 'platform_pitch',
               'platform_yaw', 'tower_top_fore_aft', 'tower_top_side_side', 'rotor_azimuth')
FRAMES = ('world', 'platform', 'tower_base', 'tower_top', 'nacelle', 'hub')
#: transforms that change with the state (/tf), in this order
DYNAMIC = (('world', 'platform'), ('tower_base', 'tower_top'), ('nacelle', 'hub'))
#: transforms fixed by the geometry (/tf_static), in this order
STATIC = (('platform', 'tower_base'), ('tower_top', 'nacelle'))

#: marker shapes (visualization_msgs/Marker type numbers)
CUBE, SPHERE, CYLINDER = 1, 2, 3

_UNIT = Field('float', 0.0, 1.0)
_SIZE = Field('float', 0.01, 100.0, 'm')
VISUAL_SPEC = {
    'hub_radius': _SIZE, 'blade_chord': _SIZE, 'blade_thickness': _SIZE,
    'nacelle': {'length': _SIZE, 'width': _SIZE, 'height': _SIZE},
    'colours': {k: Field('list_float', 0.0, 1.0, length=4) for k in ('hull', 'tower', 'nacelle', 'hub', 'blade')},
}


@dataclass(frozen=True)
class Part:
    """One drawable part: a shape fixed in ``frame`` at ``pose`` (x, y, z, qx, qy, qz, qw), of ``scale``
    (m: box edges; cylinder diameter, diameter, length along its z; sphere diameters) and ``rgba``."""
    name: str
    shape: int
    frame: str
    pose: tuple
    scale: tuple
    rgba: tuple


@dataclass(frozen=True)
class Geometry:
    """What places the frames (m, rad) and the parts of the drawing."""
    tower_base_z: float          # z_tb, m above MSL on the platform axis
    tower_length: float          # L, m
    shaft_tilt: float            # τ, rad
    hub_x: float                 # rotor apex in tower-top axes, m (negative: upwind)
    hub_z: float
    rotor_radius: float          # m
    parts: tuple                 # Part, in marker-id order

    @property
    def static(self) -> np.ndarray:
        """The STATIC transforms, (2, 7)."""
        return np.array([[0.0, 0.0, self.tower_base_z, 0.0, 0.0, 0.0, 1.0],
                         [0.0, 0.0, 0.0, *_qy(self.shaft_tilt)]])


def as_dict(g: Geometry) -> dict:
    """Plain data of a Geometry (JSON: the plant sends it in /fwt/scenario under 'scene')."""
    d = {k: getattr(g, k) for k in ('tower_base_z', 'tower_length', 'shaft_tilt', 'hub_x', 'hub_z', 'rotor_radius')}
    d['parts'] = [{'name': p.name, 'shape': p.shape, 'frame': p.frame, 'pose': list(p.pose), 'scale': list(p.scale),
                   'rgba': list(p.rgba)} for p in g.parts]
    return d


def from_dict(d: dict) -> Geometry:
    """The Geometry of as_dict's data; ValueError naming the key if it is not such data."""
    try:
        parts = tuple(Part(str(p['name']), int(p['shape']), str(p['frame']), tuple(float(x) for x in p['pose']),
                           tuple(float(x) for x in p['scale']), tuple(float(x) for x in p['rgba']))
                      for p in d['parts'])
        g = Geometry(**{k: float(d[k]) for k in ('tower_base_z', 'tower_length', 'shaft_tilt', 'hub_x', 'hub_z',
                                                 'rotor_radius')}, parts=parts)
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f'not a scene geometry ({type(exc).__name__}: {exc})') from None
    bad = [p.frame for p in parts if p.frame not in FRAMES or len(p.pose) != 7 or len(p.scale) != 3
           or len(p.rgba) != 4]
    if bad or not g.tower_length > 0:
        raise ValueError(f'not a scene geometry (part frame or size: {bad[:1]}, tower_length {g.tower_length})')
    return g


def _qy(a: float) -> tuple:
    return (0.0, math.sin(a / 2), 0.0, math.cos(a / 2))


def _qx(a: float) -> tuple:
    return (math.sin(a / 2), 0.0, 0.0, math.cos(a / 2))


def load_visual(path: str | None = None) -> dict:
    """The drawing sizes and colours (config/ros/scene.yaml by default); ConfigError naming file and key."""
    return load_validated(path or config_path('ros', 'scene.yaml'), VISUAL_SPEC)


def geometry(turbine, platform, visual: dict | None = None) -> Geometry:
    """The scene of a turbine on a platform (fwt_sim.turbine.Turbine, fwt_sim.platform.Platform)."""
    v = visual or load_visual()
    rna, tw = turbine.rna, turbine.tower
    L = float(tw.length)
    tilt = float(rna['shaft_tilt'])
    R = float(turbine.rotor['radius'])
    col = {k: tuple(float(c) for c in x) for k, x in v['colours'].items()}
    parts = []
    for i, (zb, zt, db, dt) in enumerate(platform.sections):      # a taper drawn at its mean diameter
        d = 0.5 * (db + dt)
        parts.append(Part(f'hull_{i}', CYLINDER, 'platform', (0.0, 0.0, 0.5 * (zb + zt), 0.0, 0.0, 0.0, 1.0),
                          (d, d, zt - zb), col['hull']))
    d_t = 0.5 * (tw.base_diameter + tw.top_diameter) if hasattr(tw, 'base_diameter') else 5.0
    parts.append(Part('tower', CYLINDER, 'tower_top', (0.0, 0.0, -0.5 * L, 0.0, 0.0, 0.0, 1.0), (d_t, d_t, L),
                      col['tower']))
    # apex in nacelle (shaft) axes: Ry(τ)ᵀ (hub_x, 0, hub_z)
    c, s = math.cos(tilt), math.sin(tilt)
    ax, az = c * rna['hub_x'] - s * rna['hub_z'], s * rna['hub_x'] + c * rna['hub_z']
    n = v['nacelle']
    r_hub = v['hub_radius']
    parts.append(Part('nacelle', CUBE, 'nacelle', (ax + r_hub + 0.5 * n['length'], 0.0, az, 0.0, 0.0, 0.0, 1.0),
                      (n['length'], n['width'], n['height']), col['nacelle']))
    parts.append(Part('hub', SPHERE, 'hub', (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0), (2 * r_hub,) * 3, col['hub']))
    span = R - r_hub
    for k in range(3):              # blade k at azimuth 120° k from the hub's z axis, about its x (the shaft)
        a = 2 * math.pi * k / 3
        parts.append(Part(f'blade_{k + 1}', CUBE, 'hub',
                          (0.0, -math.sin(a) * (r_hub + 0.5 * span), math.cos(a) * (r_hub + 0.5 * span), *_qx(a)),
                          (v['blade_thickness'], v['blade_chord'], span), col['blade']))
    return Geometry(tower_base_z=float(tw.base_z), tower_length=L, shaft_tilt=tilt, hub_x=float(rna['hub_x']),
                    hub_z=float(rna['hub_z']), rotor_radius=R, parts=tuple(parts))


def geometry_for(turbine_name: str, platform_name: str, added_mass: str | None = None,
                 visual_path: str | None = None) -> Geometry:
    """geometry() of a scenario's turbine and platform (shipped names or absolute paths)."""
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    turbine = load_turbine(turbine_name)
    return geometry(turbine, load_platform(platform_name, turbine, added_mass), load_visual(visual_path))


def geometry_for_record(record: dict) -> Geometry:
    """geometry_for() the scenario of a /fwt/scenario record (fwt_ros._node.scenario_record)."""
    d = record['scenario']
    am = (d.get('variant') or {}).get('added_mass')
    return geometry_for(d['turbine'], d['platform'], am if am not in (None, 'platform') else None)


# --- quaternions (x, y, z, w), batched over the leading axis ----------------------------------------
def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a ⊗ b (rotation b, then a), (B, 4) each (or one of them (4,))."""
    a, b = np.broadcast_arrays(np.asarray(a, dtype=float), np.asarray(b, dtype=float))
    return qcat(a[..., 3] * b[..., 0] + a[..., 0] * b[..., 3] + a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
                a[..., 3] * b[..., 1] - a[..., 0] * b[..., 2] + a[..., 1] * b[..., 3] + a[..., 2] * b[..., 0],
                a[..., 3] * b[..., 2] + a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0] + a[..., 2] * b[..., 3],
                a[..., 3] * b[..., 3] - a[..., 0] * b[..., 0] - a[..., 1] * b[..., 1] - a[..., 2] * b[..., 2])


def qcat(x, y, z, w) -> np.ndarray:
    return np.stack([x, y, z, w], axis=-1)


def qmat(q: np.ndarray) -> np.ndarray:
    """Rotation matrices of unit quaternions, (B, 3, 3)."""
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    R = np.empty(q.shape[:-1] + (3, 3))
    xx, yy, zz, xy, xz, yz, xw, yw, zw = x * x, y * y, z * z, x * y, x * z, y * z, x * w, y * w, z * w
    R[..., 0, 0] = 1 - 2 * (yy + zz)
    R[..., 0, 1] = 2 * (xy - zw)
    R[..., 0, 2] = 2 * (xz + yw)
    R[..., 1, 0] = 2 * (xy + zw)
    R[..., 1, 1] = 1 - 2 * (xx + zz)
    R[..., 1, 2] = 2 * (yz - xw)
    R[..., 2, 0] = 2 * (xz - yw)
    R[..., 2, 1] = 2 * (yz + xw)
    R[..., 2, 2] = 1 - 2 * (xx + yy)
    return R


def _right(p) -> np.ndarray:
    """M with q ⊗ p = q @ M for a fixed quaternion p (rows: qx, qy, qz, qw)."""
    px, py, pz, pw = p
    return np.array([[pw, -pz, py, -px], [pz, pw, -px, -py], [-py, px, pw, -pz], [px, py, pz, pw]])


class _Frame:
    """Poses of one frame in world over a batch: position P (B, 3), quaternion Q (B, 4), matrix R (B, 3, 3)."""

    __slots__ = ('P', 'Q', 'R')

    def __init__(self, P, Q, R=None):
        self.P, self.Q = P, Q
        self.R = qmat(Q) if R is None else R

    def child(self, p, q) -> '_Frame':
        """The frame at (p, q) in this one: p (B, 3) or (3,), q (B, 4) or (4,)."""
        p = np.asarray(p, dtype=float)
        P = self.P + (self.R @ p if p.ndim == 1 else (self.R @ p[:, :, None])[:, :, 0])
        q = np.asarray(q, dtype=float)
        Q = self.Q @ _right(q) if q.ndim == 1 else qmul(self.Q, q)
        return _Frame(P, Q)

    def fixed(self, poses) -> np.ndarray:
        """World poses (B, n, 7) of n fixed poses (n, 7) in this frame: one product each for all of them."""
        poses = np.asarray(poses, dtype=float).reshape(-1, 7)
        n = len(poses)
        out = np.empty((self.P.shape[0], n, 7))
        out[:, :, :3] = self.P[:, None, :] + (self.R @ poses[:, :3].T).transpose(0, 2, 1)
        M = np.concatenate([_right(q) for q in poses[:, 3:]], axis=1)          # (4, 4 n)
        out[:, :, 3:] = (self.Q @ M).reshape(-1, n, 4)
        return out

    @property
    def pose(self) -> np.ndarray:
        return np.concatenate([self.P, self.Q], axis=-1)


def coordinates(names, q) -> np.ndarray:
    """(B, 9) of COORDINATES from rows of positions with the given coordinate names (missing ones 0)."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    full = np.zeros((q.shape[0], len(COORDINATES)))
    for j, name in enumerate(names):
        if name in COORDINATES:
            full[:, COORDINATES.index(name)] = q[:, j]
    return full


def dynamic_transforms(g: Geometry, names, q) -> np.ndarray:
    """The DYNAMIC transforms of each state row, (B, 3, 7)."""
    X, Y, Z, ph, th, ps, xt, yt, az = coordinates(names, q).T
    out = np.zeros((len(X), 3, 7))
    out[:, 0, 0], out[:, 0, 1], out[:, 0, 2] = X, Y, Z
    # R = Rz(ψ) Ry(θ) Rx(φ) as a quaternion product, written out
    cr, sr, cp, sp, cy, sy = (np.cos(0.5 * ph), np.sin(0.5 * ph), np.cos(0.5 * th), np.sin(0.5 * th),
                              np.cos(0.5 * ps), np.sin(0.5 * ps))
    out[:, 0, 3] = cy * cp * sr - sy * sp * cr
    out[:, 0, 4] = cy * sp * cr + sy * cp * sr
    out[:, 0, 5] = sy * cp * cr - cy * sp * sr
    out[:, 0, 6] = cy * cp * cr + sy * sp * sr
    L = g.tower_length
    a, b = xt / L, yt / L
    c = np.sqrt(1.0 - a * a - b * b)
    # the minimal rotation e_z -> e_t: axis (-b, a, 0)/sin β, angle β (cos β = c), in half angles
    k = 1.0 / np.sqrt(2.0 * (1.0 + c))
    out[:, 1, 0], out[:, 1, 1], out[:, 1, 2] = xt, yt, L * c
    out[:, 1, 3], out[:, 1, 4], out[:, 1, 6] = -b * k, a * k, np.sqrt(0.5 * (1.0 + c))
    c_t, s_t = math.cos(g.shaft_tilt), math.sin(g.shaft_tilt)
    out[:, 2, 0] = c_t * g.hub_x - s_t * g.hub_z
    out[:, 2, 2] = s_t * g.hub_x + c_t * g.hub_z
    out[:, 2, 3], out[:, 2, 6] = np.sin(0.5 * az), np.cos(0.5 * az)
    return out


def _frames(g: Geometry, dyn: np.ndarray) -> dict:
    st = g.static
    f = {'platform': _Frame(dyn[:, 0, :3], dyn[:, 0, 3:])}
    f['tower_base'] = f['platform'].child(st[0, :3], st[0, 3:])
    f['tower_top'] = f['tower_base'].child(dyn[:, 1, :3], dyn[:, 1, 3:])
    f['nacelle'] = f['tower_top'].child(st[1, :3], st[1, 3:])
    f['hub'] = f['nacelle'].child(dyn[:, 2, :3], dyn[:, 2, 3:])
    return f


def world_poses(g: Geometry, names, q) -> dict:
    """Pose in ``world`` of every frame but world, {frame: (B, 7)}."""
    return {k: fr.pose for k, fr in _frames(g, dynamic_transforms(g, names, q)).items()}


def scene(g: Geometry, names, q) -> tuple:
    """(DYNAMIC transforms (B, 3, 7), world pose of the platform (B, 7), world poses of the parts
    (B, n_parts, 7)) of a batch of states: what /tf, /fwt/platform_pose and /fwt/markers carry."""
    dyn = dynamic_transforms(g, names, q)
    fr = _frames(g, dyn)
    parts = np.empty((dyn.shape[0], len(g.parts), 7))
    for name in dict.fromkeys(p.frame for p in g.parts):
        idx = [i for i, p in enumerate(g.parts) if p.frame == name]
        parts[:, idx] = fr[name].fixed([g.parts[i].pose for i in idx])
    return dyn, dyn[:, 0], parts
