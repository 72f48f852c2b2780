"""`asmc.WrenchPipeline` against MuJoCo: the scene's wrist sensor read raw
(MuJoCo's force and torque sensors at the sensor site, what the flange
exerts on the tool: the load on the sensor is its negative), with the tool's
mass and centre of mass and the sensor's mount taken from MuJoCo's model,
gives what a perfect sensor reads at the tool tip (the scene's own
conversion, `ForceTorqueSensor.raw`, itself checked against the contact).
Also the bindings' errors."""

from __future__ import annotations

import numpy as np
import pytest

import asmc
from asmc.sim import ForceTorqueSensor, Scene, SceneConfig
from asmc.sim.sensor import load_on_sensor as sensor_load
from asmc.sim.sensor import pipeline_for


def mounted(scene: Scene, **extra) -> asmc.WrenchPipeline:
    """A pipeline for the scene's sensor and tool, from MuJoCo's model."""
    return pipeline_for(scene, **extra)


def load_on_sensor(scene: Scene) -> np.ndarray:
    """The raw reading: MuJoCo's flange-on-tool wrench, negated."""
    return sensor_load(scene.data.sensordata)


def tool_rotation(scene: Scene) -> np.ndarray:
    return scene.data.site_xmat[scene.ids["tool_tip"]].reshape(3, 3).copy()


@pytest.mark.parametrize("preload", [-0.05, 0.0017])  # in the air; pressed on the plate
def test_the_pipeline_reads_what_the_tool_tip_feels(preload):
    scene = Scene.build(SceneConfig(preload=preload))
    truth = ForceTorqueSensor(scene)
    pipeline = mounted(scene)
    rng = np.random.default_rng(1)
    for _ in range(20):  # the arm moving: the weight turns in the sensor's axes
        scene.step(rng.normal(0.0, 0.3, scene.dof))
        w = pipeline.compensate(load_on_sensor(scene), tool_rotation(scene))
        np.testing.assert_allclose(w, truth.raw(), atol=1e-9)
    if preload < 0:  # held still in the air: the weight (0.51 N) is all taken off
        for _ in range(500):
            scene.step(np.zeros(scene.dof))
        w = pipeline.compensate(load_on_sensor(scene), tool_rotation(scene))
        assert np.abs(w).max() < 1e-4 and np.linalg.norm(load_on_sensor(scene)[:3]) > 0.4
    else:
        assert w[2] < -5.0  # pressing: Fz < 0


def test_the_bias_is_taken_off_and_can_be_reset():
    scene = Scene.build(SceneConfig(preload=-0.05))
    for _ in range(500):  # still, in the air
        scene.step(np.zeros(scene.dof))
    bias = np.array([0.3, -0.2, 0.5, 0.01, -0.02, 0.005])
    pipeline = mounted(scene, bias=bias)
    w = pipeline.compensate(load_on_sensor(scene) + bias, tool_rotation(scene))
    assert np.abs(w).max() < 1e-4
    pipeline.bias = np.zeros(6)
    # Untared, the bias shows, moved to the tool frame like any reading.
    d = scene.data
    rs, rt = d.site_xmat[scene.ids["ft"]].reshape(3, 3), tool_rotation(scene)
    r, p = rt.T @ rs, rt.T @ (d.site_xpos[scene.ids["ft"]] - d.site_xpos[scene.ids["tool_tip"]])
    f = r @ bias[:3]
    shown = np.concatenate([f, r @ bias[3:] + np.cross(p, f)])
    assert pipeline.compensate(load_on_sensor(scene) + bias, rt) == pytest.approx(shown, abs=1e-4)
    np.testing.assert_array_equal(pipeline.bias, np.zeros(6))


