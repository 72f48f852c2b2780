"""The scene: an arm (:mod:`asmc.sim.arms`: the Sawyer of
``urdf/sawyer.urdf`` by default, or the Panda, the UR5e, the Gen3) with
integrated-velocity joint servos, gravity compensation, a wrist force/torque
sensor on the tool body, a plate on springs (normal slide and two tilt
hinges) under a mocap base, and obstacle plates on mocap bodies.

The sensor reading is what the flange exerts on the tool (MuJoCo's ``force``
and ``torque`` sensors on a site of the separate tool body), which includes
the tool's weight; :mod:`asmc.sim.sensor` turns it into what the controller
reads.

Speed: :meth:`Scene.advance` runs the physics steps of one controller tick in
one call into MuJoCo (``mujoco.rollout``, which returns every step's sensor
data; its compiled call, :func:`rollout_call`), so no Python runs per physics
step.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
from mujoco import rollout

from asmc.sim import arms

#: The project's ``urdf/sawyer.urdf``, shipped in the package (``asmc/data``
#: links to it in the repository).
DEFAULT_URDF = Path(__file__).resolve().parents[1] / "data" / "sawyer.urdf"
#: The paper's home posture q0 of the Sawyer (rad).
HOME = np.array([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382])
#: The paper's obstacle plates (polycarbonate, §6.1), m.
OBSTACLE_SIZES = ((0.23, 0.30, 0.01), (0.16, 0.30, 0.01))
#: How far an obstacle's collision box reaches below the plate's top, m: it
#: stands 10 mm proud of the surface, and a tool pressing a softened plate
#: down cannot slip under it. Obstacles do not collide with the plate.
OBSTACLE_ROOT = 0.02
#: Where an obstacle that is "out" waits: far below the plate, m.
PARKED = np.array([0.0, 0.0, -2.0])

# Contact groups: the tool touches the plate and the obstacles; the
# obstacles never touch the plate (they ride on its base) nor each other.
_PLATE_BIT, _OBSTACLE_BIT = 1, 2


def rollout_call(roller: rollout.Rollout, model: list, data: list, state0: np.ndarray) -> Callable[..., None]:
    """`roller`'s rollout as one positional call, ``call(model, data,
    nstep, control_spec, state0, warmstart, control, state, sensordata,
    chunk_size)``: MuJoCo's rollout with ``skip_checks=True``, one rollout,
    every array C-contiguous float64 of the size MuJoCo expects (its
    ``nroll`` axis may be left out).

    It is the compiled call that the public wrapper
    (:meth:`mujoco.rollout.Rollout.rollout`) makes after its checks, minus
    the wrapper's keyword handling (0.8 µs a tick). A MuJoCo whose compiled
    call takes other arguments (a zero-step probe raises TypeError) gets
    the public wrapper."""
    inner = getattr(roller, "rollout_", None)
    if inner is not None:
        try:
            inner.rollout(model, data, 0, int(mujoco.mjtState.mjSTATE_CTRL), state0, None, None, None, None, None)
            return inner.rollout
        except TypeError:
            pass

    def public(model, data, nstep, control_spec, state0, warmstart, control, state, sensordata, chunk_size) -> None:
        roller.rollout(
            model,
            data,
            state0,
            control[None],
            control_spec=control_spec,
            skip_checks=True,
            nstep=nstep,
            initial_warmstart=warmstart,
            state=None if state is None else state[None],
            sensordata=sensordata[None],
        )

    return public


@dataclass(frozen=True)
class SceneConfig:
    """Parameters of the scene (SI units). ``home``, ``servo_kp``,
    ``plate_offset`` and ``urdf`` left at None are the arm's
    (:mod:`asmc.sim.arms`)."""

    #: The arm (:func:`asmc.sim.arms.names`).
    robot: str = arms.DEFAULT
    #: Physics step, s.
    timestep: float = 0.002
    #: Joint armature, kg·m² (the MuJoCo Menagerie's value).
    armature: float = 1.0
    #: Position gains of the integrated-velocity servos, N·m/rad, one per
    #: joint (None: the arm's). The Sawyer's are 64 × the Menagerie's
    #: position gains: a joint then follows a velocity step to 90 % in
    #: 20–24 ms (overshoot ≤ 17 %, at the wrist), as the paper's fast joint
    #: servos assume; with the Menagerie's gains it took ~200 ms, which broke
    #: every controller in the prototype. The other arms take the same gains
    #: by joint size. Servo torques are limited to the URDF's joint efforts
    #: (the Sawyer's 80, 80, 40, 40, 9, 9, 9 N·m) on top of the gravity
    #: compensation.
    servo_kp: tuple[float, ...] | None = None
    #: Servo damping as a fraction of kp, s (sets the velocity time constant).
    servo_kv_ratio: float = 0.01
    #: Servo speed s relative to the gains above: kp × s², kv × s, so a
    #: joint's velocity step response runs s times as fast (0.5: half the
    #: bandwidth, twice the rise time) with the same damping ratio. The
    #: Sawyer's velocity-mode servo bandwidth is not published: sweep it.
    servo_bandwidth: float = 1.0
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
    #: Sliding friction of the tool, the plate and the obstacles (set on
    #: all, since MuJoCo uses the larger of two).
    friction: float = 0.3
    #: MuJoCo's friction cone (its ``option/cone``): "pyramidal" (MuJoCo's
    #: default, every shipped result) or "elliptic", the Coulomb cone
    #: |f_t| ≤ μ f_n in every direction. MuJoCo's XML reference: "Elliptic
    #: cones are a better model of the physical reality, but pyramidal
    #: cones sometimes make the solver faster and more robust." On the
    #: circle the pyramid's friction snaps to its edges' directions, and the
    #: normal force follows (docs/friction-cone.md).
    friction_cone: str = "pyramidal"
    #: The contacts' time constant, s: MuJoCo's `solref` (timeconst, damping
    #: ratio 1) on every geom, 0.02 s its default (every shipped result). A
    #: shorter one makes the contact itself stiffer; the plate's spring is in
    #: series with it. Under the elliptic cone MuJoCo's default contact is
    #: far softer than under the pyramid (docs/friction-cone.md: the plate
    #: measured through it at 7.3 kN/m instead of 8.3), so comparing the
    #: cones alone also compares two contact stiffnesses. At least two
    #: physics steps (MuJoCo would raise a shorter one to that: its
    #: `mjDSBL_REFSAFE`, "make ref[0]>=2*timestep").
    contact_timeconst: float = 0.02
    #: Plate top relative to the tool face at `home`, m (> 0: pressed in).
    preload: float = 0.0
    #: The plate's centre relative to the tool tip at `home`, m (x, y in the
    #: base frame; None: the arm's, for every shipped arm the centre of the
    #: paper's circle, which starts at home and lies 80 mm behind it along −x).
    plate_offset: tuple[float, float] | None = None
    #: Initial joint positions, rad (None: the arm's home).
    home: tuple[float, ...] | None = None
    #: Where the tilt compliance sits: "contact" — a thin pad under the
    #: tool face on two spring hinges through the face centre, so the torque
    #: grows with the tilt of the tool relative to the surface right where
    #: they touch, as on a plate lying on a table; "plate" — hinges through
    #: the plate's centre (a see-saw: a tool 0.16 m off-centre pressing 15 N
    #: tilts it 5°).
    tilt_compliance: str = "contact"
    #: Mass of the contact pad, kg, and the rotor inertia of its hinges,
    #: kg·m² (keeps the pad's tilt mode near 25 Hz, stable at 2 ms steps).
    pad_mass: float = 0.002
    pad_armature: float = 0.001
    #: Obstacle plates (edge lengths, m), each held by a scripted mocap
    #: handle through a horizontal spring (N/m) and damper (N·s/m).
    obstacle_stiffness: float = 2000.0
    obstacle_damping: float = 40.0
    #: Mass of an obstacle, kg (230 × 300 × 10 mm of polycarbonate: 0.83).
    obstacle_mass: float = 0.83
    obstacles: tuple[tuple[float, float, float], ...] = ()
    #: A payload on the tool (a spindle, a motor), kg, and how far above the
    #: sensor's origin along the tool axis its centre is, m: in the sensor's
    #: reading as the tool's weight (0: none; the tool itself weighs 52 g).
    tool_payload: float = 0.0
    tool_payload_height: float = 0.04
    #: URDF file (None: the arm's).
    urdf: str | None = None

    def __post_init__(self) -> None:
        arm = arms.load(self.robot)
        for key, value in (
            ("home", arm.home),
            ("servo_kp", arm.servo_kp),
            ("plate_offset", arm.plate_offset),
            ("urdf", str(arm.urdf)),
        ):
            if getattr(self, key) is None:
                object.__setattr__(self, key, value)
        for key in ("home", "servo_kp"):
            value = getattr(self, key)
            if len(value) != arm.dof:
                raise ValueError(f"scene.{key}: expected {arm.dof} values for the {arm.title}, got {value}")
        if self.friction_cone not in FRICTION_CONES:
            raise ValueError(
                f"scene.friction_cone: expected one of {sorted(FRICTION_CONES)}, got {self.friction_cone!r}"
            )
        # MuJoCo raises a shorter time constant to two steps (mjDSBL_REFSAFE):
        # refused here instead, so what runs is what was asked for.
        tc = self.contact_timeconst
        if isinstance(tc, bool) or not isinstance(tc, int | float) or not (2 * self.timestep <= tc < np.inf):
            raise ValueError(
                f"scene.contact_timeconst: expected at least two physics steps ({2 * self.timestep:g} s), "
                f"got {self.contact_timeconst!r}"
            )

    @property
    def arm(self) -> arms.Arm:
        """The arm's data."""
        return arms.load(self.robot)


