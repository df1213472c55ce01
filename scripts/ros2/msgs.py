"""The ROS 2 messages rhcd speaks (docs/ros2.md), as Cyclone DDS IDL types.

Written from the .msg definitions of ROS 2 Jazzy (builtin_interfaces,
std_msgs, geometry_msgs, nav_msgs, sensor_msgs, diagnostic_msgs, tf2_msgs): each class
carries the DDS type name every ROS 2 DDS layer gives it
(`nav_msgs::msg::dds_::Odometry_` for nav_msgs/Odometry), so a Cyclone
participant built on these talks to any ROS 2 node without a ROS
installation. The field order and types are the wire format (CDR), so they
follow the .msg files exactly: `float64[36]` is a fixed array, `float64[]` an
unbounded sequence, `byte` an octet.

Also here: the yaw <-> quaternion and stamp <-> nanoseconds helpers, and the
QoS profiles of docs/ros2.md (states: sensor data, best effort keep last 1;
commands, goals, diagnostics: reliable keep last 1), all with XCDR1, the
representation ROS 2 uses.

    from msgs import Odometry, SENSOR_DATA, topic_name
"""

import math
from dataclasses import dataclass, field

from cyclonedds.core import Policy, Qos
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import array, byte, float64, int32, sequence, uint32
from cyclonedds.util import duration


def _dds(package, name):
    """The DDS type name of package/msg/name."""
    return f"{package}::msg::dds_::{name}_"


def topic_name(name, namespace="/"):
    """The DDS topic of a ROS 2 topic: "odom" -> "rt/odom", "/diagnostics" ->
    "rt/diagnostics"; a relative name is taken under namespace."""
    if not name.startswith("/"):
        name = namespace.rstrip("/") + "/" + name
    return "rt" + name


# builtin_interfaces, std_msgs


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Header(IdlStruct, typename=_dds("std_msgs", "Header")):
    stamp: Time = field(default_factory=Time)
    frame_id: str = ""


@dataclass
class MultiArrayDimension(IdlStruct, typename=_dds("std_msgs", "MultiArrayDimension")):
    label: str = ""
    size: uint32 = 0
    stride: uint32 = 0


@dataclass
class MultiArrayLayout(IdlStruct, typename=_dds("std_msgs", "MultiArrayLayout")):
    dim: sequence[MultiArrayDimension] = field(default_factory=list)
    data_offset: uint32 = 0


@dataclass
class Float64MultiArray(IdlStruct, typename=_dds("std_msgs", "Float64MultiArray")):
    layout: MultiArrayLayout = field(default_factory=MultiArrayLayout)
    data: sequence[float64] = field(default_factory=list)


# geometry_msgs


