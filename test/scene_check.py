"""Checks of a bag's 3-D view (/tf, /tf_static, /fwt/platform_pose, /fwt/markers) against its /fwt/state.

The reference is the model's own kinematics (fwt_sim Model.kinematics: the code generated from the symbolic
equations of motion, fwt_sim/derive.py), evaluated at each recorded state; the bag's messages come from
fwt_compose/scene.py through the recorder. Frames are composed here from the /tf and /tf_static messages read
back with rosbags, with plain rotation matrices (no code of fwt_compose.scene).

Tolerance TOL = 1e-9 (m for positions, - for unit vectors): both sides are float64 evaluations of the same
rotations in a different order; the differences seen are below 1e-13 m at the 120 m hub height (a few ulps
of 120). 1e-9 m leaves four orders of margin and is 1e-6 of the smallest drawn size.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

TOL = 1e-9


def qmat(x, y, z, w) -> np.ndarray:
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def _tf(t):
    tr, r = t.transform.translation, t.transform.rotation
    assert abs(r.x ** 2 + r.y ** 2 + r.z ** 2 + r.w ** 2 - 1) < TOL
    return np.array([tr.x, tr.y, tr.z]), qmat(r.x, r.y, r.z, r.w)


def read_scene(bag):
    """{topic: [(t_ns, msg)]} of the scene topics and /fwt/state, read with rosbags."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore
    want = ('/tf', '/tf_static', '/fwt/markers', '/fwt/platform_pose', '/fwt/state')
    out = {t: [] for t in want}
    with AnyReader([Path(bag)], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as r:
        conns = [c for c in r.connections if c.topic in want]
        types = {c.topic: c.msgtype for c in conns}
        for c, t, raw in r.messages(connections=conns):
            out[c.topic].append((t, r.deserialize(raw, c.msgtype)))
    assert types == {'/tf': 'tf2_msgs/msg/TFMessage', '/tf_static': 'tf2_msgs/msg/TFMessage',
                     '/fwt/markers': 'visualization_msgs/msg/MarkerArray',
                     '/fwt/platform_pose': 'geometry_msgs/msg/PoseStamped', '/fwt/state': 'sensor_msgs/msg/JointState'}
    return out


def check_scene(bag, scenario) -> int:
    """Assert that every /fwt/state of ``bag`` has a /tf, /fwt/platform_pose and /fwt/markers of its stamp, and
    that they place the frames and parts where the model's kinematics put them (at 50 states spread over the
    run and the last); returns the number of states in the bag."""
    from fwt_compose.scenario import build_model_for, load_scenario
    model = build_model_for(load_scenario(scenario))
    turbine = model.turbine
    L, z_tb = turbine.tower.length, turbine.tower.base_z
    tilt = turbine.rna['shaft_tilt']
    c, s = math.cos(tilt), math.sin(tilt)
    Ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    sc = read_scene(bag)
    assert len(sc['/tf_static']) == 1
    static = {(t.header.frame_id, t.child_frame_id): _tf(t) for t in sc['/tf_static'][0][1].transforms}
    assert set(static) == {('platform', 'tower_base'), ('tower_top', 'nacelle')}
    p, R = static[('platform', 'tower_base')]
    assert np.allclose(p, [0, 0, z_tb], atol=TOL, rtol=0) and np.allclose(R, np.eye(3), atol=TOL, rtol=0)
    p, R = static[('tower_top', 'nacelle')]
    assert np.allclose(p, 0, atol=TOL) and np.allclose(R, Ry, atol=TOL, rtol=0)
    tf = {t: m for t, m in sc['/tf']}
    pose = {t: m for t, m in sc['/fwt/platform_pose']}
    markers = {t: m for t, m in sc['/fwt/markers']}
    names = list(model.dof_names)
    n = len(names)
    states = sc['/fwt/state']
    assert len(states) > 10 and len(tf) == len(pose) == len(markers) == len(states)
    assert [t for t, _ in states] == sorted(tf) == sorted(pose) == sorted(markers)     # one each per state
    stride = max(1, len(states) // 50)        # the kinematics of 50 states spread over the run: enough, and cheap
    for t, st in states[::stride] + states[-1:]:
        assert list(st.name) == names
        q = np.asarray(st.position, dtype=float)
        k = model.kinematics(np.concatenate([q, np.zeros(n)]))
        # reference, from the model: O, platform axes, tower base and top, tower axes, hub
        O = np.array([q[names.index(c)] if c in names else 0.0 for c in ('platform_surge', 'platform_sway',
                                                                           'platform_heave')])
        a1 = np.array([k['a1x'], k['a1y'], k['a1z']])
        a3 = np.array([k['a3x'], k['a3y'], k['a3z']])
        r_top = np.array([k['x_top'], k['y_top'], k['z_top']])
        r_hub = np.array([k['x_hub'], k['y_hub'], k['z_hub']])
        r_tb = O + z_tb * a3
        e_t = (r_top - r_tb) / L
        en = np.array([k['enx'], k['eny'], k['enz']])
        R_top = np.column_stack([en, np.cross(e_t, en), e_t])
        az = q[names.index('rotor_azimuth')]
        # the bag's frames, composed from /tf and /tf_static
        m = tf[t]
        dyn = {(x.header.frame_id, x.child_frame_id): x for x in m.transforms}
        assert set(dyn) == {('world', 'platform'), ('tower_base', 'tower_top'), ('nacelle', 'hub')}
        assert all(x.header.stamp.sec * 10**9 + x.header.stamp.nanosec == t for x in m.transforms)
        P_p, R_p = _tf(dyn[('world', 'platform')])
        P_tb, R_tb = P_p + R_p @ static[('platform', 'tower_base')][0], R_p
        p, R = _tf(dyn[('tower_base', 'tower_top')])
        P_tt, R_tt = P_tb + R_tb @ p, R_tb @ R
        P_n, R_n = P_tt, R_tt @ Ry
        p, R = _tf(dyn[('nacelle', 'hub')])
        P_h, R_h = P_n + R_n @ p, R_n @ R
        for got, want, what in ((P_p, O, 'platform origin'), (R_p[:, 0], a1, 'platform x axis'),
                                (R_p[:, 2], a3, 'platform z axis'), (P_tb, r_tb, 'tower base'),
                                (P_tt, r_top, 'tower top'), (R_tt, R_top, 'tower-top axes'), (P_h, r_hub, 'hub'),
                                (R_h[:, 0], R_top @ Ry[:, 0], 'shaft axis'),
                                (R_h[:, 2], R_top @ Ry @ [0, -math.sin(az), math.cos(az)], 'hub z (azimuth)')):
            assert np.max(np.abs(got - want)) <= TOL, (t, what, got, want)
        # /fwt/platform_pose is the platform frame
        ps = pose[t]
        assert ps.header.frame_id == 'world' and ps.header.stamp.sec * 10**9 + ps.header.stamp.nanosec == t
        pp, po = ps.pose.position, ps.pose.orientation
        assert np.max(np.abs(np.array([pp.x, pp.y, pp.z]) - O)) <= TOL
        assert np.max(np.abs(qmat(po.x, po.y, po.z, po.w) - R_p)) <= TOL
        # markers: in world, stamped t; hull on the axis, tower between base and top, hub at the apex,
        # three blades around the hub, perpendicular to the shaft
        mk = {x.ns: x for x in markers[t].markers}
        assert all(x.header.frame_id == 'world' and x.header.stamp.sec * 10**9 + x.header.stamp.nanosec == t
                   for x in mk.values())
        pos = {ns: np.array([x.pose.position.x, x.pose.position.y, x.pose.position.z]) for ns, x in mk.items()}
        zb, zt = model.platform.sections[0][0], model.platform.sections[0][1]
        assert np.max(np.abs(pos['hull_0'] - (O + 0.5 * (zb + zt) * a3))) <= TOL
        assert np.max(np.abs(pos['tower'] - 0.5 * (r_tb + r_top))) <= TOL
        assert mk['tower'].scale.z == L and mk['tower'].type == 3
        assert np.max(np.abs(pos['hub'] - r_hub)) <= TOL
        blades = [pos[f'blade_{i}'] - r_hub for i in (1, 2, 3)]
        assert np.max(np.abs(sum(blades))) <= TOL * 10                   # 120 deg apart
        shaft = R_top @ Ry[:, 0]
        for b in blades:
            assert abs(b @ shaft) <= TOL * 10
        u = blades[0] / np.linalg.norm(blades[0])
        assert np.max(np.abs(u - R_top @ Ry @ [0, -math.sin(az), math.cos(az)])) <= TOL
    return len(states)