def test_from_base_agrees_with_the_pipeline():
    """The environment's wrench given in the base frame about the tool tip
    (as a Franka or a UR gives one) is the tool-frame wrench rotated."""
    scene = Scene.build(SceneConfig(preload=0.0017))
    scene.step(np.zeros(scene.dof))
    w = ForceTorqueSensor(scene).raw()
    r = tool_rotation(scene)
    tip = scene.data.site_xpos[scene.ids["tool_tip"]].copy()
    base = np.concatenate([r @ w[:3], r @ w[3:]])
    np.testing.assert_allclose(asmc.wrench_from_base(base, tip, r, tip), w, atol=1e-12)
    # About another point: the moment arm is added.
    at = tip + np.array([0.0, 0.0, 0.1])
    moved = np.concatenate([base[:3], base[3:] + np.cross(tip - at, base[:3])])
    np.testing.assert_allclose(asmc.wrench_from_base(moved, at, r, tip), w, atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mount_rotation": 2 * np.eye(3)}, "mount_rotation: not a rotation"),
        ({"mount_rotation": np.diag([1.0, 1.0, -1.0])}, "mount_rotation: not a rotation"),
        ({"mass": -1.0}, "load.mass"),
        ({"com": np.array([0.0, np.nan, 0.0])}, "com"),
        ({"bias": np.zeros(5)}, "bias"),
        ({"cutoff_hz": 40.0}, "cutoff_hz"),
        ({"ts": 0.0}, "ts"),
    ],
)
def test_bad_settings_name_their_field(kwargs, message):
    with pytest.raises(ValueError, match=message):
        asmc.WrenchPipeline(**kwargs)


def test_a_broken_reading_is_a_control_fault():
    p = asmc.WrenchPipeline(cutoff_hz=5.0)
    first = p.update(np.ones(6), np.eye(3))
    with pytest.raises(asmc.ControlFault, match=r"`raw\[3\]` is NaN or infinite; stop the arm"):
        p.update(np.array([1.0, 1.0, 1.0, np.nan, 1.0, 1.0]), np.eye(3))
    with pytest.raises(ValueError, match="base_from_tool: not a rotation"):
        p.update(np.ones(6), np.ones((3, 3)))
    np.testing.assert_array_equal(p.update(np.ones(6), np.eye(3)), first)  # the filter kept its state


def test_a_tare_in_the_air_finds_the_sensors_bias_while_the_arm_moves():
    """MuJoCo's sensor with a bias added: a tare over 25 readings while the
    arm moves in the air gives the bias back (the tool's weight taken off
    at each reading's orientation); re-taring in contact is refused."""
    scene = Scene.build(SceneConfig(preload=-0.05))
    bias = np.array([0.4, -0.3, 1.2, 0.02, -0.01, 0.004])
    pipeline, tare = mounted(scene), asmc.Tare(25)
    found, turn = None, np.array([0.0, 0.0, 0.0, 0.0, 0.15, 0.2, 0.3])  # the wrist turns steadily
    for _ in range(200):  # the servos reach the speed: no acceleration while taring
        scene.step(turn)
    for i in range(25):
        for _ in range(10):
            scene.step(turn)
        found = tare.add(pipeline, load_on_sensor(scene) + bias, tool_rotation(scene))
        assert (found is None) == (i < 24) and tare.count == (i + 1) % 25
    np.testing.assert_allclose(found, bias, atol=2e-3)
    with pytest.raises(ValueError, match="re-taring in contact is refused"):
        pipeline.retare(found, "contact")
    with pytest.raises(ValueError, match='phase: expected "approach" or "contact"'):
        pipeline.retare(found, "lifted")
    pipeline.retare(found, "approach")
    np.testing.assert_array_equal(pipeline.bias, found)
    w = pipeline.compensate(load_on_sensor(scene) + bias, tool_rotation(scene))
    assert np.abs(w).max() < 5e-3
    with pytest.raises(ValueError, match="window"):
        asmc.Tare(0)


def test_a_rotation_reads_the_same_in_any_layout_and_names_its_first_bad_element():
    """A 3 × 3 argument is read from numpy's array struct when it is a plain
    C-contiguous float64 array, through numpy's API otherwise: the same
    values either way, and the same element named when one is not finite
    (the first in row-major order)."""
    c, s = np.cos(0.3), np.sin(0.3)
    r = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    big = np.zeros((6, 6))
    big[::2, ::2] = r

    class Sub(np.ndarray):
        pass

    layouts = {"plain": r, "fortran": np.asfortranarray(r), "strided": big[::2, ::2], "subclass": r.view(Sub)}
    raw = np.array([1.0, -2.0, 3.0, 0.1, -0.2, 0.3])
    out = {name: asmc.WrenchPipeline().update(raw, m) for name, m in layouts.items()}
    for name, w in out.items():
        assert np.array_equal(w, out["plain"]), name
    bad = r.copy()
    bad[2, 0] = bad[1, 2] = np.nan
    for m in (bad, np.asfortranarray(bad)):
        with pytest.raises(ValueError, match=r"base_from_tool\[1, 2\] is NaN"):
            asmc.WrenchPipeline().update(raw, m)
    with pytest.raises(ValueError, match="base_from_tool"):
        asmc.WrenchPipeline().update(raw, np.eye(4))
