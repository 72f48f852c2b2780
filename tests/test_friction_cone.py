"""MuJoCo's friction cone and the contacts' time constant as scene options
(`scene.friction_cone`, `scene.contact_timeconst`, docs/friction-cone.md):
they reach the model, a bad value is refused by name, and what they change
on the circle is what the page says — under the pyramidal cone (MuJoCo's
default, every shipped result) the sliding friction snaps to the cone's
edge directions and its magnitude swings with the direction; under the
elliptic cone it is Coulomb's, μ f_n in every direction; the elliptic
cone's default contact is softer than the pyramid's; and the circle's
force error falls as the contact's time constant grows."""

from __future__ import annotations

import re

import mujoco
import numpy as np
import pytest

from asmc.sim import Scenario, Scene, SceneConfig, run
from asmc.sim.scenario import ScenarioError
from asmc.sim.sensor import ForceTorqueSensor


def test_the_cone_reaches_the_model_and_pyramidal_stays_the_default():
    assert SceneConfig().friction_cone == "pyramidal"
    for cone, expected in (
        ("pyramidal", mujoco.mjtCone.mjCONE_PYRAMIDAL),
        ("elliptic", mujoco.mjtCone.mjCONE_ELLIPTIC),
    ):
        scene = Scene.build(SceneConfig(friction_cone=cone))
        assert scene.model.opt.cone == expected
        scene.close()


def test_a_bad_cone_is_refused_by_name():
    with pytest.raises(ValueError, match=re.escape("scene.friction_cone: expected one of")):
        SceneConfig(friction_cone="round")
    with pytest.raises(ScenarioError, match=re.escape("scene.friction_cone")):
        Scenario.load("circle", {"scene.friction_cone": "round"})


def sliding_friction(cone: str) -> tuple[np.ndarray, np.ndarray]:
    """The circle's true contact wrench while it slides (after 4 s, one
    revolution and a half): the friction's ratio to the normal force, and
    its direction's distance from the nearest tool axis, degrees."""
    r = run(Scenario.load("circle", {"duration": 15.0, "scene.friction_cone": cone}))
    f = r.traces.true_wrench[r.traces.t >= 4.0]
    ratio = np.hypot(f[:, 0], f[:, 1]) / np.abs(f[:, 2])
    angle = np.degrees(np.arctan2(f[:, 1], f[:, 0]))
    return ratio, np.abs((angle + 45.0) % 90.0 - 45.0)


def test_on_the_circle_the_pyramid_snaps_friction_to_its_edges_and_the_ellipse_does_not():
    # Measured (MuJoCo 4.2): pyramidal 93 % of ticks within 10° of an axis
    # (median 0.4°), μ_eff 0.24–0.30; elliptic 23 % (uniform directions:
    # 22 %), μ_eff 0.297–0.303, the scene's μ = 0.3.
    ratio, off_axis = sliding_friction("pyramidal")
    assert (off_axis < 10.0).mean() > 0.8
    assert np.percentile(ratio, 5) < 0.27 and np.percentile(ratio, 95) == pytest.approx(0.3, abs=0.01)
    ratio, off_axis = sliding_friction("elliptic")
    assert (off_axis < 10.0).mean() < 0.35
    assert np.percentile(ratio, 5) == pytest.approx(0.3, abs=0.01)
    assert np.percentile(ratio, 95) == pytest.approx(0.3, abs=0.01)


def test_the_contact_time_constant_reaches_every_geom_and_a_bad_one_is_refused():
    assert SceneConfig().contact_timeconst == 0.02  # MuJoCo's own default: every shipped result
    scene = Scene.build(SceneConfig(contact_timeconst=0.03))
    assert np.all(scene.model.geom_solref == [0.03, 1.0])
    scene.close()
    for bad in (0.003, float("nan"), float("inf"), "soft", True):  # under two 2 ms steps MuJoCo would clamp it
        with pytest.raises(ValueError, match=re.escape("scene.contact_timeconst: expected at least two physics")):
            SceneConfig(contact_timeconst=bad)
    with pytest.raises(ScenarioError, match=re.escape("scene.contact_timeconst")):
        Scenario.load("circle", {"scene.contact_timeconst": "soft"})


def normal_stiffness(**scene) -> float:
    """dFz/dz at the tool, N/m: the plate's spring in series with the
    contact (as tests/test_sim_scene.py measures the plate)."""
    preloads = (0.0012, 0.0017, 0.0022)
    forces = []
    for preload in preloads:
        s = Scene.build(SceneConfig(preload=preload, **scene))
        sensor = ForceTorqueSensor(s)
        for _ in range(500):  # 1 s, the servos holding home
            s.step(np.zeros(7))
            w = sensor.update()
        forces.append(w[2])
        s.close()
    return -float(np.polyfit(preloads, forces, 1)[0])


def test_the_elliptic_cones_default_contact_is_softer_and_a_shorter_time_constant_makes_up_for_it():
    # Measured (MuJoCo 4.2), the plate's spring 8.6 kN/m: pyramidal 8.33
    # kN/m through the contact; elliptic 7.34, and 8.31 at 5 ms.
    pyramid = normal_stiffness(friction_cone="pyramidal")
    ellipse = normal_stiffness(friction_cone="elliptic")
    assert 8100 < pyramid < 8600 and 7000 < ellipse < 7700
    assert normal_stiffness(friction_cone="elliptic", contact_timeconst=0.005) == pytest.approx(pyramid, rel=0.02)


def test_the_circles_force_error_falls_as_the_contacts_time_constant_grows():
    # Measured (60 s, MuJoCo 4.2): 3.57 N at 10 ms, 1.87 N at 20 ms (as
    # shipped), 1.45 N at 30 ms; the 20 s runs here 3.68, 1.81, 1.50 N.
    rms = []
    for tc in (0.01, 0.02, 0.03):
        r = run(Scenario.load("circle", {"duration": 20.0, "scene.contact_timeconst": tc}))
        keep = (r.traces.t >= 5.0) & r.traces.contact
        rms.append(float(np.sqrt(np.mean((r.traces.wrench[keep, 2] - r.limits.fz_ref) ** 2))))
    assert rms[0] > 1.5 * rms[1] and rms[1] > 1.1 * rms[2], rms
