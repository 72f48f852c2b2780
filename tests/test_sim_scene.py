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
