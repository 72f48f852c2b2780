"""The MuJoCo scene: sensor conversion and sign, contact stiffnesses, servos
and their torque limits, the one-call stepping, friction, obstacles; and
short closed-loop runs of both controllers."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import asmc
from asmc.sim import ForceTorqueSensor, Scene, SceneConfig
from asmc.sim.scene import OBSTACLE_SIZES

EFFORTS = np.array([80.0, 80.0, 40.0, 40.0, 9.0, 9.0, 9.0])  # urdf/sawyer.urdf <limit effort>


def settle(scene: Scene, sensor: ForceTorqueSensor, seconds: float, command=None) -> np.ndarray:
    w = np.zeros(6)
    for _ in range(int(seconds / scene.config.timestep)):
        scene.step(np.zeros(7) if command is None else command)
        w = sensor.update()
    return w


def world_frame_wrench(scene: Scene) -> np.ndarray:
    """The environment's wrench on the tool about the tip in tool axes,
    computed the long way from MuJoCo's world-frame quantities (a check on
    the sensor's constant linear map)."""
    m, d = scene.model, scene.data
    ft, tip = scene.ids["ft"], scene.ids["tool_tip"]
    rot = d.site_xmat[ft].reshape(3, 3)
    f_flange = rot @ d.sensordata[0:3]
    t_flange = rot @ d.sensordata[3:6]
    tool = scene.ids["tool"]
    gravity = m.body_subtreemass[tool] * m.opt.gravity
    com = d.subtree_com[tool]
    site = d.site_xpos[ft]
    f_env = -f_flange - gravity
    t_env_site = -t_flange - np.cross(com - site, gravity)
    t_env_tip = t_env_site + np.cross(site - d.site_xpos[tip], f_env)
    return np.concatenate([rot.T @ f_env, rot.T @ t_env_tip])


def test_at_rest_in_contact_the_sensor_reads_the_plate_spring():
    scene = Scene.build(SceneConfig(preload=0.0017))
    sensor = ForceTorqueSensor(scene)
    w = settle(scene, sensor, 2.0)
    spring = scene.plate_spring_force()
    assert spring > 3.0, f"no contact: spring {spring} N"
    # The tool points down, so the environment pushes along −z of the tool.
    assert w[2] < 0
    assert abs(-w[2] - spring) < 0.02 * spring, f"sensor Fz {w[2]:.3f} N vs spring {spring:.3f} N"


def test_out_of_contact_the_compensated_sensor_reads_zero():
    scene = Scene.build(SceneConfig(preload=-0.01))
    sensor = ForceTorqueSensor(scene)
    w = settle(scene, sensor, 0.5)
    assert np.abs(w).max() < 1e-3, w


def test_the_sensor_map_equals_the_world_frame_computation_while_moving():
    scene = Scene.build(SceneConfig(preload=0.0017))
    sensor = ForceTorqueSensor(scene)
    command = np.array([0.05, -0.04, 0.03, 0.05, -0.1, 0.1, 0.2])
    for _ in range(200):
        scene.step(command)
        mujoco.mj_comPos(scene.model, scene.data)  # subtree_com for the long way
        expect = world_frame_wrench(scene)
        got = sensor.raw()
        assert np.allclose(got[:3], expect[:3], rtol=0, atol=1e-9), (got, expect)
        # The map takes the centre of mass below the sensor at rest; the
        # 2 g contact pad tilting on its hinges moves it by microns.
        assert np.allclose(got[3:], expect[3:], rtol=0, atol=1e-6), (got, expect)


def test_the_filter_over_a_block_equals_the_filter_step_by_step():
    scene = Scene.build(SceneConfig(preload=0.0017))
    rows = []
    for _ in range(10):
        scene.step(np.array([0.05, -0.04, 0.03, 0.05, -0.1, 0.1, 0.2]))
        rows.append(scene.data.sensordata.copy())
    bias = [0.1, 0.0, 0.2, 0.0, 0.0, 0.01]
    block, step = ForceTorqueSensor(scene, bias=bias), ForceTorqueSensor(scene, bias=bias)
    block.update_block(np.array(rows[:1]))
    step.update_block(np.array(rows[:1]))
    for r in rows[1:]:
        expect = step.update_block(r[None])
    assert np.allclose(block.update_block(np.array(rows[1:])), expect, rtol=0, atol=1e-12)


