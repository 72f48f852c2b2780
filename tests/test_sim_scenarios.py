"""Scenarios as data, their events, closed-loop runs and the `asmc-sim`
command line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import asmc
from asmc.sim import Scene, SceneConfig, run, runner
from asmc.sim.events import EventError, Timeline, quaternion, rotate
from asmc.sim.scenario import SCENARIOS, Scenario, ScenarioError, names, parse_value

#: Scenarios that show a stop on their first tick, and why.
STOPPED_AT_ONCE = {"sensor-tilted-tool-uncompensated": "pulls the tool"}

#: Every experiment in the table of the paper's experiments has a file.
PAPER = {"6.2 A", "6.2 B", "6.3", "6.4", "6.5", "7.2", "7.3", "7.4"}


def test_every_shipped_scenario_loads_and_every_experiment_has_one():
    found = set()
    for name in names():
        s = Scenario.load(name)
        # A paper section on the paper's arm; none on a fault, a study of the
        # sensor's reading (`sensor-*`) or another arm (not the paper's experiment).
        ours = name.startswith(("fault-", "sensor-"))
        assert s.description and bool(s.paper) == (s.robot == "sawyer" and not ours), name
        s.controller_config()  # builds
        found.add(s.paper)
    assert found >= PAPER, PAPER - found
    assert len(names()) == len(list(SCENARIOS.glob("*.toml")))


def test_the_readme_lists_every_shipped_scenario():
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    missing = [n for n in names() if f"| `{n}` |" not in readme]
    assert missing == [], f"README's scenario table lacks {missing}"


@pytest.mark.parametrize("name", names())
def test_every_scenario_runs_a_short_while(name):
    result = run(Scenario.load(name, {"duration": 0.4}))
    if name in STOPPED_AT_ONCE:  # what it shows (tests/test_raw_sensor.py)
        assert len(result.faults) == 1 and STOPPED_AT_ONCE[name] in result.faults[0]
        return
    assert result.faults == [], result.faults
    assert len(result.traces.t) == 20


def test_paper_series_differ_only_where_they_should():
    six_three = [Scenario.load(f"initial-gain-{g}") for g in ("0.069", "0.165", "0.225")]
    assert [s.controller_config()["weights"][3] for s in six_three] == [0.069, 0.165, 0.225]
    assert all(s.obstacle == six_three[0].obstacle for s in six_three)
    je = {s: Scenario.load(s).controller_config()["jacobian_error"] for s in names() if "jacobian" in s}
    assert je == {
        "jacobian-error-asmc-0": 0.0,
        "jacobian-error-asmc-4": 0.04,
        "jacobian-error-asmc-15": 0.15,
        "jacobian-error-cac-0": 0.0,
        "jacobian-error-cac-4": 0.04,
        "jacobian-error-cac-5": 0.05,
    }
    assert Scenario.load("tilt-cac").controller_config()["ignore_lateral_forces"] is True
    fsg = Scenario.load("fsg").controller_config()["gain_modes"]
    assert [g["mode"] for g in fsg] == ["adaptive"] * 3 + ["fixed"] * 2


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"speed": 3}, "unknown key `speed`"),
        ({"controller": "pid"}, "controller: expected one of"),
        ({"duration": -1.0}, "duration: must be > 0"),
        ({"duration": "long"}, "duration: expected a finite number"),
        ({"seed": 1.5}, "seed: expected an integer"),
        ({"config.tracking.kv": -4.0}, "config.tracking.kv"),
        ({"config.nope": 1.0}, "config.nope"),
        ({"config.preset": "fast"}, "config.preset"),
        ({"scene.friction": -0.1}, "scene.friction: must be ≥ 0"),
        ({"scene.timestep": 0.003}, "scene.timestep: 0.003 s must divide the controller period 0.02 s"),
        ({"scene.gravity": 1.0}, "scene.gravity: unknown key"),
        ({"scene.plate_size": [0.4, 0.4]}, "scene.plate_size: expected 3 finite numbers"),
        ({"scene.tilt_compliance": "soft"}, "scene.tilt_compliance: expected one of"),
        ({"sensor.cutoff_hz": 0.0}, "sensor.cutoff_hz: must be > 0"),
        ({"sensor.bias": [1, 2]}, "sensor.bias: expected 6 finite numbers"),
        ({"sensor.gain": 2.0}, "sensor.gain: unknown key"),
        ({"reference.path": "square"}, "reference.path: expected one of"),
        ({"plate": [{"t": 1.0, "height": 0.1}]}, "plate[0]: unknown key `height`"),
        ({"plate": [{"z": 0.1}]}, "plate[0]: needs a time `t`"),
        ({"plate": [{"t": 2.0}, {"t": 1.0}]}, "plate[1].t: keyframes must be in time order"),
        ({"plate": [{"t": 1.0, "stiffness": 0.0}]}, "plate[0].stiffness: must be > 0"),
        ({"plate": [{"t": 1.0, "z": "up"}]}, "plate[0].z: expected a finite number"),
        ({"plate": [{"t": 1.0}, {"t": 1.1, "z": 0.01}]}, "plate[1].z: 0.1 m/s between t = 1 and 1.1 s; at most 0.05"),
        ({"plate": [{"t": 1.0}, {"t": 1.0, "roll": 0.1}]}, "plate[1].roll: a jump"),
        ({"obstacle": [{"size": [0.1, 0.1]}]}, "obstacle[0].size: expected 3 finite numbers"),
        ({"obstacle": [{"path": []}]}, "obstacle[0].size: expected 3 finite numbers, got None"),
        ({"obstacle": [3]}, "obstacle[0]: expected a table"),
        ({"obstacle": [{"size": [0.1, 0.1, -0.01]}]}, "obstacle[0].size: edge lengths must be > 0"),
        (
            {"obstacle": [{"size": [0.1, 0.1, 0.01], "path": [{"t": 0, "z": 1}]}]},
            "obstacle[0].path[0]: unknown key `z`",
        ),
        ({"extends": "circle"}, "--set extends"),
    ],
)
def test_bad_scenarios_are_rejected_naming_the_key(override, message):
    with pytest.raises(ScenarioError) as e:
        Scenario.load("circle", override)
    assert message in str(e.value), str(e.value)


def test_scenario_files_are_checked_too(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('controller = "asmc"\n[scene]\nfriction = "high"\n')
    with pytest.raises(ScenarioError, match=r"scene.friction: expected a finite number"):
        Scenario.load(bad)
    loop_a, loop_b = tmp_path / "a.toml", tmp_path / "b.toml"
    loop_a.write_text('extends = "b"\n')
    loop_b.write_text('extends = "a"\n')
    with pytest.raises(ScenarioError, match="cycle"):
        Scenario.load(loop_a)
    (tmp_path / "broken.toml").write_text("duration = = 3\n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        Scenario.load(tmp_path / "broken.toml")
    with pytest.raises(ScenarioError, match="no scenario named 'nope'"):
        Scenario.load("nope")


def test_a_new_experiment_is_a_file(tmp_path):
    """No code: a file of one's own extending a shipped one, with events."""
    f = tmp_path / "mine.toml"
    f.write_text('extends = "circle"\ndescription = "mine"\nduration = 2.0\n[[plate]]\nt = 1.0\nz = 0.001\n')
    s = Scenario.load(f)
    assert (s.name, s.duration, s.plate) == ("mine", 2.0, [{"t": 1.0, "z": 0.001}])
    assert s.config == Scenario.load("circle").config
    assert run(s).faults == []