@dataclass
class Scene:
    """A compiled scene and its state (MuJoCo's model/data split).

    Mocap bodies: the plate's base (the "table" it lies on) and one per
    obstacle. :meth:`advance` takes their poses per physics step.
    """

    config: SceneConfig
    model: mujoco.MjModel
    data: mujoco.MjData = field(init=False)
    ids: dict[str, int] = field(init=False)
    #: The plate base's position at rest (its centre, half the plate
    #: thickness below the tool face at home), m.
    plate_origin: np.ndarray = field(init=False)

    @classmethod
    def build(cls, config: SceneConfig | None = None) -> Scene:
        config = config or SceneConfig()
        return cls(config, _compile(config))

    def __post_init__(self) -> None:
        self.data = mujoco.MjData(self.model)
        m = self.model
        #: The arm's data and its number of joints (the first `dof` of
        #: qpos, qvel, ctrl and act).
        self.arm = self.config.arm
        self.dof = n = self.arm.dof
        self.ids = {
            "ft": m.site("ft").id,
            "tool_tip": m.site("tool_tip").id,
            "tool": m.body("tool").id,
            "plate": m.body("plate").id,
            "plate_z": m.joint("plate_z").qposadr[0],
            "plate_z_joint": m.joint("plate_z").id,
        }
        hinges = ("pad_rx", "pad_ry") if self.config.tilt_compliance == "contact" else ("plate_rx", "plate_ry")
        self.tilt_joints = [m.joint(h).id for h in hinges]
        self.mocap_ids = [int(m.body_mocapid[m.body("plate_base").id])] + [
            int(m.body_mocapid[m.body(f"obstacle{i}_handle").id]) for i in range(len(self.config.obstacles))
        ]
        self.plate_origin = m.body_pos[m.body("plate_base").id].copy()
        self._spec = int(mujoco.mjtState.mjSTATE_FULLPHYSICS)  # an int: the binding converts an enum each call
        self._control_spec = int(
            mujoco.mjtState.mjSTATE_CTRL | mujoco.mjtState.mjSTATE_MOCAP_POS | mujoco.mjtState.mjSTATE_MOCAP_QUAT
        )
        self._state0 = np.empty((1, mujoco.mj_stateSize(m, self._spec)))
        # Views made once for each tick's rollout call (the data's buffers
        # stay where they are for its life).
        self._state0_row = self._state0[0]
        self._warmstart = self.data.qacc_warmstart[None]
        self._batch = [m], [self.data]  # the rollout's one model and its data
        #: Length of a full-physics state row (:meth:`advance`'s `state`), and
        #: where the arm's joints sit in one (time first).
        self.state_size = self._state0.shape[1]
        self.state_q = slice(1, 1 + n)
        self.state_qd = slice(1 + m.nq, 1 + m.nq + n)
        self._rollout = rollout.Rollout(nthread=0)
        self._roll = rollout_call(self._rollout, [m], [self.data], self._state0)
        self.reset()

    def reset(self, q: np.ndarray | None = None) -> None:
        """Joints at `q` (default: home) at rest, servos holding them,
        obstacles parked."""
        q = np.asarray(self.config.home if q is None else q, dtype=float)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[: self.dof] = q
        self.data.act[: self.dof] = q
        for i in range(1, len(self.mocap_ids)):
            self.data.mocap_pos[self.mocap_ids[i]] = PARKED
        mujoco.mj_forward(self.model, self.data)

    @property
    def q(self) -> np.ndarray:
        return self.data.qpos[: self.dof].copy()

    @property
    def qd(self) -> np.ndarray:
        return self.data.qvel[: self.dof].copy()

    @property
    def nmocap(self) -> int:
        return len(self.mocap_ids)

    def step(self, qd_command: np.ndarray) -> None:
        """One physics step with joint velocity commands (rad/s), mocap
        bodies where they are."""
        self.data.ctrl[: self.dof] = qd_command
        mujoco.mj_step(self.model, self.data)

    def mocap_controls(self, pos: np.ndarray, quat: np.ndarray) -> np.ndarray:
        """Control rows for :meth:`advance` from mocap poses per step,
        `pos` (steps × nmocap × 3) and `quat` (steps × nmocap × 4, w x y z),
        ordered as :attr:`mocap_ids` (plate base first)."""
        steps = pos.shape[0]
        rows = np.zeros((steps, self.model.nu + 7 * self.model.nmocap))
        nu, nm = self.model.nu, self.model.nmocap
        for k, mid in enumerate(self.mocap_ids):
            rows[:, nu + 3 * mid : nu + 3 * mid + 3] = pos[:, k]
            rows[:, nu + 3 * nm + 4 * mid : nu + 3 * nm + 4 * mid + 4] = quat[:, k]
        return rows

    def advance(
        self,
        qd_command: np.ndarray | None,
        controls: np.ndarray,
        sensordata: np.ndarray,
        state: np.ndarray | None = None,
    ) -> None:
        """``len(controls)`` physics steps in one call into MuJoCo: joint
        velocity commands `qd_command` throughout (dof) or per step (steps ×
        dof; None: the rows' first ``dof`` columns hold them already), mocap
        poses per step from `controls` (rows from :meth:`mocap_controls`;
        their first ``dof`` columns are overwritten).
        Every step's sensor data goes to `sensordata` (steps ×
        nsensordata) and, if given, the full physics state after each step
        to `state` (its joints at :attr:`state_q`, :attr:`state_qd`); both
        C-contiguous (MuJoCo writes into them: ValueError otherwise)."""
        if qd_command is not None:
            controls[:, : self.dof] = qd_command
        if not (sensordata.flags.c_contiguous and (state is None or state.flags.c_contiguous)):
            raise ValueError("Scene.advance: `sensordata` and `state` must be C-contiguous (MuJoCo writes into them)")
        mujoco.mj_getState(self.model, self.data, self._state0_row, self._spec)
        self._roll(
            *self._batch,
            len(controls),
            self._control_spec,
            self._state0,
            self._warmstart,
            controls,
            state,
            sensordata,
            None,
        )

    def set_plate_stiffness(self, normal: float, tilt: float) -> None:
        """Plate springs, N/m and N·m/rad (e.g. softer while lifted)."""
        m = self.model
        m.jnt_stiffness[self.ids["plate_z_joint"]] = normal
        m.jnt_stiffness[self.tilt_joints] = tilt

    def plate_spring_force(self) -> float:
        """Force of the plate's normal spring on the plate, N (up > 0)."""
        k = self.model.jnt_stiffness[self.ids["plate_z_joint"]]
        return -float(k) * float(self.data.qpos[self.ids["plate_z"]])

    def plate_normal(self) -> np.ndarray:
        """The plate's upward normal (its z axis) in the base frame, at the
        last physics step (:func:`asmc.sim.measures.tool_tilt` takes it)."""
        return self.plate_normal_view().copy()

    def plate_normal_view(self) -> np.ndarray:
        """:meth:`plate_normal` as a view into MuJoCo's data: it follows the
        physics (read it each tick without a copy; do not write to it)."""
        return self.data.xmat[self.ids["plate"], 2::3]

    def contact_friction(self) -> dict[str, float]:
        """Sliding friction per contact geom, as MuJoCo will combine them."""
        m = self.model
        return {
            m.geom(g).name: float(m.geom_friction[g, 0])
            for g in range(m.ngeom)
            if m.geom_contype[g] or m.geom_conaffinity[g]
        }

    def close(self) -> None:
        """Release the rollout helper (also done at garbage collection)."""
        self._rollout.close()


