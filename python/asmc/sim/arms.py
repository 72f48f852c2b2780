"""The arms the simulation builds: one data file each in ``asmc/data/arms``
(``sawyer``, ``panda``, ``ur5e``, ``gen3``) with its URDF, the chain's base
and tip links, its joints, the home posture, the servo gains and where the
plate goes. A scenario picks one with ``robot = "panda"``.

Every arm carries the same wrist sensor and contact tool (``ft_sensor``,
``tool``, ``tool_tip``, as on the Sawyer) on its flange, so the scene, the
sensor model and the controller's tool frame are the same for all. The URDFs
of the Panda, the UR5e and the Gen3 are written by ``urdf/generate.py`` from
the manufacturers' DH tables in these files; each file lists its sources.

Example::

    from asmc.sim import arms

    arm = arms.load("ur5e")
    chain = arm.chain()          # asmc.Chain, 6 joints
    arm.home                     # rad, one per joint
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import asmc

#: The arm files shipped with the package.
ARMS = Path(__file__).resolve().parents[1] / "data" / "arms"
#: The arm a scenario gets when it names none: the paper's.
DEFAULT = "sawyer"

_KEYS = {"title", "urdf", "base", "tip", "joints", "sources", "sim", "kinematics", "limits", "inertia"}
_SIM = {"home", "servo_kp", "plate_offset"}


class ArmError(ValueError):
    """An arm that does not exist or whose data file is inconsistent; the
    message names the file and the key."""


@dataclass(frozen=True)
class Arm:
    """One arm's data (SI units, angles in rad)."""

    name: str
    title: str
    #: The URDF file (shipped beside the arm files).
    urdf: Path
    #: The chain's links: its base (the base frame) and the tool tip.
    base: str
    tip: str
    #: The moving joints, base to tip.
    joints: tuple[str, ...]
    #: Home posture q0, rad: where a run starts and level 3 pulls to.
    home: tuple[float, ...]
    #: Position gains of the integrated-velocity servos, N·m/rad.
    servo_kp: tuple[float, ...]
    #: The plate's centre relative to the tool tip at home (base x, y), m.
    plate_offset: tuple[float, float]
    #: Joint acceleration limits of the velocity command, rad/s², and its
    #: jerk limits, rad/s³ (None: not published; see
    #: :data:`DEFAULT_MAX_ACCELERATION`).
    max_acceleration: tuple[float, ...] | None = None
    max_jerk: tuple[float, ...] | None = None
    #: Where the numbers come from.
    sources: tuple[str, ...] = ()

    @property
    def dof(self) -> int:
        """Number of joints."""
        return len(self.joints)

    def chain(self) -> asmc.Chain:
        """The arm's chain from its base to the tool tip (built once)."""
        return _chain(str(self.urdf), self.base, self.tip)

    def velocity_command(self, ts: float) -> asmc.VelocityCommand:
        """A velocity command for this arm at period `ts` (s): the URDF's
        velocity limits, the arm's acceleration and jerk limits."""
        acceleration = np.array(self.max_acceleration) if self.max_acceleration else DEFAULT_MAX_ACCELERATION
        jerk = np.array(self.max_jerk) if self.max_jerk else None
        return asmc.VelocityCommand(self.chain(), ts, acceleration, max_jerk=jerk)


#: The velocity command's acceleration limit where an arm publishes none
#: (the Sawyer, the UR5e, the Gen3; the Sawyer's MoveIt configuration plans
#: at 2 rad/s², a planning default, not a limit of its joints), rad/s²: above
#: every peak q̈c of the shipped scenarios that do not fault (14 rad/s²,
#: `fault-spike`), so the limiter never acts in them. Not a property of any
#: arm: a driver sets its own arm's.
DEFAULT_MAX_ACCELERATION = 50.0


def _chain(urdf: str, base: str, tip: str) -> asmc.Chain:
    """The chain of a URDF between two links, read once (a chain is
    immutable, so one serves every run)."""
    key = (urdf, base, tip)
    if key not in _CHAINS:
        _CHAINS[key] = asmc.Chain.from_urdf(urdf, base, tip)
    return _CHAINS[key]


_CHAINS: dict[tuple[str, str, str], asmc.Chain] = {}


def names() -> list[str]:
    """The shipped arms, sorted."""
    return sorted(p.stem for p in ARMS.glob("*.toml"))


def load(name: str) -> Arm:
    """The shipped arm `name` (read once, then cached); :class:`ArmError`
    for an unknown one."""
    if name not in _LOADED:
        path = ARMS / f"{name}.toml" if isinstance(name, str) else None
        if path is None or not path.is_file():
            raise ArmError(f"robot: no arm {name!r} (known: {', '.join(names())})")
        _LOADED[name] = _parse(name, path)
    return _LOADED[name]


_LOADED: dict[str, Arm] = {}


def _parse(name: str, path: Path) -> Arm:
    where = f"{path.name}"
    try:
        data = tomllib.loads(path.read_text())
    except tomllib.TOMLDecodeError as e:
        raise ArmError(f"{where}: not valid TOML: {e}") from None
    unknown = sorted(set(data) - _KEYS)
    if unknown:
        raise ArmError(f"{where}: unknown key `{unknown[0]}`")
    sim = data.get("sim", {})
    missing = sorted((_SIM - set(sim)) | {k for k in ("urdf", "base", "tip", "joints") if k not in data})
    if missing:
        raise ArmError(f"{where}: missing key `{missing[0]}`")
    joints = tuple(map(str, data["joints"]))
    arm = Arm(
        name=name,
        title=str(data.get("title", name)),
        urdf=path.parent.parent / str(data["urdf"]),
        base=str(data["base"]),
        tip=str(data["tip"]),
        joints=joints,
        home=_floats(sim, "home", len(joints), where),
        servo_kp=_floats(sim, "servo_kp", len(joints), where),
        plate_offset=_floats(sim, "plate_offset", 2, where),  # type: ignore[arg-type]
        max_acceleration=_optional(data.get("limits", {}), "acceleration", len(joints), where),
        max_jerk=_optional(data.get("limits", {}), "jerk", len(joints), where),
        sources=tuple(map(str, data.get("sources", ()))),
    )
    chain = arm.chain()
    if tuple(chain.joint_names) != joints:
        raise ArmError(f"{where}: joints: {list(joints)} are not the URDF chain's {chain.joint_names}")
    q = np.array(arm.home)
    outside = np.flatnonzero((q < chain.lower_limits) | (q > chain.upper_limits))
    if outside.size:
        i = int(outside[0])
        raise ArmError(
            f"{where}: sim.home[{i}] = {q[i]} rad is outside {joints[i]}'s limits "
            f"[{chain.lower_limits[i]}, {chain.upper_limits[i]}]"
        )
    if min(arm.servo_kp) <= 0:
        raise ArmError(f"{where}: sim.servo_kp: gains must be > 0")
    return arm


def _optional(table: dict, key: str, length: int, where: str) -> tuple[float, ...] | None:
    """`table[key]` as `length` numbers > 0, or None where it is absent."""
    if key not in table:
        return None
    values = _floats(table, key, length, where)
    if min(values) <= 0:
        raise ArmError(f"{where}: limits.{key}: limits must be > 0")
    return values


def _floats(table: dict, key: str, length: int, where: str) -> tuple[float, ...]:
    value = table.get(key)
    if not isinstance(value, list) or len(value) != length or not all(isinstance(v, int | float) for v in value):
        raise ArmError(f"{where}: sim.{key}: expected {length} numbers, got {value!r}")
    return tuple(float(v) for v in value)
