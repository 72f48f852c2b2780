"""The scene: the Sawyer from ``urdf/sawyer.urdf``, integrated-velocity joint
servos, gravity compensation, a wrist force/torque sensor on the tool body,
and a plate on springs (normal slide and two tilt hinges) under a mocap base.

The sensor reading is what the flange exerts on the tool (MuJoCo's ``force``
and ``torque`` sensors on a site of the separate tool body), which includes
the tool's weight. :class:`ForceTorqueSensor` turns it into the library's
convention — the wrench of the environment on the tool, in tool axes, about
the tool tip — compensates the known tool mass, and low-passes it at the
physics rate.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np

#: The project's ``urdf/sawyer.urdf``, shipped in the package (``asmc/data``
#: links to it in the repository).
DEFAULT_URDF = Path(__file__).resolve().parents[1] / "data" / "sawyer.urdf"
JOINTS = tuple(f"right_j{i}" for i in range(7))
#: The paper's home posture q0 (rad).
HOME = np.array([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382])


@dataclass(frozen=True)
class SceneConfig:
    """Parameters of the scene (SI units)."""

    #: Physics step, s.
    timestep: float = 0.002
    #: Joint armature, kg·m² (the MuJoCo Menagerie's value).
    armature: float = 1.0
    #: Position gains of the integrated-velocity servos, N·m/rad. 64 × the
    #: Menagerie's position gains: a joint then follows a velocity step to
    #: 90 % in 20–24 ms (overshoot ≤ 17 %, at the wrist), as the paper's
    #: fast joint servos assume; with the Menagerie's gains it took ~200 ms,
    #: which broke every controller in the prototype.
    servo_kp: tuple[float, ...] = (51200.0,) * 4 + (32000.0,) * 3
    #: Servo damping as a fraction of kp, s (sets the velocity time constant).
    servo_kv_ratio: float = 0.01
    #: Plate edge lengths, m (the paper's 400 × 400 × 3 mm polycarbonate).
    plate_size: tuple[float, float, float] = (0.4, 0.4, 0.003)
    #: Plate mass, kg.
    plate_mass: float = 0.576
    #: Normal spring of the plate, N/m, and its damping, N·s/m.
    plate_stiffness: float = 8600.0
    plate_damping: float = 100.0
    #: Tilt springs of the plate, N·m/rad, and damping, N·m·s/rad.
    tilt_stiffness: float = 27.0
    tilt_damping: float = 0.5
    #: Sliding friction of both the tool and the plate (set on both, since
    #: MuJoCo uses the larger of the two).
    friction: float = 0.3
    #: Plate top relative to the tool face at `home`, m (> 0: pressed in).
    preload: float = 0.0
    #: Initial joint positions, rad.
    home: tuple[float, ...] = tuple(HOME)
    #: URDF file.
    urdf: str = str(DEFAULT_URDF)


@dataclass
class Scene:
    """A compiled scene and its state (MuJoCo's model/data split)."""

    config: SceneConfig
    model: mujoco.MjModel
    data: mujoco.MjData = field(init=False)
    ids: dict[str, int] = field(init=False)

    @classmethod
    def build(cls, config: SceneConfig | None = None) -> Scene:
        config = config or SceneConfig()
        return cls(config, _compile(config))

    def __post_init__(self) -> None:
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.ids = {
            "ft": m.site("ft").id,
            "tool_tip": m.site("tool_tip").id,
            "tool": m.body("tool").id,
            "plate_z": m.joint("plate_z").qposadr[0],
            "plate_rx": m.joint("plate_rx").qposadr[0],
            "plate_ry": m.joint("plate_ry").qposadr[0],
        }
        self.reset()

    def reset(self, q: np.ndarray | None = None) -> None:
        """Joints at `q` (default: home) at rest, servos holding them."""
        q = np.asarray(self.config.home if q is None else q, dtype=float)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[:7] = q
        self.data.act[:7] = q
        mujoco.mj_forward(self.model, self.data)

    @property
    def q(self) -> np.ndarray:
        return self.data.qpos[:7].copy()

    @property
    def qd(self) -> np.ndarray:
        return self.data.qvel[:7].copy()

    def step(self, qd_command: np.ndarray) -> None:
        """One physics step with joint velocity commands (rad/s)."""
        self.data.ctrl[:7] = qd_command
        mujoco.mj_step(self.model, self.data)

    def plate_spring_force(self) -> float:
        """Force of the plate's normal spring on the plate, N (up > 0)."""
        return -self.config.plate_stiffness * float(self.data.qpos[self.ids["plate_z"]])


def _compile(c: SceneConfig) -> mujoco.MjModel:
    spec = mujoco.MjSpec.from_file(c.urdf)
    spec.option.timestep = c.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    for body in spec.bodies:
        if body.name != "world":
            body.gravcomp = 1.0  # the Sawyer compensates gravity itself
    for joint in spec.joints:
        joint.armature = c.armature
    friction = [c.friction, 0.005, 0.0001]
    for geom in spec.geoms:  # the arm never collides; only the tool does
        geom.contype = 0
        geom.conaffinity = 0
    tool = spec.body("tool")
    for geom in tool.geoms:
        if geom.type == mujoco.mjtGeom.mjGEOM_BOX:
            geom.contype, geom.conaffinity, geom.condim = 1, 1, 3
            geom.friction = friction
    tool.add_site(name="ft", pos=[0, 0, 0])  # the sensor frame: tool-side face
    spec.body("tool_tip").add_site(name="tool_tip")
    for kind, name in ((mujoco.mjtSensor.mjSENS_FORCE, "ft_force"), (mujoco.mjtSensor.mjSENS_TORQUE, "ft_torque")):
        spec.add_sensor(name=name, type=kind, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="ft")
    for i, joint in enumerate(JOINTS):
        a = spec.add_actuator(name=f"servo_{joint}", target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        a.set_to_intvelocity(kp=c.servo_kp[i], kv=c.servo_kp[i] * c.servo_kv_ratio, inheritrange=1.0)

    # Where the tool face is at home: the plate goes right under it.
    probe = spec.compile()
    d = mujoco.MjData(probe)
    d.qpos[:7] = c.home
    mujoco.mj_kinematics(probe, d)
    tip = d.site_xpos[probe.site("tool_tip").id].copy()
    half = np.array(c.plate_size) / 2
    base = spec.worldbody.add_body(name="plate_base", mocap=True, pos=[tip[0], tip[1], tip[2] + c.preload - half[2]])
    plate = base.add_body(name="plate")
    plate.gravcomp = 1.0
    plate.add_joint(
        name="plate_z",
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[0, 0, 1],
        stiffness=c.plate_stiffness,
        damping=c.plate_damping,
    )
    for name, axis in (("plate_rx", [1, 0, 0]), ("plate_ry", [0, 1, 0])):
        plate.add_joint(
            name=name, type=mujoco.mjtJoint.mjJNT_HINGE, axis=axis, stiffness=c.tilt_stiffness, damping=c.tilt_damping
        )
    plate.add_geom(
        name="plate",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=half.tolist(),
        mass=c.plate_mass,
        friction=friction,
        contype=1,
        conaffinity=1,
        condim=3,
    )
    return spec.compile()


class ForceTorqueSensor:
    """The wrist sensor as the controller sees it.

    Each :meth:`update` (call it every physics step) reads MuJoCo's sensor
    (flange on tool, sensor frame), subtracts the tool's weight, converts to
    the wrench of the environment on the tool about the tool tip in tool
    axes, adds optional seeded noise and bias, and runs a first-order
    low-pass (default 73 Hz, the Nano25 electronics).
    """

    def __init__(self, scene: Scene, cutoff_hz: float = 73.0, noise: float = 0.0, bias=None, seed: int = 0):
        self.scene = scene
        self.alpha = 1.0 - np.exp(-2 * np.pi * cutoff_hz * scene.config.timestep)
        self.noise = noise
        self.bias = np.zeros(6) if bias is None else np.asarray(bias, dtype=float)
        self.rng = np.random.default_rng(seed)
        self.filtered: np.ndarray | None = None

    def raw(self) -> np.ndarray:
        """The environment's wrench on the tool, tool axes, about the tip."""
        m, d, ids = self.scene.model, self.scene.data, self.scene.ids
        rot = d.site_xmat[ids["ft"]].reshape(3, 3)  # sensor axes = tool axes
        f_flange = rot @ d.sensordata[0:3]
        t_flange = rot @ d.sensordata[3:6]
        mass = m.body_mass[ids["tool"]]
        gravity = mass * m.opt.gravity
        com = d.xipos[ids["tool"]]
        site = d.site_xpos[ids["ft"]]
        tip = d.site_xpos[ids["tool_tip"]]
        # At rest: flange + gravity + environment = 0 (forces, and torques
        # about the sensor site).
        f_env = -f_flange - gravity
        t_env_site = -t_flange - np.cross(com - site, gravity)
        t_env_tip = t_env_site + np.cross(site - tip, f_env)
        return np.concatenate([rot.T @ f_env, rot.T @ t_env_tip])

    def update(self) -> np.ndarray:
        """One physics step of the sensor; returns the filtered wrench."""
        w = self.raw() + self.bias
        if self.noise > 0:
            w = w + self.rng.normal(0.0, self.noise, 6)
        self.filtered = w if self.filtered is None else self.filtered + self.alpha * (w - self.filtered)
        return self.filtered
