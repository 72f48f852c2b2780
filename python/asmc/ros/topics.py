"""The topics a ros2_control system and asmc's node exchange, in one list,
and the conversions between their messages and arrays.

A ros2_control system publishes the joint states (``joint_state_broadcaster``)
and a wrist sensor's wrench (``force_torque_sensor_broadcaster``, in the
sensor's frame), and takes joint velocities from a
``forward_command_controller`` (its ``commands`` topic, one value per joint
in the controller's joint order). The node publishes its diagnostics on
topics of its own, under ``asmc/``. Every name here is the default: each
can be remapped (``--ros-args -r joint_states:=/my/joint_states``).

Message types are imported on first use, so this module imports without ROS 2.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Topic:
    #: The default name (relative: under the node's namespace, remappable).
    name: str
    #: ``package/Message``.
    type: str
    #: What it carries.
    doc: str


#: What the robot publishes and the node subscribes to.
JOINT_STATES = Topic("joint_states", "sensor_msgs/JointState", "joint positions and velocities, by name")
WRENCH = Topic(
    "force_torque_sensor_broadcaster/wrench",
    "geometry_msgs/WrenchStamped",
    "the wrist sensor's raw reading, in its own frame",
)
#: What the node publishes and the robot takes.
COMMANDS = Topic(
    "forward_velocity_controller/commands",
    "std_msgs/Float64MultiArray",
    "joint velocity commands, rad/s, in the controller's joint order",
)
#: The node's diagnostics, one topic per field of `asmc.Diagnostics`
#: (rows in the order of `asmc.sim.metrics.ROWS`: Fz, Fα, Fβ, Fx, Fy).
DIAGNOSTICS = (
    Topic("asmc/phase", "std_msgs/String", "the controller's phase: approach or contact"),
    Topic("asmc/sigma", "std_msgs/Float64MultiArray", "σ of each constraint row, N or N·m"),
    Topic("asmc/phi", "std_msgs/Float64MultiArray", "the chattering band φ of each row"),
    Topic("asmc/weights", "std_msgs/Float64MultiArray", "the rows' weights"),
    Topic("asmc/gains", "std_msgs/Float64MultiArray", "the rows' effective switching gains"),
    Topic("asmc/active", "std_msgs/Float64MultiArray", "1 where a row is active, else 0"),
    Topic("asmc/wrench", "geometry_msgs/WrenchStamped", "the wrench the controller read (tool frame)"),
    Topic("asmc/reference", "std_msgs/Float64MultiArray", "the reference pose [x y z roll pitch yaw], m and rad"),
    Topic("asmc/status", "std_msgs/String", "the driver's status, and why it stopped"),
)
#: The diagnostics topics by name.
DIAGNOSTIC = {t.name.removeprefix("asmc/"): t for t in DIAGNOSTICS}


def message_type(topic: Topic):
    """The message class of `topic` (imports ROS 2)."""
    import importlib

    package, name = topic.type.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def stamp_seconds(stamp) -> float:
    """A ``builtin_interfaces/Time`` in seconds."""
    return stamp.sec + 1e-9 * stamp.nanosec


def wrench_array(msg) -> np.ndarray:
    """A ``WrenchStamped`` as (6,) ``[Fx Fy Fz Tx Ty Tz]``."""
    f, t = msg.wrench.force, msg.wrench.torque
    return np.array([f.x, f.y, f.z, t.x, t.y, t.z])


def fill_wrench(msg, w: np.ndarray) -> None:
    f, t = msg.wrench.force, msg.wrench.torque
    f.x, f.y, f.z, t.x, t.y, t.z = (float(v) for v in w)


class JointOrder:
    """Maps a ``JointState`` (any joint order, extra joints allowed) to the
    chain's order; a missing joint or a length mismatch is a ValueError
    naming it."""

    def __init__(self, names: list[str]):
        self.names = list(names)
        self._cached: tuple[tuple[str, ...], np.ndarray] | None = None

    def __call__(self, msg) -> tuple[np.ndarray, np.ndarray]:
        names = tuple(msg.name)
        if self._cached is None or self._cached[0] != names:
            index = {n: i for i, n in enumerate(names)}
            missing = [n for n in self.names if n not in index]
            if missing:
                raise ValueError(f"joint_states: no joint {missing[0]!r} (it has {', '.join(names) or 'none'})")
            self._cached = (names, np.array([index[n] for n in self.names]))
        order = self._cached[1]
        if len(msg.position) != len(names) or len(msg.velocity) != len(names):
            raise ValueError(
                f"joint_states: {len(names)} names, {len(msg.position)} positions, {len(msg.velocity)} velocities"
            )
        return np.asarray(msg.position, dtype=float)[order], np.asarray(msg.velocity, dtype=float)[order]