def test_set_values_parse_as_toml():
    assert parse_value("3") == 3 and parse_value("0.5") == 0.5 and parse_value("true") is True
    assert parse_value("[1, 2.5]") == [1, 2.5] and parse_value('"x"') == "x" and parse_value("circle") == "circle"


def test_a_cac_scenario_does_not_inherit_the_asmc_config():
    s = Scenario.load("compare-cac")
    assert s.controller == "cac" and s.config == {"preset": "paper"}
    assert s.obstacle == Scenario.load("compare-asmc").obstacle


def test_keyframes_interpolate_linearly_hold_at_the_ends_and_step_presence():
    scene = Scene.build(SceneConfig(obstacles=((0.1, 0.2, 0.01),)))
    tl = Timeline(
        scene,
        plate=[{"t": 1.0, "z": 0.0}, {"t": 3.0, "z": 0.002, "stiffness": 2000.0}],
        obstacles=[[{"t": 0.0, "x": 0.1, "present": False}, {"t": 2.0, "x": 0.3, "present": True}]],
    )
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    pos, quat = tl.poses(t)
    dz = pos[:, 0, 2] - scene.plate_origin[2]
    assert dz == pytest.approx([0.0, 0.0, 0.001, 0.002, 0.002])
    normal, tilt = tl.stiffness(t)
    assert normal == pytest.approx([8600, 8600, 5300, 2000, 2000]) and tilt == pytest.approx([27.0] * 5)
    assert tl.varies_stiffness
    # Out (parked far below) until 2 s; in, at x = 0.3 of the plate frame, from then on.
    assert np.all(pos[:2, 1, 2] < -1.0) and np.all(pos[2:, 1, 2] > -1.0)
    assert pos[3, 1, 0] - pos[3, 0, 0] == pytest.approx(0.3)
    assert np.allclose(np.linalg.norm(quat, axis=-1), 1.0, rtol=0, atol=1e-12)