@dataclass
class Point(IdlStruct, typename=_dds("geometry_msgs", "Point")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Quaternion(IdlStruct, typename=_dds("geometry_msgs", "Quaternion")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0  # the .msg's default: the identity rotation


@dataclass
class Pose(IdlStruct, typename=_dds("geometry_msgs", "Pose")):
    position: Point = field(default_factory=Point)
    orientation: Quaternion = field(default_factory=Quaternion)


def _zeros36():
    return [0.0] * 36


@dataclass
class PoseWithCovariance(IdlStruct, typename=_dds("geometry_msgs", "PoseWithCovariance")):
    pose: Pose = field(default_factory=Pose)
    covariance: array[float64, 36] = field(default_factory=_zeros36)


@dataclass
class PoseStamped(IdlStruct, typename=_dds("geometry_msgs", "PoseStamped")):
    header: Header = field(default_factory=Header)
    pose: Pose = field(default_factory=Pose)


@dataclass
class Vector3(IdlStruct, typename=_dds("geometry_msgs", "Vector3")):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Twist(IdlStruct, typename=_dds("geometry_msgs", "Twist")):
    linear: Vector3 = field(default_factory=Vector3)
    angular: Vector3 = field(default_factory=Vector3)


@dataclass
class TwistWithCovariance(IdlStruct, typename=_dds("geometry_msgs", "TwistWithCovariance")):
    twist: Twist = field(default_factory=Twist)
    covariance: array[float64, 36] = field(default_factory=_zeros36)


@dataclass
class TwistStamped(IdlStruct, typename=_dds("geometry_msgs", "TwistStamped")):
    header: Header = field(default_factory=Header)
    twist: Twist = field(default_factory=Twist)


@dataclass
class Wrench(IdlStruct, typename=_dds("geometry_msgs", "Wrench")):
    force: Vector3 = field(default_factory=Vector3)
    torque: Vector3 = field(default_factory=Vector3)


@dataclass
class Transform(IdlStruct, typename=_dds("geometry_msgs", "Transform")):
    translation: Vector3 = field(default_factory=Vector3)
    rotation: Quaternion = field(default_factory=Quaternion)


@dataclass
class TransformStamped(IdlStruct, typename=_dds("geometry_msgs", "TransformStamped")):
    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    transform: Transform = field(default_factory=Transform)


# tf2_msgs


@dataclass
class TFMessage(IdlStruct, typename=_dds("tf2_msgs", "TFMessage")):
    transforms: sequence[TransformStamped] = field(default_factory=list)


# nav_msgs, sensor_msgs


@dataclass
class Odometry(IdlStruct, typename=_dds("nav_msgs", "Odometry")):
    header: Header = field(default_factory=Header)
    child_frame_id: str = ""
    pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
    twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)


@dataclass
class JointState(IdlStruct, typename=_dds("sensor_msgs", "JointState")):
    header: Header = field(default_factory=Header)
    name: sequence[str] = field(default_factory=list)
    position: sequence[float64] = field(default_factory=list)
    velocity: sequence[float64] = field(default_factory=list)
    effort: sequence[float64] = field(default_factory=list)


# diagnostic_msgs


@dataclass
class KeyValue(IdlStruct, typename=_dds("diagnostic_msgs", "KeyValue")):
    key: str = ""
    value: str = ""


@dataclass
class DiagnosticStatus(IdlStruct, typename=_dds("diagnostic_msgs", "DiagnosticStatus")):
    OK = 0  # the .msg's byte constants (class attributes, not fields)
    WARN = 1
    ERROR = 2
    STALE = 3
    level: byte = 0
    name: str = ""
    message: str = ""
    hardware_id: str = ""
    values: sequence[KeyValue] = field(default_factory=list)


@dataclass
class DiagnosticArray(IdlStruct, typename=_dds("diagnostic_msgs", "DiagnosticArray")):
    header: Header = field(default_factory=Header)
    status: sequence[DiagnosticStatus] = field(default_factory=list)


# Helpers


def yaw_to_quaternion(yaw):
    """The rotation by yaw about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))


def quaternion_to_yaw(q):
    """The yaw (rotation about z, in (-pi, pi]) of a quaternion of any norm:
    the ZYX Euler angle, which for a planar rotation is its whole angle (both
    terms scale with the norm squared, so no normalisation is needed)."""
    return math.atan2(
        2.0 * (q.w * q.z + q.x * q.y),
        q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z,
    )


def stamp_from_ns(ns):
    """builtin_interfaces/Time of a count of nanoseconds (>= 0)."""
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return Time(sec=sec, nanosec=nanosec)


def ns_from_stamp(stamp):
    """Nanoseconds of a builtin_interfaces/Time."""
    return stamp.sec * 1_000_000_000 + stamp.nanosec


# QoS (docs/ros2.md, "Quality of service"). XCDR1 is what ROS 2's DDS layers
# write and expect; Cyclone's Python binding would pick XCDR2 on its own for
# some types.
_XCDR1 = Policy.DataRepresentation(use_cdrv0_representation=True)

# States: ROS 2's sensor-data profile, as docs/ros2.md fixes it (keep last 1).
SENSOR_DATA = Qos(
    Policy.Reliability.BestEffort,
    Policy.History.KeepLast(1),
    Policy.Durability.Volatile,
    _XCDR1,
)

# Commands, goals, diagnostics.
RELIABLE_LAST = Qos(
    Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
    Policy.History.KeepLast(1),
    Policy.Durability.Volatile,
    _XCDR1,
)

# /tf_static as tf2's StaticTransformBroadcaster publishes it: reliable,
# transient local (a late subscriber is sent what was published before it
# came), keep last 1.
TF_STATIC = Qos(
    Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
    Policy.History.KeepLast(1),
    Policy.Durability.TransientLocal,
    _XCDR1,
)


def transform(parent, child, x, y, yaw, stamp_ns=0):
    """A TransformStamped: child at (x, y) in parent, turned by yaw about z."""
    t = TransformStamped(child_frame_id=child)
    t.header.frame_id = parent
    t.header.stamp = stamp_from_ns(stamp_ns)
    t.transform.translation = Vector3(x=x, y=y, z=0.0)
    t.transform.rotation = yaw_to_quaternion(yaw)
    return t

