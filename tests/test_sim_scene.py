"""The MuJoCo scene: at rest in contact the converted sensor force equals the
plate spring's force, with the library's sign (environment on tool, z into
the surface: Fz < 0 when pressing)."""

from __future__ import annotations

import numpy as np

from asmc.sim import ForceTorqueSensor, Scene, SceneConfig


def settle(scene: Scene, sensor: ForceTorqueSensor, seconds: float) -> np.ndarray:
    w = np.zeros(6)
    for _ in range(int(seconds / scene.config.timestep)):
        scene.step(np.zeros(7))
        w = sensor.update()
    return w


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


def test_noise_is_seeded():
    a = ForceTorqueSensor(Scene.build(), noise=0.5, seed=4)
    b = ForceTorqueSensor(Scene.build(), noise=0.5, seed=4)
    assert np.array_equal(a.update(), b.update())


def run_in_contact(controller: str, seconds: float = 5.0) -> np.ndarray:
    """The controller at 50 Hz on the scene (10 physics steps per tick,
    commanded velocities q̇ + q̈c Ts), pressing on the plate from rest."""
    import asmc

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


def test_on_the_circle_asmc_tracks_and_cac_yields_to_friction():
    """The paper's §7.2 finding on the scene: the ASMC tracks the 80 mm
    circle closely, the admittance controller treats friction as a soft
    obstacle and lags. Both keep pressing; on this scene the ASMC's mean
    force drops about 2 N while the tool slides (−13.1 N, σ 3.5 N, against
    −15.0 N for the CAC) — measured, not yet explained."""
    from asmc.sim import run

    metrics = {}
    for controller in ("asmc", "cac"):
        result = run(controller, seconds=10.0)
        assert result.faults == []
        keep = result.t >= 1.0
        tolerance = {"asmc": 2.5, "cac": 1.0}[controller]
        assert abs(result.wrench[keep, 2].mean() + 15.0) < tolerance, controller
        metrics[controller] = result.metrics()
    assert metrics["asmc"]["tracking_rms"] < 0.003, metrics["asmc"]
    assert metrics["cac"]["tracking_rms"] > 3 * metrics["asmc"]["tracking_rms"], metrics
    assert metrics["asmc"]["max_abs_fx"] < 20.0 and metrics["asmc"]["max_abs_fy"] < 20.0


def test_a_recorded_sim_run_reads_back(tmp_path):
    import json

    from mcap.reader import make_reader

    from asmc.sim import run

    path = tmp_path / "circle.mcap"
    result = run("asmc", seconds=1.0, record=str(path))
    with path.open("rb") as f:
        topics = [c.topic for _, c, _ in make_reader(f).iter_messages()]
    assert topics.count("/wrench") == len(result.t) == 50
    assert topics.count("/tf") == 50
    json.dumps(result.metrics())  # metrics are plain JSON