def test_poses_shared_by_steps_at_rest_are_the_floats_of_each_step_alone():
    """`Timeline.poses` computes a run of steps whose channels hold still
    once: bit for bit what each step gives alone, over the ramps and holds
    of `dynamic` (plate moved, tilted, lifted; obstacles in and out)."""
    s = Scenario.load("dynamic")
    _, tl = s.build()
    for t0 in (0.0, 24.5, 32.5, 59.5, 174.5):  # at rest; the ends of a plate ramp, a slide, a tilt; one turned in
        t = t0 + 0.002 * np.arange(600)
        pos, quat = tl.poses(t)
        alone = [tl.poses(t[i : i + 1]) for i in range(len(t))]
        for got, each in ((pos, np.concatenate([a[0] for a in alone])), (quat, np.concatenate([a[1] for a in alone]))):
            assert np.array_equal(got, each) and np.array_equal(np.signbit(got), np.signbit(each)), t0


def test_by_runs_computes_each_run_of_held_steps_once_and_tells_minus_zero_from_zero():
    """`by_runs` gives what `f` gives step by step, every float: runs of
    equal inputs are computed once (fewer steps reach `f`), nested inputs
    and outputs keep their structure, and −0.0 after 0.0 is a new step
    (1/x tells them apart)."""
    from asmc.sim.events import by_runs

    seen = []

    def f(a, parts):
        seen.append(len(a))
        return 1.0 / a, {"sum": parts["x"] + a[:, None], "list": [parts["y"] * 2.0]}

    a = np.array([1.0, 1.0, 1.0, 0.0, -0.0, -0.0, 2.0, 2.0])
    parts = {"x": np.tile([[0.5, -1.0, 3.0]], (8, 1)), "y": np.array([4.0, 4.0, 4.0, 4.0, 4.0, 5.0, 5.0, 5.0])}
    with np.errstate(divide="ignore"):
        inverse, rest = by_runs(f, a, parts)
        expect_inverse, expect_rest = f(a, parts)
    assert seen == [5, 8]  # runs: 1.0, 0.0, −0.0 (y 4), −0.0 (y 5), 2.0
    assert inverse.tobytes() == expect_inverse.tobytes() and list(inverse[3:5]) == [np.inf, -np.inf]
    assert rest["sum"].tobytes() == expect_rest["sum"].tobytes()
    assert rest["list"][0].tobytes() == expect_rest["list"][0].tobytes() and isinstance(rest["list"], list)
    seen.clear()
    by_runs(f, np.arange(1.0, 5.0), {"x": np.zeros((4, 3)), "y": np.zeros(4)})
    assert seen == [4]  # every step new: `f` sees them all at once
    inverse, rest = by_runs(f, np.empty(0), {"x": np.empty((0, 3)), "y": np.empty(0)})
    assert inverse.shape == (0,) and rest["sum"].shape == (0, 3)  # no steps


