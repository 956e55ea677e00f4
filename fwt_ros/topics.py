"""The fwt topic contract in one place: names, types, QoS, packing and unpacking.

docs/interfaces.md is the human-readable form of this module. Names, type strings
and the joint/channel layouts are plain constants (importable without rclpy, so the
offline bag reader fwt_ros/bag.py can use them); the ROS message classes and QoS
profiles are imported lazily by the functions that need them.

Units are SI (REP-103): m, rad, s, m/s, rad/s, N, N m. Stamps are simulation time
(``/clock``), t_k = k * dt for control step k.
"""
from __future__ import annotations

import math

NS = 1_000_000_000

# --- topic names -----------------------------------------------------------------------------------
CLOCK = '/clock'
WIND = '/fwt/wind'                    # input: rotor-effective wind speed, from environment or player
WAVE_ELEVATION = '/fwt/wave_elevation'  # input: free-surface elevation at the platform (if scenario has waves)
SEA_STATE = '/fwt/sea_state'          # input, latched: JSON of the scenario's waves block (if it has one)
MEASUREMENT = '/fwt/measurement'      # plant -> controller, one per control step
COMMAND = '/fwt/command'              # controller -> plant, one per measurement, same stamp
STATE = '/fwt/state'                  # plant: generalized coordinates q and velocities q_dot
OUTPUTS = '/fwt/outputs'              # plant: every output channel (fwt_sim.model.CHANNELS) at t_k
OUTPUT_NAMES = '/fwt/outputs/names'   # plant, latched: 'name[unit]' of each /fwt/outputs entry, comma separated
ROTOR_LOADS = '/fwt/rotor_loads'      # plant: aerodynamic thrust and torque at the hub
TOWER_BASE_LOADS = '/fwt/tower_base_loads'  # plant: fore-aft bending moment at the tower base
STATUS = '/fwt/status'                # plant, latched: JSON {"state": ..., "t": ..., "k": ..., "message": ...}
RECORDER_READY = '/fwt/recorder/ready'  # recorder, latched: published once all recorded topics have publishers
SCENARIO = '/fwt/scenario'            # plant, latched: JSON of the plant's effective scenario (provenance, checks)
PARAMETER_EVENTS = '/parameter_events'  # ROS 2 standard: parameter changes (the recorder keeps the changes)
ROSOUT = '/rosout'                    # ROS 2 standard: the nodes' log (the recorder keeps its graph's lines)
DIAGNOSTICS = '/diagnostics'          # ROS 2 standard: the plant's status as diagnostic_msgs/DiagnosticArray

#: the namespace of a graph's nodes and topics (fwt run --namespace): the names above are those of the default
#: namespace; under namespace NS every /fwt/<x> is /NS/<x> and /clock is /NS/clock (each graph has its own
#: simulated time); the nodes use relative names (ros_name) and are started with -r __ns:=/NS
DEFAULT_NS = 'fwt'
# the 3-D view (fwt_compose/scene.py), made by the recorder from /fwt/state: in the bag, on DDS, in the live view
PLATFORM_POSE = '/fwt/platform_pose'  # pose of the platform frame in world (PoseStamped), one per step
MARKERS = '/fwt/markers'              # hull, tower, nacelle, hub and blades in world (MarkerArray), one per step
TF = '/tf'                            # bag and live view only (the Jazzy wheels have no tf2_msgs typesupport)
TF_STATIC = '/tf_static'              # bag and live view only, once

TYPES = {
    CLOCK: 'rosgraph_msgs/msg/Clock',
    WIND: 'geometry_msgs/msg/Vector3Stamped',
    WAVE_ELEVATION: 'geometry_msgs/msg/PointStamped',
    SEA_STATE: 'std_msgs/msg/String',
    MEASUREMENT: 'sensor_msgs/msg/JointState',
    COMMAND: 'sensor_msgs/msg/JointState',
    STATE: 'sensor_msgs/msg/JointState',
    OUTPUTS: 'std_msgs/msg/Float64MultiArray',
    OUTPUT_NAMES: 'std_msgs/msg/String',
    ROTOR_LOADS: 'geometry_msgs/msg/WrenchStamped',
    TOWER_BASE_LOADS: 'geometry_msgs/msg/WrenchStamped',
    STATUS: 'std_msgs/msg/String',
    RECORDER_READY: 'std_msgs/msg/String',
    SCENARIO: 'std_msgs/msg/String',
    PARAMETER_EVENTS: 'rcl_interfaces/msg/ParameterEvent',
    ROSOUT: 'rcl_interfaces/msg/Log',
    DIAGNOSTICS: 'diagnostic_msgs/msg/DiagnosticArray',
    PLATFORM_POSE: 'geometry_msgs/msg/PoseStamped',
    MARKERS: 'visualization_msgs/msg/MarkerArray',
    TF: 'tf2_msgs/msg/TFMessage',
    TF_STATIC: 'tf2_msgs/msg/TFMessage',
}