def test_a_bias_set_whole_reaches_the_block_filter_and_cannot_be_written_in_place():
    """The block filter keeps (1 − decay) · bias for each block length; a
    bias set whole (the only way: the array is read-only) is the one the
    next block reads, as a sensor made with it from the same reading."""
    scene = Scene.build(SceneConfig(preload=0.0017))
    rows = np.repeat(scene.data.sensordata[None], 10, axis=0)
    bias = np.array([0.3, -0.2, 0.5, 0.01, 0.0, -0.02])
    late, made = ForceTorqueSensor(scene), ForceTorqueSensor(scene, bias=bias)
    late.update_block(rows[:1])
    made.update_block(rows[:1])
    late.update_block(rows)  # a block with the old bias (0): its term kept
    late.filtered = made.filtered.copy()  # both filters from the same state
    late.bias = bias
    assert np.array_equal(late.update_block(rows), made.update_block(rows))
    with pytest.raises(ValueError):
        late.bias[2] = 1.0
    with pytest.raises(ValueError, match="bias: expected 6 values"):
        late.bias = [1.0, 2.0]


def test_the_ground_truth_is_the_same_float_for_one_row_many_rows_and_any_layout():
    """`convert` takes ndarray.dot for one row or a matrix (less overhead
    than matmul) and matmul otherwise: the same product, every float, for
    a row, rows, a strided view, a stack of blocks and an output that is
    not contiguous."""
    scene = Scene.build(SceneConfig(preload=0.0017))
    sensor = ForceTorqueSensor(scene)
    rng = np.random.default_rng(3)
    rows = rng.normal(size=(40, 12)) * 10.0 ** rng.uniform(-3, 3, size=(40, 12))
    truth_t = sensor._truth_t
    for data in (rows[7, :9], rows[:, :9], rows, rows[::3], rows[:30].reshape(3, 10, 12)):
        expect = np.matmul(data[..., :9], truth_t)
        assert sensor.convert(data).tobytes() == expect.tobytes()
        out = np.empty(expect.shape)
        assert sensor.convert(data, out=out) is out and out.tobytes() == expect.tobytes()
    strided = np.empty((2 * len(rows), 6))[::2]
    sensor.convert(rows, out=strided)
    assert np.array_equal(strided, np.matmul(rows[:, :9], truth_t))
    one = np.empty(6)
    for row in rows:  # the run's case: the last step's data into the truth trace's row
        assert sensor.convert(row, out=one).tobytes() == np.matmul(row[:9], truth_t).tobytes()


def test_the_filter_is_first_order_at_73_hz():
    """A unit step in the reading: 1 − exp(−2π·73 Hz·t) at the physics rate."""
    scene = Scene.build(SceneConfig(preload=0.0017))
    sensor = ForceTorqueSensor(scene)
    zero = np.zeros((1, scene.model.nsensordata))
    zero[0, 6:9] = [0.0, 0.0, 1.0]  # the tool upright: weight along its −z
    sensor.update_block(zero)
    start = sensor.filtered.copy()
    step = zero.copy()
    step[0, 0] = -1.0  # the flange pulls the tool 1 N along −x: the environment pushes +1 N
    for k in range(1, 11):
        y = sensor.update_block(step)
        expect = 1.0 - np.exp(-2 * np.pi * 73.0 * 0.002 * k)
        assert y[0] - start[0] == pytest.approx(expect, abs=1e-12), k


def test_noise_is_seeded():
    a = ForceTorqueSensor(Scene.build(), noise=0.5, seed=4)
    b = ForceTorqueSensor(Scene.build(), noise=0.5, seed=4)
    c = ForceTorqueSensor(Scene.build(), noise=0.5, seed=5)
    assert np.array_equal(a.update(), b.update())
    assert not np.array_equal(a.update(), c.update())


def test_advance_is_mj_step_in_one_call():
    """`Scene.advance` (mujoco.rollout) gives the states and sensor data of
    a plain `mj_step` loop, mocap poses included."""
    cfg = SceneConfig(preload=0.0017, obstacles=OBSTACLE_SIZES[:1])
    a, b = Scene.build(cfg), Scene.build(cfg)
    command = np.array([0.05, -0.04, 0.03, 0.05, -0.1, 0.1, 0.2])
    n = 10
    pos = np.zeros((n, 2, 3))
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 2, 1))
    pos[:, 0] = a.plate_origin + np.linspace(0, 0.001, n)[:, None] * [0, 0, 1]
    pos[:, 1] = [0.5, 0.1, 0.0]
    sensordata = np.empty((n, a.model.nsensordata))
    a.advance(command, a.mocap_controls(pos, quat), sensordata)
    for k in range(n):
        b.data.mocap_pos[b.mocap_ids] = pos[k]
        b.data.mocap_quat[b.mocap_ids] = quat[k]
        b.step(command)
        assert np.array_equal(sensordata[k], b.data.sensordata), k
    assert np.array_equal(a.data.qpos, b.data.qpos) and np.array_equal(a.data.qvel, b.data.qvel)