def test_block_times_count_each_block_from_its_own_start():
    """The runner computes the scene's controls for many ticks at once, with
    each step's time as it was rounded when each block of
    `TIME_BLOCK_TICKS` ticks was computed alone: start · ts + k · dt."""
    from asmc.sim.runner import TIME_BLOCK_TICKS, block_times

    ts, dt, steps = 0.02, 0.002, 10
    first, ticks = 2 * TIME_BLOCK_TICKS, 2 * TIME_BLOCK_TICKS + 37  # a partial block at the end
    each = []
    for start in range(first, first + ticks, TIME_BLOCK_TICKS):
        n = min(TIME_BLOCK_TICKS, first + ticks - start)
        each.append(start * ts + dt * np.arange(n * steps))
    assert np.array_equal(block_times(first, ticks, ts, steps, dt), np.concatenate(each))
    assert len(block_times(first, ticks, ts, steps, dt)) == ticks * steps


@pytest.mark.parametrize(
    "spec",
    [
        {"path": "circle", "start": 1.0, "radius": 0.08, "period": 10.0},
        {"path": "line", "start": 0.5, "velocity": [0.01, -0.02]},
        {"path": "hold", "start": 0.0},
    ],
)
def test_a_reference_path_at_many_times_is_each_time_alone(spec):
    from asmc.sim.runner import reference_path

    p0 = np.array([0.6, -0.1, 0.05, 3.1, 0.02, -1.2])
    path = reference_path(spec, p0)
    t = 0.02 * np.arange(700)
    rows = path(t)
    assert rows.shape == (700, 6)
    assert np.array_equal(rows, np.array([path(float(x)) for x in t]))
    assert path(0.0).shape == (6,)


def _chain_ending_in_rpy(rpy):
    """A 7-joint chain (all axes z, zero offsets) whose tool is a fixed joint
    `<origin rpy=…>`: at q = 0 its rotation is URDF's rpy, as asmc's URDF
    loader composes it."""
    links = "".join(f'<link name="l{i}"/>' for i in range(9))
    joints = "".join(
        f'<joint name="j{i}" type="revolute"><parent link="l{i}"/><child link="l{i + 1}"/>'
        '<axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>'
        for i in range(7)
    )
    origin = " ".join(map(str, rpy))
    tool = f'<joint name="tool" type="fixed"><parent link="l7"/><child link="l8"/><origin rpy="{origin}"/></joint>'
    return asmc.Chain.from_urdf_string(f'<robot name="r">{links}{joints}{tool}</robot>', "l0", "l8")


def test_plate_tilt_and_obstacle_yaw_follow_the_urdf_rpy_convention():
    """Scene angles (plate roll/pitch, obstacle yaw) are URDF's `rpy`, the
    convention of scene and robot files: R = Rz(yaw) Ry(pitch) Rx(roll),
    checked against asmc's URDF loader and MuJoCo. They are not the
    controller's pose angles α, β, γ (R = Rx(α) Ry(β) Rz(γ), eq. 4)."""
    rpy = (0.1, -0.2, 0.3)
    q = quaternion(*(np.array(v) for v in rpy))
    c, s = np.cos, np.sin
    rx = np.array([[1, 0, 0], [0, c(0.1), -s(0.1)], [0, s(0.1), c(0.1)]])
    ry = np.array([[c(-0.2), 0, s(-0.2)], [0, 1, 0], [-s(-0.2), 0, c(-0.2)]])
    rz = np.array([[c(0.3), -s(0.3), 0], [s(0.3), c(0.3), 0], [0, 0, 1]])
    v = np.array([0.3, -0.5, 0.7])
    assert rotate(q, v) == pytest.approx(rz @ ry @ rx @ v, rel=0, abs=1e-12)
    import mujoco

    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, q)
    kin = _chain_ending_in_rpy(rpy).kinematics(np.zeros(7))
    np.testing.assert_allclose(m.reshape(3, 3), kin.rotation, rtol=0, atol=1e-12)
    # The controller's angles of the same rotation are others.
    assert np.max(np.abs(kin.rpy - rpy)) > 0.01


def test_bad_keyframes_name_the_entry():
    scene = Scene.build(SceneConfig())
    with pytest.raises(EventError, match=r"obstacles: 1 paths for 0 obstacles"):
        Timeline(scene, obstacles=[[]])