#: topics the recorder writes by default (everything of the run except its own ready flag)
RECORDED = (CLOCK, WIND, MEASUREMENT, COMMAND, STATE, OUTPUTS, OUTPUT_NAMES, ROTOR_LOADS,
            TOWER_BASE_LOADS, STATUS, SCENARIO)
#: recorded topics that are optional (no publisher in every run)
OPTIONAL = (WAVE_ELEVATION, SEA_STATE, PARAMETER_EVENTS, ROSOUT, DIAGNOSTICS)
#: ROS 2 standard topics shared by every graph on a domain: the recorder keeps only its own graph's messages
SHARED = (PARAMETER_EVENTS, ROSOUT, DIAGNOSTICS)
#: the 3-D view: written (and the first two published) by the recorder itself, not subscribed
SCENE = (PLATFORM_POSE, MARKERS, TF, TF_STATIC)
#: latched topics (TRANSIENT_LOCAL): late joiners get the history
LATCHED = (OUTPUT_NAMES, STATUS, RECORDER_READY, SEA_STATE, SCENARIO, TF_STATIC)
#: latched topics published once at start-up: their bag time is 0 (deterministic)
STARTUP_LATCHED = (OUTPUT_NAMES, SEA_STATE, SCENARIO)
#: input topics: RELIABLE, KEEP_ALL, TRANSIENT_LOCAL (published ahead of the clock, late joiners get all)
INPUTS = (WIND, WAVE_ELEVATION)

# --- layouts ---------------------------------------------------------------------------------------
FRAME_WORLD = 'world'          # x downwind, z up, origin at the mean sea level (REP-103)
FRAME_HUB = 'hub'
FRAME_TOWER_BASE = 'tower_base'
FRAME_PLATFORM = 'platform'    # all frames: fwt_compose/scene.py (world, platform, tower_base, tower_top, nacelle, hub)

#: /fwt/measurement joints. position: [generator azimuth rad, applied blade pitch rad,
#: nacelle fore-aft displacement m, nacelle fore-aft acceleration m/s^2]; velocity: [generator speed rad/s, 0,
#: nacelle fore-aft velocity m/s, 0]; effort: [applied generator torque N m (HSS), 0, 0, 0].
#: 'nacelle_fore_aft_acceleration' is a sensor channel, not a joint: JointState has no acceleration field.
MEAS_JOINTS = ('generator', 'blade_pitch', 'nacelle_fore_aft', 'nacelle_fore_aft_acceleration')
#: /fwt/command joints: position[blade_pitch] = collective pitch demand (rad), effort[generator] =
#: generator torque demand on the HSS (N m); the other entries are ignored.
CMD_JOINTS = ('blade_pitch', 'generator')
#: /fwt/state joints: the model's generalized coordinates (fwt_sim.model.Model.dof_names), position q and
#: velocity q_dot in state order

#: default accepted command range (plant parameters pitch_min/pitch_max, torque_min/torque_max)
PITCH_RANGE = (-math.pi / 2, math.pi / 2)   # rad
TORQUE_RANGE = (-1.0e6, 1.0e6)              # N m on the HSS


def ros_name(topic: str) -> str:
    """The name a node uses for a contract topic: relative ('measurement') for /fwt/<x>, so that it resolves
    under the node's namespace; the others (/clock, /parameter_events, /rosout, /diagnostics) as they are."""
    prefix = '/' + DEFAULT_NS + '/'
    return topic[len(prefix):] if topic.startswith(prefix) else topic


def resolved(topic: str, namespace: str = DEFAULT_NS) -> str:
    """The wire name of a contract topic in a graph of ``namespace``: /NS/<x>, and /NS/clock for /clock
    (fwt run remaps /clock for a namespace other than the default)."""
    ns = namespace.strip('/')
    if ns == DEFAULT_NS:
        return topic
    if topic == CLOCK:
        return f'/{ns}/clock'
    name = ros_name(topic)
    return topic if name.startswith('/') else f'/{ns}/{name}'


