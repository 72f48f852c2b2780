"""`asmc.Driver`, the driver's tick from Python: the same commands as its
parts called by hand (`Asmc.step`, `WrenchPipeline.update`,
`VelocityCommand.update`), the arm pressing in MuJoCo through the raw
reading of its wrist sensor (tool weight and a bias in it, the bias tared
away at the start), the stops (stale streams, NaN) ramping to rest without
raising, the tare refused in contact, and the errors naming their argument."""

from __future__ import annotations

import numpy as np
import pytest

import asmc
from asmc.sim import ForceTorqueSensor, Scene, SceneConfig
from asmc.sim.sensor import load_on_sensor, pipeline_for

SAWYER = "urdf/sawyer.urdf"
BIAS = np.array([0.8, -0.5, 1.6, 0.02, -0.015, 0.004])  # a Nano25's few % of span, N and N·m


@pytest.fixture(scope="module")
def chain() -> asmc.Chain:
    return asmc.Chain.from_urdf(SAWYER, "right_arm_base_link", "tool_tip")


def command(chain: asmc.Chain, amax: float = 8.0) -> asmc.VelocityCommand:
    return asmc.VelocityCommand(chain, 0.02, max_acceleration=amax)


def test_the_driver_gives_what_its_parts_give_by_hand(chain):
    config = asmc.AsmcConfig.sawyer()
    q0 = np.array(config["posture.q0"])
    kw = dict(
        mount_rotation=np.eye(3),
        mount_translation=np.array([0.0, 0.0, -0.06]),
        mass=0.3,
        com=np.array([0.0, 0.01, 0.03]),
    )
    pipeline = asmc.WrenchPipeline(bias=BIAS, cutoff_hz=8.0, **kw)
    ctl, cmd = asmc.Asmc(chain, config), command(chain)
    filtered = asmc.WrenchPipeline(bias=BIAS, cutoff_hz=8.0, **kw)
    driver = asmc.Driver(asmc.Asmc(chain, config), command(chain), filtered)
    rng = np.random.default_rng(3)
    pose = chain.kinematics(q0).pose_vector
    for tick in range(100):
        q = q0 + rng.normal(0.0, 0.01, 7)
        qd = rng.normal(0.0, 0.05, 7)
        # The raw reading of a tool pressing 10–16 N, its weight and the bias.
        rotation = chain.kinematics(q).rotation
        raw = pipeline.weight(rotation) + BIAS + np.array([0.1, -0.1, -13.0 + 3 * np.sin(tick / 7), 0.0, 0.0, 0.0])
        wrench = pipeline.update(raw, rotation)
        qdd, by_hand = ctl.step(q, qd, wrench, pose)
        expected = cmd.update(qdd)
        got, diag = driver.tick(q, qd, raw, pose, state_age=0.004, wrench_age=0.001)
        assert driver.status == "running"
        np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(diag.wrench, wrench, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(diag.qdd, by_hand.qdd, rtol=1e-12, atol=1e-15)
        assert diag.phase == by_hand.phase
    assert driver.phase == "contact"


def test_the_driver_presses_in_mujoco_through_the_raw_sensor():
    scene = Scene.build(SceneConfig(preload=-0.003))  # 3 mm above the plate
    truth = ForceTorqueSensor(scene)
    chain = scene.arm.chain()
    pipeline = pipeline_for(scene)  # the tool's mass, centre of mass and mount; no bias known
    config = asmc.AsmcConfig.sawyer()
    ctl = asmc.Asmc(chain, config)
    driver = asmc.Driver(ctl, command(chain), pipeline, tare_ticks=25)
    steps = round(ctl.ts / scene.config.timestep)
    for _ in range(250):  # settle, servos holding
        scene.step(np.zeros(scene.dof))
    hold = chain.kinematics(scene.q).pose_vector
    off, fz = [], []
    for tick in range(250):
        raw = load_on_sensor(scene.data.sensordata) + BIAS
        qd_command, diag = driver.tick(scene.q, scene.qd, raw, hold)
        if tick < 25:  # the tare's 25 readings (its status: what the next tick does)
            assert driver.status == ("taring" if tick < 24 else "running") and diag is None
            np.testing.assert_array_equal(qd_command, np.zeros(7))
        else:
            assert driver.status == "running", driver.stop_reason
            off.append(np.abs(diag.wrench - truth.raw()).max())
            fz.append(truth.raw()[2])
        for _ in range(steps):
            scene.step(qd_command)
    # The tare found the bias; the controller read the tool tip's wrench.
    np.testing.assert_allclose(driver.bias, BIAS, atol=1e-4)
    assert max(off) < 1e-3
    assert np.mean(fz[-50:]) == pytest.approx(config["targets.fz_ref"], abs=0.5)
    # Untared, the 1.6 N bias along z would pass for contact in the air.
    bare = asmc.Driver(asmc.Asmc(chain, config), command(chain), pipeline_for(scene))
    assert bare.compensate(BIAS + load_on_sensor(scene.data.sensordata), scene.q)[2] == pytest.approx(
        truth.raw()[2] + 1.6, abs=0.05
    )


def pressing(chain, amax=0.2):
    """A driver pressing on a spring surface (the double integrator of the
    Rust tests, in a few lines), and the closure that runs one tick."""
    config = asmc.AsmcConfig.sawyer()
    q = np.array(config["posture.q0"])
    driver = asmc.Driver(asmc.Asmc(chain, config), command(chain, amax))
    state = {"q": q, "qd": np.zeros(7)}
    height = chain.kinematics(q).position[2] - 0.01
    hold = chain.kinematics(q).pose_vector
    hold[0] += 0.02

    def tick(**spoil):
        k = chain.kinematics(state["q"])
        depth = max(height - k.position[2], 0.0)
        wrench = k.rotation.T @ np.array([0.0, 0.0, 8600.0 * depth])
        args = dict(q=state["q"], qd=state["qd"], wrench=np.concatenate([wrench, np.zeros(3)]), reference=hold)
        args.update(spoil)
        out, diag = driver.tick(**args)
        state["qd"] = out
        state["q"] = state["q"] + out * 0.02
        return out, diag

    for _ in range(150):
        tick()
    assert driver.status == "running" and driver.phase == "contact"
    return driver, tick


@pytest.mark.parametrize(
    "spoil, reason",
    [
        (dict(state_age=0.5), "joint state is 0.5 s old"),
        (dict(wrench_age=-0.001), "wrench is -0.001 s old"),
        (dict(wrench_age=float("nan")), "wrench is NaN s old"),
        (dict(qd=np.full(7, np.nan)), "`qd[0]` is NaN"),
        (dict(wrench=np.array([0.0, 0.0, np.inf, 0.0, 0.0, 0.0])), "`wrench[2]` is NaN or infinite"),
    ],
)
def test_a_bad_reading_ramps_the_arm_to_rest_without_raising(chain, spoil, reason):
    driver, tick = pressing(chain)
    before = driver.command.copy()
    assert np.abs(before).max() > 0.01
    statuses, prev = [], before
    for _ in range(40):
        out, diag = tick(**spoil)
        assert diag is None and np.isfinite(out).all()
        assert np.abs(out - prev).max() <= 0.2 * 0.02 * (1 + 1e-9)  # within the acceleration limit
        statuses.append(driver.status)
        prev = out
    assert statuses[0] == "stopping" and statuses[-1] == "stopped"
    np.testing.assert_array_equal(driver.command, np.zeros(7))
    assert reason in driver.stop_reason
    # Stopped, good readings do not restart it; restart does.
    tick()
    assert driver.status == "stopped"
    driver.restart()
    tick()
    assert driver.status == "running" and driver.phase == "approach"


def test_a_restart_waits_for_rest_and_a_tare_for_the_approach(chain):
    driver, tick = pressing(chain)
    with pytest.raises(ValueError, match="in contact is refused"):
        driver.tare(10)
    driver.stop()
    tick()
    assert driver.status == "stopping"
    with pytest.raises(ValueError, match="not at rest yet after: stop requested"):
        driver.restart()


def test_a_base_frame_wrench_is_moved_to_the_tool(chain):
    config = asmc.AsmcConfig.sawyer()
    q = np.array(config["posture.q0"])
    k = chain.kinematics(q)
    driver = asmc.Driver(asmc.Asmc(chain, config), command(chain))
    # 12 N along the tool axis (into the tool), given in the base frame
    # about a point 0.1 m up the tool: a Franka's O_F_ext_hat_K.
    f_tool = np.array([0.5, -0.3, -12.0])
    at = k.position - 0.1 * k.rotation[:, 2]
    f = k.rotation @ f_tool
    torque_at = np.cross(k.position - at, f)
    _, diag = driver.tick(q, np.zeros(7), np.concatenate([f, torque_at]), k.pose_vector, wrench_at=at)
    np.testing.assert_allclose(diag.wrench, np.concatenate([f_tool, np.zeros(3)]), atol=1e-12)


def test_the_drivers_errors_name_the_argument(chain):
    config = asmc.AsmcConfig.sawyer()
    ctl = asmc.Asmc(chain, config)
    with pytest.raises(ValueError, match=r"controller: expected an asmc\.Asmc or an asmc\.Admittance"):
        asmc.Driver(config, command(chain))
    ur5e = asmc.Chain.from_urdf("urdf/ur5e.urdf", "base", "tool_tip")
    with pytest.raises(ValueError, match="command: a velocity command for 6 joints, but the controller has 7"):
        asmc.Driver(ctl, command(ur5e))
    with pytest.raises(ValueError, match="max_state_age"):
        asmc.Driver(ctl, command(chain), max_state_age=0.0)
    with pytest.raises(ValueError, match=r"load\.mass"):
        asmc.WrenchPipeline(mass=-0.1)
    with pytest.raises(ValueError, match="mount_rotation: not a rotation"):
        asmc.WrenchPipeline(mount_rotation=np.diag([1.0, 1.0, -1.0]))
    driver = asmc.Driver(ctl, command(chain))
    q = np.array(config["posture.q0"])
    with pytest.raises(ValueError, match="q"):
        driver.tick(q[:6], np.zeros(7), np.zeros(6), np.zeros(6))
    with pytest.raises(ValueError, match="wrench_at"):
        driver.tick(q, np.zeros(7), np.zeros(6), np.zeros(6), wrench_at=np.zeros(2))
    # The admittance controller drives too (its phase is always contact).
    cac = asmc.Driver(asmc.Admittance(chain, asmc.AdmittanceConfig.paper()), command(chain))
    out, diag = cac.tick(q, np.zeros(7), np.array([0.0, 0.0, -14.0, 0.0, 0.0, 0.0]), chain.kinematics(q).pose_vector)
    assert diag is not None and cac.phase == "contact" and np.isfinite(out).all()