@pytest.mark.parametrize(
    ("key", "rise"),
    [
        ({"z": 0.002}, 0.002),  # lifted 2 mm: the tool rises with the plate
        ({"stiffness": 4300.0}, 15 / 8600 - 15 / 4300),  # softened: it sinks 1.7 mm deeper at 15 N
        ({"z": 0.002, "stiffness": 4300.0}, 0.002 + 15 / 8600 - 15 / 4300),
    ],
    ids=["lifted", "softened", "both"],
)
def test_the_plate_moves_and_softens_as_scripted(key, rise):
    s = Scenario.load(
        "circle",
        {"duration": 3.0, "reference.path": "hold", "plate": [{"t": 1.0}, {"t": 2.0, **key}]},
    )
    result = run(s)
    tr = result.traces
    assert result.faults == []
    # The controller holds 15 N, so the tool follows the plate's top.
    measured = tr.pose[tr.t >= 2.8, 2].mean() - tr.pose[tr.t < 1.0, 2].mean()
    assert measured == pytest.approx(rise, abs=0.0002), measured
    assert abs(tr.wrench[tr.t >= 2.8, 2].mean() + 15.0) < 1.5


def test_an_obstacle_on_the_path_is_yielded_to_and_the_gain_grows_while_it_is_not_enough():
    """§6.2 A for two laps from the paper's W̄in = 0.069: the tool meets the
    obstacle twice and the inequality rows switch on; where that gain does
    not hold |Fy| at Fmax the adaptive law (22) raises it; the arm is never
    stopped and tracking resumes after the obstacle. The paper's law: the
    reaching floor (the `sawyer` preset's) is off."""
    result = run(Scenario.load("obstacle-mid", {"duration": 20.0, "config.reaching_floor": "none"}))
    m = result.metrics()
    tr = result.traces
    assert result.faults == []
    assert m["active_phases"]["y"] >= 2, m  # tool y is base −x at γ = −π/2
    assert tr.weights[-1, 4] > 0.069 + 0.01, tr.weights[-1]
    assert m["max_abs_fy"] < 50.0, m  # the safety limit
    err = np.linalg.norm(tr.reference[:, :2] - tr.pose[:, :2], axis=1)
    blocked = (tr.t % 10 > 4.0) & (tr.t % 10 < 6.0)  # the path runs into the obstacle (see the file)
    assert err[blocked].max() > 0.003, "the obstacle never pushed the tool off the path"
    # Past the obstacle the tracking pulls the tool back onto the path: by
    # each lap's end to well under the push (the first lap's end still
    # recovering: 0.96 mm measured, 1.1 mm with the leak), by the second
    # lap's end to within 1 mm (0.09 mm measured).
    late = tr.t % 10 > 9.5
    assert err[late].max() < 0.5 * err[blocked].max(), "tracking did not resume"
    assert err[late & (tr.t > 10.0)].max() < 0.001, "tracking did not resume"


def test_with_an_adapted_gain_the_lateral_force_stays_at_its_bound():
    """From W̄in = 0.25 (above where §6.3's runs settle) the inequality holds
    |Fy| at Fmax = 20 N within the chattering band while the tool rides
    along the obstacle: a position controller would push the obstacle's
    spring to 2 kN/m × 15 mm = 30 N."""
    result = run(Scenario.load("obstacle-mid", {"duration": 20.0, "config.weights": [0.33, 0.3, 0.3, 0.25, 0.25]}))
    tr = result.traces
    fy = np.abs(tr.wrench[:, 1])
    band = 0.02 * 0.06 * 0.25 * 2000.0  # (20) with the obstacle's stiffness: Ts u⁺ W̄ Ks
    assert result.faults == []
    assert tr.active[:, 4].sum() > 20
    assert fy.max() <= 20.0 + 0.5, fy.max()  # measured 0.4.0: 18.2 N; from 0.069 with the paper's law: 36 N
    assert np.mean(fy > 20.0 + 4 * band) < 0.03


def _mirror_run(w: float) -> float:
    # The paper's law (the sawyer preset has the reaching floor).
    setting = {"config.reaching_floor": "none", "duration": 2400.0, "config.weights": [0.33, 0.3, 0.3, w, w]}
    result = run(Scenario.load("initial-gain-0.069", setting))
    assert result.faults == []
    tr = result.traces
    return float(tr.weights[tr.t >= 1200.0, 4].mean())