#: `SceneConfig.friction_cone` → MuJoCo's cone (scenarios read the names here).
FRICTION_CONES = {"pyramidal": mujoco.mjtCone.mjCONE_PYRAMIDAL, "elliptic": mujoco.mjtCone.mjCONE_ELLIPTIC}


def _compile(c: SceneConfig) -> mujoco.MjModel:
    assert c.urdf is not None and c.home is not None and c.servo_kp is not None and c.plate_offset is not None
    spec = mujoco.MjSpec.from_file(c.urdf)
    joints = c.arm.joints
    spec.option.timestep = c.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = FRICTION_CONES[c.friction_cone]
    for body in spec.bodies:
        if body.name != "world":
            body.gravcomp = 1.0  # the arm compensates gravity itself
    for joint in spec.joints:
        joint.armature = c.armature
    friction = [c.friction, 0.005, 0.0001]
    for geom in spec.geoms:  # the arm never collides; only the tool does
        geom.contype = 0
        geom.conaffinity = 0
    tool = spec.body("tool")
    box = next(g for g in tool.geoms if g.type == mujoco.mjtGeom.mjGEOM_BOX)
    box.name = "tool"
    if c.tilt_compliance == "contact":
        # The pad: a slab whose underside is the tool's face, on two
        # spring hinges through the face centre (tool x and y axes).
        hx, hy, hz = box.size
        face = box.pos[2] + hz
        pad = tool.add_body(name="pad", pos=[0, 0, face])
        _springs(pad, "pad_r", mujoco.mjtJoint.mjJNT_HINGE, "xy", c.tilt_stiffness, c.tilt_damping, c.pad_armature)
        pad.add_geom(
            name="pad",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            # 5 mm tall, up into the tool: an initial overlap with the plate
            # (the preload) of up to ~4 mm still resolves upwards.
            size=[hx, hy, 0.0025],
            pos=[0, 0, -0.0025],
            mass=c.pad_mass,
            contype=_PLATE_BIT,
            conaffinity=_PLATE_BIT,
            condim=3,
            friction=friction,
        )
        # The tool's sides meet the obstacles (the pad is inside the tool).
        box.contype = box.conaffinity = _OBSTACLE_BIT
        box.condim = 3
        box.friction = friction
    else:
        box.contype = box.conaffinity = _PLATE_BIT | _OBSTACLE_BIT
        box.condim = 3
        box.friction = friction
    if c.tool_payload > 0:
        # A body of its own, its inertia from its sphere (the tool's is the
        # URDF's: geoms added to it would add no mass); tool z points out of
        # the face, so "above" is −z. The arm compensates its gravity as its
        # own (the sensor still reads its weight: the servos' torques are not
        # the sensor's).
        payload = tool.add_body(name="payload", pos=[0, 0, -c.tool_payload_height], gravcomp=1.0)
        payload.add_geom(
            name="payload",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[0.03, 0, 0],
            mass=c.tool_payload,
            contype=0,
            conaffinity=0,
            rgba=[0.3, 0.3, 0.35, 1.0],
        )
    tool.add_site(name="ft", pos=[0, 0, 0])  # the sensor frame: tool-side face
    spec.body("tool_tip").add_site(name="tool_tip")
    site = mujoco.mjtObj.mjOBJ_SITE
    spec.add_sensor(name="ft_force", type=mujoco.mjtSensor.mjSENS_FORCE, objtype=site, objname="ft")
    spec.add_sensor(name="ft_torque", type=mujoco.mjtSensor.mjSENS_TORQUE, objtype=site, objname="ft")
    # The world's z axis in sensor axes, for the tool-weight compensation.
    spec.add_sensor(
        name="ft_up",
        type=mujoco.mjtSensor.mjSENS_FRAMEZAXIS,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        objname="world",
        reftype=site,
        refname="ft",
    )
    for i, joint in enumerate(joints):
        a = spec.add_actuator(name=f"servo_{joint}", target=joint, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        kp, kv = c.servo_kp[i] * c.servo_bandwidth**2, c.servo_kp[i] * c.servo_kv_ratio * c.servo_bandwidth
        # The integrator's range is the joint's; a joint without limits
        # (URDF "continuous") gets an unlimited one.
        limited = spec.joint(joint).limited != mujoco.mjtLimited.mjLIMITED_FALSE
        a.set_to_intvelocity(kp=kp, kv=kv, inheritrange=1.0 if limited else 0.0)
        # Torque limits: the URDF's efforts, kept by MuJoCo as the joint's
        # actuator force range.
        spec.joint(joint).actfrclimited = mujoco.mjtLimited.mjLIMITED_TRUE

    # Where the tool face is at home: the plate goes right under it.
    probe = spec.compile()
    d = mujoco.MjData(probe)
    d.qpos[: len(joints)] = c.home
    mujoco.mj_kinematics(probe, d)
    tip = d.site_xpos[probe.site("tool_tip").id].copy()
    half = np.array(c.plate_size) / 2
    base_pos = [tip[0] + c.plate_offset[0], tip[1] + c.plate_offset[1], tip[2] + c.preload - half[2]]
    base = spec.worldbody.add_body(name="plate_base", mocap=True, pos=base_pos)
    plate = base.add_body(name="plate")
    plate.gravcomp = 1.0
    _springs(plate, "plate_", mujoco.mjtJoint.mjJNT_SLIDE, "z", c.plate_stiffness, c.plate_damping)
    if c.tilt_compliance == "plate":
        _springs(plate, "plate_r", mujoco.mjtJoint.mjJNT_HINGE, "xy", c.tilt_stiffness, c.tilt_damping)
    plate.add_geom(
        name="plate",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=half.tolist(),
        mass=c.plate_mass,
        friction=friction,
        contype=_PLATE_BIT,
        conaffinity=_PLATE_BIT,
        condim=3,
    )
    for i, size in enumerate(c.obstacles):
        # The scripted handle (mocap) holds the obstacle through a stiff
        # horizontal spring, as a hand holds a plate: a rigid wall would
        # reach ~60 N within one 20 ms tick against the stiff arm.
        handle = spec.worldbody.add_body(name=f"obstacle{i}_handle", mocap=True, pos=PARKED.tolist())
        body = handle.add_body(name=f"obstacle{i}")
        body.gravcomp = 1.0
        _springs(body, f"obstacle{i}_", mujoco.mjtJoint.mjJNT_SLIDE, "xy", c.obstacle_stiffness, c.obstacle_damping)
        sx, sy, sz = size
        body.add_geom(
            name=f"obstacle{i}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            # From OBSTACLE_ROOT below the body origin (the plate's top) to
            # `sz` above it.
            size=[sx / 2, sy / 2, (sz + OBSTACLE_ROOT) / 2],
            pos=[0, 0, (sz - OBSTACLE_ROOT) / 2],
            friction=friction,
            # Touched by the tool (whose conaffinity has the bit), never by
            # another obstacle: two plates held by hand do not push each
            # other, and one loaded against another would spring back into
            # the tool when it left.
            contype=_OBSTACLE_BIT,
            conaffinity=0,
            condim=3,
            mass=c.obstacle_mass,
            rgba=[0.9, 0.5, 0.2, 0.8],
        )
    for geom in spec.geoms:
        geom.solref = [c.contact_timeconst, 1.0]  # mixed per contact; the same on all, so this one
    return spec.compile()


def _springs(body, prefix: str, kind, axes: str, stiffness: float, damping: float, armature: float = 0.0) -> None:
    """Spring joints of one kind on `body`, one per axis in `axes` (of
    "xyz"), named prefix + axis: ``plate_z``, ``pad_rx``, ``obstacle0_x``."""
    for a in axes:
        body.add_joint(
            name=prefix + a,
            type=kind,
            axis=[float(a == "x"), float(a == "y"), float(a == "z")],
            stiffness=stiffness,
            damping=damping,
            armature=armature,
        )