def contract_name(topic: str, namespace: str) -> str:
    """Inverse of :func:`resolved`: the contract name (/fwt/<x>, /clock) of a wire name of ``namespace``."""
    ns = namespace.strip('/')
    if ns == DEFAULT_NS:
        return topic
    if topic == f'/{ns}/clock':
        return CLOCK
    if topic.startswith(f'/{ns}/'):
        return f'/{DEFAULT_NS}/' + topic[len(ns) + 2:]
    return topic


def check_namespace(ns: str, what: str = '--namespace') -> str:
    """A graph namespace (one ROS name token, no slashes) or ConfigError naming ``what``."""
    import re
    from fwt_config.schema import ConfigError
    t = str(ns).strip('/')
    if not re.fullmatch(r'[A-Za-z][A-Za-z0-9_]{0,62}', t) or '__' in t:
        raise ConfigError(f"{what}: '{ns}' is not accepted; expected one ROS name token: a letter, then letters, "
                          f"digits or single underscores (at most 63 characters), e.g. t1")
    return t


def stamp_ns(t: float) -> int:
    """Simulation time (s) to integer nanoseconds."""
    return int(round(t * NS))


def set_stamp(stamp, t_ns: int) -> None:
    """Fill a builtin_interfaces/Time from integer nanoseconds."""
    stamp.sec = t_ns // NS
    stamp.nanosec = t_ns % NS


def get_ns(stamp) -> int:
    return stamp.sec * NS + stamp.nanosec


def header_stamp_ns(raw: bytes) -> int:
    """Stamp (ns) of a little- or big-endian CDR message whose first field is a Header or a Time
    (Clock, every *Stamped type, JointState): bytes 4..12 after the encapsulation header."""
    order = 'little' if raw[1] else 'big'
    sec = int.from_bytes(raw[4:8], order, signed=True)
    nsec = int.from_bytes(raw[8:12], order)
    return sec * NS + nsec


HEADER_FIRST = {'rosgraph_msgs/msg/Clock', 'geometry_msgs/msg/Vector3Stamped', 'geometry_msgs/msg/PointStamped',
                'sensor_msgs/msg/JointState', 'geometry_msgs/msg/WrenchStamped'}


# --- QoS ---------------------------------------------------------------------------------------------
def qos(topic: str):
    """The QoS profile of a topic (publishers and subscribers use the same)."""
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    if topic == PARAMETER_EVENTS:
        from rclpy.qos import qos_profile_parameter_events
        return qos_profile_parameter_events
    if topic == ROSOUT:                 # rcl's /rosout publisher: reliable, KEEP_LAST 1000, transient local
        return QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    if topic == DIAGNOSTICS:            # the diagnostic_updater's default: reliable, KEEP_LAST 10, volatile
        return QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
    if topic in LATCHED:
        return QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    if topic in INPUTS:
        return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def qos_description(topic: str) -> dict:
    """The offered QoS of a topic as plain values (rosbag2 metadata ``offered_qos_profiles``)."""
    if topic == PARAMETER_EVENTS:
        return {'history': 'keep_last', 'depth': 1000, 'reliability': 'reliable', 'durability': 'volatile'}
    if topic == ROSOUT:
        return {'history': 'keep_last', 'depth': 1000, 'reliability': 'reliable', 'durability': 'transient_local'}
    if topic == DIAGNOSTICS:
        return {'history': 'keep_last', 'depth': 10, 'reliability': 'reliable', 'durability': 'volatile'}
    if topic in LATCHED:
        return {'history': 'keep_last', 'depth': 10, 'reliability': 'reliable', 'durability': 'transient_local'}
    if topic in INPUTS:
        return {'history': 'keep_all', 'depth': 0, 'reliability': 'reliable', 'durability': 'transient_local'}
    return {'history': 'keep_all', 'depth': 0, 'reliability': 'reliable', 'durability': 'volatile'}


def qos_text(topic: str) -> str:
    d = qos_description(topic)
    hist = 'KEEP_ALL' if d['history'] == 'keep_all' else f'KEEP_LAST {d["depth"]}'
    return f'{d["reliability"]}, {hist}, {d["durability"].replace("_", " ")}'


def msg_class(type_str: str):
    import importlib
    pkg, kind, name = type_str.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


