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
}

#: topics the recorder writes by default (everything of the run except its own ready flag)
RECORDED = (CLOCK, WIND, MEASUREMENT, COMMAND, STATE, OUTPUTS, OUTPUT_NAMES, ROTOR_LOADS,
            TOWER_BASE_LOADS, STATUS)
#: recorded topics that are optional (no publisher in every run)
OPTIONAL = (WAVE_ELEVATION, SEA_STATE)
#: latched topics (TRANSIENT_LOCAL): late joiners get the history
LATCHED = (OUTPUT_NAMES, STATUS, RECORDER_READY, SEA_STATE)
#: input topics: RELIABLE, KEEP_ALL, TRANSIENT_LOCAL (published ahead of the clock, late joiners get all)
INPUTS = (WIND, WAVE_ELEVATION)

# --- layouts ---------------------------------------------------------------------------------------
FRAME_WORLD = 'world'          # x downwind, z up, origin at the mean sea level (REP-103)
FRAME_HUB = 'hub'
FRAME_TOWER_BASE = 'tower_base'

#: /fwt/measurement joints. position: [generator azimuth rad, applied blade pitch rad,
#: nacelle fore-aft displacement m]; velocity: [generator speed rad/s, 0, nacelle fore-aft velocity m/s];
#: effort: [applied generator torque N m (HSS), 0, 0]
MEAS_JOINTS = ('generator', 'blade_pitch', 'nacelle_fore_aft')
#: /fwt/command joints: position[blade_pitch] = collective pitch demand (rad), effort[generator] =
#: generator torque demand on the HSS (N m); the other entries are ignored.
CMD_JOINTS = ('blade_pitch', 'generator')
#: /fwt/state joints: the model's generalized coordinates (fwt_sim.model.Model.dof_names), position q and
#: velocity q_dot in state order

#: default accepted command range (plant parameters pitch_min/pitch_max, torque_min/torque_max)
PITCH_RANGE = (-math.pi / 2, math.pi / 2)   # rad
TORQUE_RANGE = (-1.0e6, 1.0e6)              # N m on the HSS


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
    if topic in LATCHED:
        return QoSProfile(depth=10, history=HistoryPolicy.KEEP_LAST, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    if topic in INPUTS:
        return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.TRANSIENT_LOCAL)
    return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def msg_class(type_str: str):
    import importlib
    pkg, kind, name = type_str.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


# --- packing -----------------------------------------------------------------------------------------
class Packer:
    """Reusable message objects for the plant, controller and environment (fewer allocations)."""

    def __init__(self, state_names=()):
        from geometry_msgs.msg import Vector3Stamped, WrenchStamped
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray, String
        self._clock = Clock()
        self._wind = Vector3Stamped()
        self._wind.header.frame_id = FRAME_WORLD
        self._meas = JointState()
        self._meas.name = list(MEAS_JOINTS)
        self._cmd = JointState()
        self._cmd.name = list(CMD_JOINTS)
        self._state = JointState()
        self._state.name = list(state_names)   # the model's generalized coordinates (Model.dof_names)
        self._out = Float64MultiArray()
        self._rotor = WrenchStamped()
        self._rotor.header.frame_id = FRAME_HUB
        self._tower = WrenchStamped()
        self._tower.header.frame_id = FRAME_TOWER_BASE
        self._String = String

    def clock(self, t_ns: int):
        set_stamp(self._clock.clock, t_ns)
        return self._clock

    def wind(self, t_ns: int, v: float):
        set_stamp(self._wind.header.stamp, t_ns)
        self._wind.vector.x = float(v)
        return self._wind

    def measurement(self, t_ns: int, gen_azimuth, pitch, nacelle_x, gen_speed, nacelle_v, gen_torque):
        m = self._meas
        set_stamp(m.header.stamp, t_ns)
        m.position = [float(gen_azimuth), float(pitch), float(nacelle_x)]
        m.velocity = [float(gen_speed), 0.0, float(nacelle_v)]
        m.effort = [float(gen_torque), 0.0, 0.0]
        return m

    def command(self, t_ns: int, pitch: float, gen_torque: float):
        m = self._cmd
        set_stamp(m.header.stamp, t_ns)
        m.position = [float(pitch), 0.0]
        m.velocity = []
        m.effort = [0.0, float(gen_torque)]
        return m

    def state(self, t_ns: int, x):
        m = self._state
        set_stamp(m.header.stamp, t_ns)
        n = len(m.name)
        m.position = [float(v) for v in x[:n]]
        m.velocity = [float(v) for v in x[n:2 * n]]
        return m

    def outputs(self, values):
        self._out.data = [float(v) for v in values]
        return self._out

    def rotor_loads(self, t_ns: int, thrust: float, aero_torque: float):
        m = self._rotor
        set_stamp(m.header.stamp, t_ns)
        m.wrench.force.x = float(thrust)
        m.wrench.torque.x = float(aero_torque)
        return m

    def tower_base_loads(self, t_ns: int, moment: float):
        m = self._tower
        set_stamp(m.header.stamp, t_ns)
        m.wrench.torque.y = float(moment)
        return m

    def string(self, text: str):
        return self._String(data=text)


class ContractError(ValueError):
    """A message that breaks the topic contract (names the topic and field)."""


def unpack_measurement(msg):
    """(t_ns, gen_speed rad/s, pitch rad, nacelle_velocity m/s, gen_torque N m) of a /fwt/measurement."""
    names = list(msg.name)
    if names[:3] == list(MEAS_JOINTS):
        ig, ip, inac = 0, 1, 2
    else:
        try:
            ig, ip, inac = (names.index(j) for j in MEAS_JOINTS)
        except ValueError:
            raise ContractError(f'{MEASUREMENT}: field name must list {", ".join(MEAS_JOINTS)}; '
                                f'got {names}') from None
    try:
        return (get_ns(msg.header.stamp), msg.velocity[ig], msg.position[ip], msg.velocity[inac],
                msg.effort[ig])
    except IndexError:
        raise ContractError(f'{MEASUREMENT}: fields position, velocity and effort need one entry per name '
                            f'({len(names)})') from None


def unpack_command(msg, pitch_range=PITCH_RANGE, torque_range=TORQUE_RANGE):
    """(t_ns, pitch rad, gen_torque N m) of a /fwt/command; ContractError naming topic, field and range."""
    names = list(msg.name)
    if names[:2] == list(CMD_JOINTS):
        ip, ig = 0, 1
    else:
        try:
            ip = names.index('blade_pitch')
            ig = names.index('generator')
        except ValueError:
            raise ContractError(f"{COMMAND}: field name must contain 'blade_pitch' and 'generator'; "
                                f'got {names}') from None
    t = get_ns(msg.header.stamp)
    try:
        pitch = float(msg.position[ip])
    except IndexError:
        raise ContractError(f'{COMMAND}: field position[{ip}] (blade_pitch, rad) is missing: position has '
                            f'{len(msg.position)} entries for {len(names)} names') from None
    try:
        torque = float(msg.effort[ig])
    except IndexError:
        raise ContractError(f'{COMMAND}: field effort[{ig}] (generator torque, N m) is missing: effort has '
                            f'{len(msg.effort)} entries for {len(names)} names') from None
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
    t = get_ns(msg.header.stamp)
    v = float(msg.vector.x)
    if not (math.isfinite(v) and 0.0 <= v <= v_max):
        raise ContractError(f'{WIND} stamped t = {t / NS:.3f} s: field vector.x = {v!r} m/s is not a finite '
                            f'wind speed in the accepted range [0, {v_max:g}] m/s')
    return t, v