@pytest.mark.full_length  # nine runs of 2400 s: the slow tier (scripts/test --all)
def test_from_three_initial_gains_the_adaptive_gain_converges_to_one_value():
    """The mirror of §6.3 with the paper's μ = 0.02: from W̄in = 0.069, 0.165
    and 0.225 the inequality gain meets at one value within 5 % (the paper's
    robot: ≈ 0.138). The low start rises, the high ones fall.

    The closed loop is chaotic (sliding-mode switching): one 2400 s run's
    settled gain (its mean over the second half) moves by up to 10 % when
    the initial gain changes by one part in 10¹², so a single trajectory per
    start would pass or fail by round-off. Each start is therefore an
    ensemble of three runs, W̄in·(1 + ε) with ε = 0, ±10⁻¹², and their mean
    is compared (measured with the Sawyer's loop: 0.209, 0.206, 0.208)."""
    from concurrent.futures import ProcessPoolExecutor

    starts = (0.069, 0.165, 0.225)
    runs = [w * (1.0 + eps) for w in starts for eps in (0.0, 1e-12, -1e-12)]
    with ProcessPoolExecutor(max_workers=3) as pool:
        each = np.array(list(pool.map(_mirror_run, runs))).reshape(3, 3)
    settled = each.mean(axis=1)
    mean = float(np.mean(settled))
    assert (max(settled) - min(settled)) / mean < 0.05, each
    assert settled[0] > 0.069 * 1.5 and settled[2] < 0.225, each
    # The results page's verdict: one value, higher than the paper's 0.138.
    assert mean > 0.138, each


def test_on_the_circle_asmc_tracks_and_cac_yields_to_friction():
    """The paper's §7.2 finding on the scene: the ASMC tracks the 80 mm
    circle closely; the admittance controller treats friction as a soft
    obstacle and lags. Both hold the force."""
    metrics = {}
    for controller, preset in (("asmc", "sawyer"), ("cac", "paper")):
        s = Scenario.load("circle", {"duration": 20.0, "controller": controller, "config": {"preset": preset}})
        result = run(s)
        assert result.faults == []
        metrics[controller] = result.metrics()
    assert abs(metrics["asmc"]["fz_mean"] + 15.0) < 1.0, metrics["asmc"]
    assert abs(metrics["cac"]["fz_mean"] + 15.0) < 0.2, metrics["cac"]
    assert metrics["asmc"]["tracking_rms"] < 0.002, metrics["asmc"]
    assert metrics["cac"]["tracking_rms"] > 5 * metrics["asmc"]["tracking_rms"], metrics
    assert metrics["asmc"]["max_abs_fx"] < 20.0 and metrics["asmc"]["max_abs_fy"] < 20.0


def test_runs_are_deterministic_for_a_seed():
    """A noisy obstacle run (the obstacle pushes from 4.2 s: the inequality
    row switches on), twice with one seed: every trace and every metric
    identical, bit for bit; another seed differs."""
    import dataclasses

    setting = {"duration": 6.0, "sensor.noise": 0.2, "seed": 7}
    a, b = run(Scenario.load("obstacle-mid", setting)), run(Scenario.load("obstacle-mid", setting))
    assert a.traces.active.any(), "the obstacle never engaged the inequality: the run tests too little"
    for f in dataclasses.fields(a.traces):
        x, y = getattr(a.traces, f.name), getattr(b.traces, f.name)
        assert (x == y) if f.name == "faults" else np.array_equal(x, y), f.name
    timing = {"wall_time", "real_time_factor"}  # the host's, not the run's
    same = [{k: v for k, v in r.metrics().items() if k not in timing} for r in (a, b)]
    assert json.dumps(same[0]) == json.dumps(same[1])
    c = run(Scenario.load("obstacle-mid", setting | {"seed": 8}))
    assert not np.array_equal(a.traces.wrench, c.traces.wrench)