# --- packing -----------------------------------------------------------------------------------------
class Packer:
    """Serialized (CDR) messages of the plant, controllers and environment, built from templates
    (fwt_ros/cdr.py): about 2 µs per message instead of 10-30 µs through rclpy message objects.
    Every method returns bytes, which rclpy publishes as they are."""

    def __init__(self, state_names=()):
        from . import cdr
        self._cdr = cdr
        self._meas = cdr.joint_state_template(MEAS_JOINTS)
        self._cmd = cdr.joint_state_template(CMD_JOINTS, velocity=False)
        self._state = cdr.joint_state_template(tuple(state_names), effort=False) if state_names else None
        self._n_state = len(state_names)
        self._wind = cdr.stamped_vectors_template(FRAME_WORLD, 3)
        self._point = cdr.stamped_vectors_template(FRAME_WORLD, 3)
        self._out = None
        self._rotor = cdr.stamped_vectors_template(FRAME_HUB, 6)
        self._tower = cdr.stamped_vectors_template(FRAME_TOWER_BASE, 6)

    def clock(self, t_ns: int) -> bytes:
        return self._cdr.clock(t_ns)

    def wind(self, t_ns: int, v: float) -> bytes:
        return self._wind.fill(t_ns, (float(v), 0.0, 0.0))

    def wave_elevation(self, t_ns: int, eta: float) -> bytes:
        return self._point.fill(t_ns, (0.0, 0.0, float(eta)))

    def measurement(self, t_ns: int, gen_azimuth, pitch, nacelle_x, gen_speed, nacelle_v, gen_torque,
                    nacelle_a=0.0) -> bytes:
        return self._meas.fill(t_ns, (float(gen_azimuth), float(pitch), float(nacelle_x), float(nacelle_a),
                                      float(gen_speed), 0.0, float(nacelle_v), 0.0,
                                      float(gen_torque), 0.0, 0.0, 0.0))

    def command(self, t_ns: int, pitch: float, gen_torque: float) -> bytes:
        return self._cmd.fill(t_ns, (float(pitch), 0.0, 0.0, float(gen_torque)))

    def state(self, t_ns: int, x) -> bytes:
        return self._state.fill(t_ns, [float(v) for v in x[:2 * self._n_state]])

    def outputs(self, values) -> bytes:
        if self._out is None or self._out.size != len(values):
            self._out = self._cdr.float64_multiarray_template(len(values))
        return self._out.fill(None, [float(v) for v in values])

    def rotor_loads(self, t_ns: int, thrust: float, aero_torque: float) -> bytes:
        return self._rotor.fill(t_ns, (float(thrust), 0.0, 0.0, float(aero_torque), 0.0, 0.0))

    def tower_base_loads(self, t_ns: int, moment: float) -> bytes:
        return self._tower.fill(t_ns, (0.0, 0.0, 0.0, 0.0, float(moment), 0.0))

    def string(self, text: str) -> bytes:
        return self._cdr.string(text)

    # --- reading (raw subscriptions) ---
    def read_measurement(self, raw):
        """(t_ns, gen_speed rad/s, pitch rad, nacelle_velocity m/s, gen_torque N m, nacelle acceleration
        m/s^2 or None) of /fwt/measurement bytes."""
        r = self._meas.read(raw)
        if r is not None:
            t, v = r
            return t, v[4], v[1], v[6], v[8], v[3]
        return unpack_measurement(_joint_state(raw, MEASUREMENT))

    def read_command(self, raw, pitch_range=None, torque_range=None):
        """(t_ns, pitch rad, gen_torque N m) of /fwt/command bytes (any valid layout), range-checked."""
        r = self._cmd.read(raw)
        if r is not None:
            t, v = r
            if not (math.isfinite(v[1]) and math.isfinite(v[2])):    # the ignored entries
                return unpack_command(_joint_state(raw, COMMAND))       # names the field
            return check_command(t, v[0], v[3], pitch_range or PITCH_RANGE, torque_range or TORQUE_RANGE)
        return unpack_command(_joint_state(raw, COMMAND), pitch_range or PITCH_RANGE,
                              torque_range or TORQUE_RANGE)

    def read_wind(self, raw, v_max: float = 70.0):
        r = self._wind.read(raw)
        if r is None:
            from . import cdr
            try:
                t, _frame, vals = cdr.read_stamped_vectors(raw, 3)
            except cdr.CdrError as exc:
                raise ContractError(f'{WIND}: not a geometry_msgs/msg/Vector3Stamped ({exc})') from None
            r = (t, vals)
        return check_wind(r[0], r[1][0], v_max)


class _JS:
    """A decoded JointState with the attributes unpack_* use."""

    __slots__ = ('t_ns', 'name', 'position', 'velocity', 'effort')


