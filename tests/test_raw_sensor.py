"""The scene's sensor as a real one reports it (issue 27): raw, in its own
axes, the tool's weight, a bias and a drift in it, and every run reading it
through the wrench pipeline and a tare out of contact (`asmc.sim.runner`).
The raw reading against MuJoCo's, the block filter against the step-by-step
one with a drift, the tare's bias against the bias put in, and the
20° tilted 2.5 kg tool: compensated it presses and tracks, uncompensated it
stops at once."""

from __future__ import annotations

import numpy as np
import pytest

from asmc.sim import ForceTorqueSensor, Scenario, Scene, SceneConfig, run, runner
from asmc.sim.loop import Loop
from asmc.sim.sensor import NANO25_BIAS, SensorConfig, load_on_sensor, pipeline_for


def test_the_raw_reading_is_mujocos_load_with_the_bias_and_its_drift():
    scene = Scene.build(SceneConfig(preload=0.0017))
    drift = np.array([0.0, 0.0, 0.5, 0.0, 0.01, 0.0])
    config = SensorConfig(cutoff_hz=1e6, bias=NANO25_BIAS, drift=tuple(drift))  # (no filter to speak of)
    sensor = ForceTorqueSensor.from_config(scene, config)
    for k in range(1, 51):
        scene.step(np.zeros(scene.dof))
        w = sensor.update()
        expected = load_on_sensor(scene.data.sensordata) + np.array(NANO25_BIAS) + drift * k * 0.002
        np.testing.assert_allclose(w, expected, atol=1e-9)
    # The ground truth stays the tool tip's wrench, whatever the frame.
    np.testing.assert_allclose(sensor.raw(), ForceTorqueSensor(scene).raw())


def test_the_block_filter_gives_the_step_by_step_one_with_a_drift():
    drift = (0.1, -0.2, 0.3, 0.01, 0.0, -0.01)
    config = SensorConfig(bias=NANO25_BIAS, drift=drift)
    a_scene, b_scene = Scene.build(), Scene.build()
    block, step = ForceTorqueSensor.from_config(a_scene, config), ForceTorqueSensor.from_config(b_scene, config)
    sd = np.empty((10, a_scene.model.nsensordata))
    for _ in range(20):
        command = np.full(7, 0.01)
        a_scene.advance(command, np.zeros((10, a_scene.model.nu + 7 * a_scene.model.nmocap)), sd)
        fast = block.update_block(sd)
        for row in sd:
            slow = step.update_block(row[None])
        np.testing.assert_allclose(fast, slow, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("noise", [0.0, 0.05])
def test_the_tare_finds_the_bias_out_of_contact(noise):
    s = Scenario.load("circle", {"sensor.noise": noise})
    parts = s.resolve()
    scene, timeline = s.build()
    sensor = ForceTorqueSensor.from_config(scene, parts.sensor, seed=1)
    ctl = parts.controller.build(scene.arm.chain(), parts.config)
    steps = round(parts.ts / scene.config.timestep)
    q_built = scene.q
    driver = runner._tared_driver(scene, sensor, ctl, Loop(scene, steps, np.zeros(6), parts.loop), timeline)
    error = np.abs(driver.bias - np.array(NANO25_BIAS))
    # 0.05 N per physics step, filtered at 73 Hz and averaged over 25 ticks.
    assert error[:3].max() < (1e-6 if noise == 0 else 0.01), error
    # The scene is put back as built: the run starts as without the tare.
    np.testing.assert_array_equal(scene.q, q_built)
    assert driver.status == "running" and sensor.filtered is None


def test_the_tilted_heavy_tool_presses_through_the_pipeline_and_stops_without_it():
    s = Scenario.load("sensor-tilted-tool")
    scene, _ = s.build()
    # 20° off the vertical, 2.55 kg below the sensor: 25 N of weight in
    # the raw reading, 8.6 N of it across the tool axis.
    tool_z = scene.data.site_xmat[scene.ids["tool_tip"]].reshape(3, 3)[:, 2]
    assert np.degrees(np.arccos(-tool_z[2])) == pytest.approx(19.7, abs=0.2)
    assert scene.model.body_subtreemass[scene.ids["tool"]] == pytest.approx(2.552, abs=1e-3)
    for _ in range(500):  # settled, pressed on the rolled plate
        scene.step(np.zeros(scene.dof))
    raw = load_on_sensor(scene.data.sensordata)
    truth = ForceTorqueSensor(scene).raw()
    assert np.linalg.norm((raw - truth)[:3]) == pytest.approx(25.0, abs=0.1)  # the load: env + weight
    assert pipeline_for(scene).compensate(raw, scene.data.site_xmat[scene.ids["tool_tip"]].reshape(3, 3)) == (
        pytest.approx(truth, abs=1e-3)
    )
    r = run(s)
    m = r.metrics()
    assert r.faults == []
    assert abs(m["fz_mean"] - m["true_fz_mean"]) < 0.05  # read = true: compensated
    assert m["true_fz_mean"] == pytest.approx(-15.0, abs=1.0)
    assert m["tracking_rms"] < 0.002
    bare = run(Scenario.load("sensor-tilted-tool-uncompensated"))
    assert len(bare.faults) == 1 and "t = 0.00 s: Fz = 11." in bare.faults[0] and "pulls the tool" in bare.faults[0]