class _PublicOnly:
    """A rollout helper with MuJoCo's public wrapper only (no compiled call)."""

    def __init__(self, roller):
        self.rollout = roller.rollout


class _OtherCompiled:
    """A rollout helper whose compiled call takes other arguments."""

    class _Inner:
        def rollout(self, *args):
            raise TypeError("rollout(): incompatible function arguments")

    def __init__(self, roller):
        self.rollout, self.rollout_ = roller.rollout, self._Inner()


def test_the_compiled_rollout_call_and_the_public_wrapper_give_the_same_steps():
    """`rollout_call` hands the scene MuJoCo's compiled rollout; where it is
    missing or takes other arguments the public wrapper stands in, with the
    same states and sensor data, every float."""
    from asmc.sim.scene import rollout_call

    cfg = SceneConfig(preload=0.0017, obstacles=OBSTACLE_SIZES[:1])
    scenes = [Scene.build(cfg) for _ in range(3)]
    compiled = scenes[0]._roll
    assert getattr(compiled, "__self__", None) is scenes[0]._rollout.rollout_
    for scene, helper in zip(scenes[1:], (_PublicOnly, _OtherCompiled), strict=True):
        scene._roll = rollout_call(helper(scene._rollout), *scene._batch, scene._state0)
        assert getattr(scene._roll, "__self__", None) is None  # the wrapper, not a compiled call
    command = np.array([0.05, -0.04, 0.03, 0.05, -0.1, 0.1, 0.2])
    n = 10
    pos = np.zeros((n, 2, 3))
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 2, 1))
    pos[:, 0] = scenes[0].plate_origin + np.linspace(0, 0.001, n)[:, None] * [0, 0, 1]
    pos[:, 1] = [0.5, 0.1, 0.0]
    out = []
    for scene in scenes:
        sensordata, state = np.empty((n, scene.model.nsensordata)), np.empty((n, scene.state_size))
        for _ in range(3):
            scene.advance(command, scene.mocap_controls(pos, quat), sensordata, state)
        out.append((sensordata, state))
    for sensordata, state in out[1:]:
        assert sensordata.tobytes() == out[0][0].tobytes() and state.tobytes() == out[0][1].tobytes()


def test_advance_refuses_outputs_mujoco_cannot_write_into():
    """MuJoCo would write a copy of a non-contiguous output and the caller
    would read stale rows: `advance` says so instead."""
    scene = Scene.build(SceneConfig())
    controls = scene.mocap_controls(np.zeros((10, 1, 3)) + scene.plate_origin, np.tile([1.0, 0, 0, 0], (10, 1, 1)))
    wide = np.empty((10, 2 * scene.model.nsensordata))
    with pytest.raises(ValueError, match=r"sensordata.*C-contiguous"):
        scene.advance(np.zeros(7), controls, wide[:, ::2])
    with pytest.raises(ValueError, match="state"):
        transposed = np.empty((scene.state_size, 10)).T
        scene.advance(np.zeros(7), controls, np.empty((10, scene.model.nsensordata)), transposed)