def _joint_state(raw, topic):
    from . import cdr
    try:
        t, _frame, names, pos, vel, eff = cdr.read_joint_state(raw)
    except cdr.CdrError as exc:
        raise ContractError(f'{topic}: not a sensor_msgs/msg/JointState ({exc})') from None
    m = _JS()
    m.t_ns, m.name, m.position, m.velocity, m.effort = t, names, pos, vel, eff
    return m


class ContractError(ValueError):
    """A message that breaks the topic contract (names the topic and field)."""


def _stamp_of(msg) -> int:
    return msg.t_ns if isinstance(msg, _JS) else get_ns(msg.header.stamp)


def unpack_measurement(msg):
    """(t_ns, gen_speed rad/s, pitch rad, nacelle_velocity m/s, gen_torque N m, nacelle acceleration m/s^2
    or None if the message has no such entry) of a /fwt/measurement."""
    names = list(msg.name)
    try:
        ig, ip, inac = (names.index(j) for j in MEAS_JOINTS[:3])
    except ValueError:
        raise ContractError(f'{MEASUREMENT}: field name must list {", ".join(MEAS_JOINTS[:3])}; '
                            f'got {names}') from None
    ia = names.index(MEAS_JOINTS[3]) if MEAS_JOINTS[3] in names else None
    try:
        return (_stamp_of(msg), msg.velocity[ig], msg.position[ip], msg.velocity[inac],
                msg.effort[ig], None if ia is None else msg.position[ia])
    except IndexError:
        raise ContractError(f'{MEASUREMENT}: fields position, velocity and effort need one entry per name '
                            f'({len(names)})') from None


def unpack_command(msg, pitch_range=PITCH_RANGE, torque_range=TORQUE_RANGE):
    """(t_ns, pitch rad, gen_torque N m) of a /fwt/command; ContractError naming topic, stamp, field and range.

    The rule (docs/interfaces.md): ``name`` lists 'blade_pitch' and 'generator' once each (other joints
    are ignored); ``position`` and ``effort`` have one entry per name, ``velocity`` one per name or none;
    every entry is a finite number (the ignored ones too: a NaN anywhere means a broken controller)."""
    names = list(msg.name)
    t = _stamp_of(msg)
    where = f'{COMMAND} stamped t = {t / NS:.3f} s'
    for j in CMD_JOINTS:
        if names.count(j) != 1:
            raise ContractError(f"{where}: field name must list 'blade_pitch' and 'generator' once each; "
                                f'got {names}')
    n = len(names)
    for field in ('position', 'velocity', 'effort'):
        vals = getattr(msg, field)
        if len(vals) != n and not (field == 'velocity' and len(vals) == 0):
            raise ContractError(f'{where}: field {field} has {len(vals)} entries for {n} names {names}; '
                                f'expected one per name' + (' (or none)' if field == 'velocity' else ''))
        for i, v in enumerate(vals):
            if not math.isfinite(v):
                raise ContractError(f'{where}: field {field}[{names[i]}] = {float(v)!r} is not a finite number')
    return check_command(t, float(msg.position[names.index('blade_pitch')]),
                         float(msg.effort[names.index('generator')]), pitch_range, torque_range)


def check_command(t, pitch, torque, pitch_range=PITCH_RANGE, torque_range=TORQUE_RANGE):
    """(t, pitch, torque) if both are finite and in range; ContractError naming the field otherwise."""
    if not (math.isfinite(pitch) and pitch_range[0] <= pitch <= pitch_range[1]):
        raise ContractError(f'{COMMAND} stamped t = {t / NS:.3f} s: field position[blade_pitch] = {pitch!r} rad '
                            f'is not a finite number in the accepted range [{pitch_range[0]:.6g}, '
                            f'{pitch_range[1]:.6g}] rad')
    if not (math.isfinite(torque) and torque_range[0] <= torque <= torque_range[1]):
        raise ContractError(f'{COMMAND} stamped t = {t / NS:.3f} s: field effort[generator] = {torque!r} N m '
                            f'is not a finite number in the accepted range [{torque_range[0]:.6g}, '
                            f'{torque_range[1]:.6g}] N m')
    return t, pitch, torque


def unpack_wind(msg, v_max: float = 70.0):
    return check_wind(get_ns(msg.header.stamp), float(msg.vector.x), v_max)


def check_wind(t, v, v_max: float = 70.0):
    if not (math.isfinite(v) and 0.0 <= v <= v_max):
        raise ContractError(f'{WIND} stamped t = {t / NS:.3f} s: field vector.x = {v!r} m/s is not a finite '
                            f'wind speed in the accepted range [0, {v_max:g}] m/s')
    return t, v