def test_a_recorded_run_reads_back_and_reports_the_same_metrics(tmp_path):
    from mcap.reader import make_reader

    from asmc.sim.logs import read
    from asmc.sim.metrics import metrics

    path = tmp_path / "run.mcap"
    s = Scenario.load("dynamic", {"duration": 36.0})  # obstacle 0 slides in at 30–33 s
    result = run(s, record=path, record_raw=True)
    with path.open("rb") as f:
        topics = [c.topic for _, c, _ in make_reader(f).iter_messages()]
    ticks = len(result.traces.t)
    assert topics.count("/wrench") == topics.count("/tf") == ticks == 1800
    assert topics.count("/ft_sensor/raw") == 10 * ticks
    assert topics.count("/scene") == ticks // 5
    assert topics.count("/log") >= 3  # keyframes as events
    saved = json.loads(result.metrics_path.read_text())
    assert saved["scenario"] == "dynamic" and saved["faults"] == []
    traces, limits, meta = read(path)
    assert meta["scenario"] == "dynamic" and json.loads(meta["scenario_json"])["duration"] == 36.0
    again = metrics(traces, limits)
    here = metrics(result.traces, result.limits)
    assert set(here) - set(again) == {
        "true_fz_mean",
        "true_fz_error_rms",
        "true_max_abs_lateral",
    }  # ground truth is not logged
    for key, value in again.items():
        assert here[key] == (value if isinstance(value, str) else pytest.approx(value, rel=1e-12, abs=1e-12)), key


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "asmc.sim.cli", *args], cwd=cwd, capture_output=True, text=True, check=False
    )


def test_the_command_line_lists_runs_and_reports(tmp_path):
    listed = cli("list", cwd=tmp_path)
    assert listed.returncode == 0
    assert [line.split()[0] for line in listed.stdout.splitlines()] == names()
    done = cli("run", "circle", "--out", "out", "--set", "duration=1", "--set", "scene.friction=0.2", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert "force Fz" in done.stdout and "tracking" in done.stdout and "faults: none" in done.stdout
    assert "friction: 0.2 (set on tool, pad, plate)" in done.stdout
    mcap, saved = tmp_path / "out" / "circle.mcap", tmp_path / "out" / "circle.json"
    assert mcap.is_file() and json.loads(saved.read_text())["ticks"] == 50
    shown = json.loads(cli("show", "circle", "--set", "scene.friction=0.2", cwd=tmp_path).stdout)
    assert shown["scene"]["friction"] == 0.2 and shown["resolved"]["scene_config"]["friction"] == 0.2
    assert shown["resolved"]["controller_config"]["rate_filter_hz"] == 10.0  # circle.toml's
    assert shown["resolved"]["controller_config"]["weights"] == [0.33, 0.3, 0.3, 0.069, 0.069]  # the preset's
    report = cli("report", str(mcap), "--json", cwd=tmp_path)
    assert report.returncode == 0, report.stderr
    assert json.loads(report.stdout)["fz_error_rms"] == pytest.approx(json.loads(saved.read_text())["fz_error_rms"])


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("run", "nope"), "no scenario named 'nope'"),
        (("run", "circle", "--set", "scene.frction=0.2"), "scene.frction: unknown key"),
        (("run", "circle", "--set", "duration"), "expected KEY=VALUE"),
        (("report", "missing.mcap"), "missing.mcap: no such file"),
    ],
)
def test_the_command_line_rejects_bad_input_with_status_2(tmp_path, args, message):
    done = cli(*args, cwd=tmp_path)
    assert done.returncode == 2 and message in done.stderr, done.stderr
    assert "Traceback" not in done.stderr