def test_torque_grows_with_the_tilt_of_the_tool_against_the_surface():
    """The contact pad: with the tool held tilted against the plate, Fα and
    Fβ restore it (sign) and grow with the relative tilt, 27 N·m/rad as on
    the flexible plate, instead of jumping to ±Fz·w/2 on an edge."""
    samples = []
    for rate in (-0.03, -0.015, 0.015, 0.03):
        scene = Scene.build(SceneConfig(preload=0.0017))
        sensor = ForceTorqueSensor(scene)
        settle(scene, sensor, 0.2)
        command = np.zeros(7)
        command[5] = rate  # right_j5 tilts the wrist
        settle(scene, sensor, 0.1, command)  # turn by rate × 0.1 s, then hold
        w = settle(scene, sensor, 0.5)
        tilt = scene.data.qpos[scene.model.jnt_qposadr[scene.tilt_joints]]  # pad vs tool, about tool x, y
        samples.append((tilt, w[3:5]))
    tilts = np.array([t for t, _ in samples])
    torques = np.array([w for _, w in samples])
    axis = int(np.argmax(np.abs(tilts).sum(axis=0)))  # the axis the wrist turned about
    assert np.abs(tilts[:, axis]).min() > 5e-4, tilts  # the tool really is tilted against the pad
    # The pad (resting on the plate) turned by +a against the tool pushes the
    # tool's torque about that axis by +27 a: Fα = k (surface − tool) tilt.
    slope = np.polyfit(tilts[:, axis], torques[:, axis], 1)[0]
    assert slope == pytest.approx(27.0, rel=0.05), (slope, tilts, torques)
    assert np.abs(torques[:, axis]).max() < 0.9 * 14.0 * 0.0215, "on an edge"


def test_the_plate_spring_gives_the_normal_stiffness():
    """dFz/dz at the tool ≈ −8.6 kN/m (series with a much stiffer contact)."""
    forces = []
    for preload in (0.0012, 0.0017, 0.0022):
        scene = Scene.build(SceneConfig(preload=preload))
        forces.append(settle(scene, ForceTorqueSensor(scene), 1.0)[2])
    slope = np.polyfit([0.0012, 0.0017, 0.0022], forces, 1)[0]
    # Pressing 1 mm deeper: 8.6 N more into the surface (Fz more negative).
    assert -9000 < slope < -7500, slope


def test_servos_follow_a_velocity_step_within_30_ms_and_track_it():
    scene = Scene.build(SceneConfig(preload=-0.05))
    for joint in range(7):
        scene.reset()
        command = np.zeros(7)
        command[joint] = 0.2
        t90 = None
        for i in range(100):
            scene.step(command)
            if t90 is None and scene.qd[joint] >= 0.9 * 0.2:
                t90 = (i + 1) * scene.config.timestep
        assert t90 is not None and t90 <= 0.030, f"joint {joint}: 90 % after {t90} s"
        assert abs(scene.qd[joint] - 0.2) < 0.002, f"joint {joint} tracks {scene.qd[joint]} rad/s"
        others = np.delete(scene.qd, joint)
        assert np.abs(others).max() < 0.01, f"joint {joint} step moved others: {others}"


def test_servo_torques_are_limited_to_the_urdf_efforts():
    scene = Scene.build(SceneConfig(preload=-0.05))
    m, d = scene.model, scene.data
    assert np.array_equal(m.jnt_actfrclimited[:7], [1] * 7)
    assert np.array_equal(m.jnt_actfrcrange[:7, 1], EFFORTS)
    peak = np.zeros(7)
    for _ in range(50):  # a violent velocity step saturates every servo
        scene.step(np.full(7, 1.5))
        peak = np.maximum(peak, np.abs(d.qfrc_actuator[:7]))
    assert np.all(peak <= EFFORTS + 1e-9), peak
    assert np.all(peak > 0.99 * EFFORTS), f"not saturated: {peak}"


def test_joint_dynamics_are_the_sawyers():
    """Damping, rotor inertia and dry friction per joint as the MuJoCo
    Menagerie models the Sawyer (the URDF's <dynamics>, armature 1.0)."""
    m = Scene.build().model
    assert np.allclose(m.dof_damping[:7], 0.1, rtol=0, atol=1e-12)
    assert np.allclose(m.dof_armature[:7], 1.0, rtol=0, atol=1e-12)
    assert np.allclose(m.dof_frictionloss[:7], [0.3, 0.3, 0.3, 0.3, 0.1, 0.1, 0.1], rtol=0, atol=1e-12)
    assert m.opt.timestep == 0.002
    assert np.all(m.body_gravcomp[1 : m.body("tool").id + 1] == 1.0)  # the arm holds itself up


def test_friction_is_set_on_every_contact_geom():
    scene = Scene.build(SceneConfig(friction=0.25, obstacles=OBSTACLE_SIZES))
    friction = scene.contact_friction()
    # The pad touches the plate, the tool's box the obstacles; nothing else collides.
    assert friction == dict.fromkeys(("tool", "pad", "plate", "obstacle0", "obstacle1"), 0.25)


def test_an_obstacle_pushes_the_tool_through_its_spring():
    """A tool pressed against an obstacle's edge: the obstacle's handle
    spring (2 kN/m) gives way instead of a rigid wall."""
    scene = Scene.build(SceneConfig(preload=0.0017, obstacles=OBSTACLE_SIZES[:1]))
    sensor = ForceTorqueSensor(scene)
    tip = scene.data.site_xpos[scene.ids["tool_tip"]].copy()
    # The obstacle's near edge 5 mm inside the tool's +x face.
    centre = tip[0] + 0.0215 - 0.005 + OBSTACLE_SIZES[0][0] / 2
    scene.data.mocap_pos[scene.mocap_ids[1]] = [centre, tip[1], scene.plate_origin[2] + 0.0015]
    w = settle(scene, sensor, 1.0)
    push = (
        -scene.model.jnt_stiffness[scene.model.joint("obstacle0_x").id]
        * scene.data.qpos[scene.model.jnt_qposadr[scene.model.joint("obstacle0_x").id]]
    )
    assert push < -1.0, push  # the spring holds the obstacle against the tool
    lateral = np.linalg.norm(w[:2])
    assert lateral == pytest.approx(abs(push), rel=0.35), (w, push)


def test_obstacles_touch_the_tool_but_never_each_other():
    """Two obstacles placed overlapping, one of them on the tool's edge:
    contacts between tool and obstacle only. (When the obstacles collided,
    one loaded against the other sprang back into the tool as the other
    left: a one-tick 44 N jump in `dynamic` at 215.8 s.)"""
    scene = Scene.build(SceneConfig(preload=0.0017, obstacles=OBSTACLE_SIZES))
    tip = scene.data.site_xpos[scene.ids["tool_tip"]].copy()
    for k, (sx, _, _) in enumerate(OBSTACLE_SIZES):  # each near edge 5 mm inside the tool: the second within the first
        centre = [tip[0] + 0.0215 - 0.005 + sx / 2, tip[1], scene.plate_origin[2] + 0.0015]
        scene.data.mocap_pos[scene.mocap_ids[k + 1]] = centre
    m, d = scene.model, scene.data
    settle(scene, ForceTorqueSensor(scene), 0.1)
    names = [{m.geom(c.geom1).name, m.geom(c.geom2).name} for c in d.contact[: d.ncon]]
    assert {"tool", "obstacle0"} in names and {"tool", "obstacle1"} in names, names
    assert {"obstacle0", "obstacle1"} not in names, names


def run_in_contact(controller: str, seconds: float = 5.0) -> np.ndarray:
    """The controller at 50 Hz on the scene (10 physics steps per tick,
    commanded velocities q̇ + q̈c Ts), pressing on the plate from rest."""
    scene = Scene.build(SceneConfig(preload=0.0017))
    sensor = ForceTorqueSensor(scene)
    chain = asmc.Chain.from_urdf(scene.config.urdf, "right_arm_base_link", "tool_tip")
    if controller == "asmc":
        cfg = asmc.AsmcConfig.sawyer()
        cfg["approach.enabled"] = False
        ctl = asmc.Asmc(chain, cfg)
    else:
        ctl = asmc.Admittance(chain, asmc.AdmittanceConfig.paper())
    w = settle(scene, sensor, 0.1)
    p_ref = chain.kinematics(scene.q).pose_vector
    fz = []
    for _ in range(int(seconds / 0.02)):
        qdd, _ = ctl.step(scene.q, scene.qd, w, p_ref)
        command = scene.qd + 0.02 * qdd
        for _ in range(10):
            scene.step(command)
            w = sensor.update()
        fz.append(w[2])
    return np.array(fz)


def test_short_asmc_and_cac_runs_hold_the_reference_force():
    # The ASMC chatters within its band (20): Ts u⁺ W̄z Ks ≈ 0.02·0.06·0.33·8600 ≈ 3.4 N.
    band = 0.02 * 0.06 * 0.33 * 8600.0
    for controller, mean_tol, rms_tol, peak_tol in (("asmc", 1.0, 1.5, 2 * band), ("cac", 0.5, 0.5, 1.5)):
        err = run_in_contact(controller)[-100:] + 15.0  # the last 2 s
        assert abs(err.mean()) < mean_tol, f"{controller}: mean Fz error {err.mean():.3f} N"
        assert np.sqrt((err**2).mean()) < rms_tol, f"{controller}: RMS Fz error {np.sqrt((err**2).mean()):.3f} N"
        assert np.abs(err).max() < peak_tol, f"{controller}: Fz error up to {np.abs(err).max():.2f} N"