def test_no_record_writes_only_the_metrics_and_raw_adds_every_physics_step(tmp_path):
    from mcap.reader import make_reader

    done = cli("run", "circle", "--out", "a", "--set", "duration=0.4", "--no-record", "--quiet", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["circle.json"]
    assert json.loads((tmp_path / "a" / "circle.json").read_text())["ticks"] == 20
    done = cli("run", "circle", "--out", "b", "--set", "duration=0.4", "--raw", "--quiet", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    with (tmp_path / "b" / "circle.mcap").open("rb") as f:
        counts = make_reader(f).get_summary().statistics.channel_message_counts
        channels = {c.id: c.topic for c in make_reader(f).get_summary().channels.values()}
    by_topic = {channels[i]: n for i, n in counts.items()}
    assert by_topic["/wrench"] == 20 and by_topic["/ft_sensor/raw"] == 20 * 10  # 2 ms physics, 20 ms ticks


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty"])
def test_report_of_a_damaged_log_is_a_clear_error(tmp_path, damage):
    path = tmp_path / "run.mcap"
    if damage == "garbage":
        path.write_bytes(bytes(range(256)) * 40)
    else:
        assert cli("run", "circle", "--out", ".", "--set", "duration=0.4", "--quiet", cwd=tmp_path).returncode == 0
        whole = (tmp_path / "circle.mcap").read_bytes()
        path.write_bytes(whole[: len(whole) // 2] if damage == "truncated" else b"")
    done = cli("report", str(path), cwd=tmp_path)
    assert done.returncode == 2, done.stdout + done.stderr
    assert "not a readable MCAP run log" in done.stderr and "Traceback" not in done.stderr


def test_report_of_an_admittance_run(tmp_path):
    done = cli("run", "compare-cac", "--out", ".", "--set", "duration=1", "--quiet", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    report = cli("report", "compare-cac.mcap", cwd=tmp_path)
    assert report.returncode == 0, report.stderr
    assert "compare-cac (cac)" in report.stdout and "force Fz" in report.stdout
    m = json.loads(cli("report", "compare-cac.mcap", "--json", cwd=tmp_path).stdout)
    saved = json.loads((tmp_path / "compare-cac.json").read_text())
    assert m["controller"] == "cac" and m["ticks"] == 50
    assert m["fz_error_rms"] == pytest.approx(saved["fz_error_rms"], rel=1e-12)


def test_a_faulted_run_exits_1_and_keeps_its_log(tmp_path):
    # A singular-value floor above the Sawyer's: the controller stops the arm
    # at its first tick (asmc.ControlFault), the run ends cleanly.
    done = cli("run", "circle", "--out", ".", "--set", "config.safety.min_singular_value=5", cwd=tmp_path)
    assert done.returncode == 1, done.stdout + done.stderr
    assert "level 1 is singular" in done.stdout and "Traceback" not in done.stderr
    saved = json.loads((tmp_path / "circle.json").read_text())
    assert saved["ticks"] == 0 and "singular" in saved["faults"][0]
    report = cli("report", "circle.mcap", cwd=tmp_path)
    assert report.returncode == 1 and "level 1 is singular" in report.stdout, report.stdout + report.stderr


def test_a_run_that_dies_keeps_its_log_and_says_why(tmp_path):
    from asmc.sim.logs import read

    def interrupt(fraction: float) -> None:
        if fraction >= 0.5:
            raise KeyboardInterrupt

    path = tmp_path / "run.mcap"
    with pytest.raises(KeyboardInterrupt):
        run(Scenario.load("circle", {"duration": 2.0}), record=path, progress=interrupt)
    traces, _, meta = read(path)  # a complete file, closed on the way out
    assert meta["scenario"] == "circle" and len(traces.t) == 50
    assert traces.faults == ["t = 1.00 s: run aborted: KeyboardInterrupt: "]


def test_metrics_keep_the_noise_free_force_beside_the_measured_one():
    """The sensor's bias is tared away before the run (true and read forces
    agree), but a bias that grows after the tare (a drift, +0.2 N/s in Fz)
    is held in the reading: the true force goes deeper by the drift since
    the tare's middle — the metrics and traces show both."""
    bias = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    m = run(Scenario.load("circle", {"duration": 5.0, "sensor.bias": bias})).metrics()
    # (the reading's filter lags the chattering: the means differ by 0.07 N)
    assert m["true_fz_mean"] - m["fz_mean"] == pytest.approx(0.0, abs=0.1)
    assert abs(m["fz_mean"] + 15.0) < 1.0
    drift = 0.2
    r = run(Scenario.load("circle", {"duration": 5.0, "sensor.drift": [0.0, 0.0, drift, 0.0, 0.0, 0.0]}))
    tr, ts = r.traces, r.scenario.resolve().ts
    # The sensor's clock at the run's t = 0, less the tare's middle.
    since_tare = ts * (runner.TARE_SETTLE_TICKS + runner.TARE_TICKS / 2) + runner.SETTLE_STEPS * 0.002
    late = tr.t > 4.0
    offset = (tr.true_wrench[late, 2] - tr.wrench[late, 2]).mean()
    # Measured with the `sawyer` leak (0.4.0): −0.87 N against −1.03 N; the
    # 0.16 N short is the same over any window from 1 s to 4 s (before the
    # leak it was within 0.1 N). Not yet understood: the filtered reading's
    # mean of a chattering force is one suspect (the bias run above: 0.07 N).
    assert offset == pytest.approx(-drift * (tr.t[late].mean() + since_tare), abs=0.2)
    assert abs(r.metrics()["fz_mean"] + 15.0) < 1.0
