"""The loop between controller and arm: command latency, the joint state's
age and sampling, the wrench's age, and the servos' bandwidth."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from asmc.sim import ForceTorqueSensor, Scenario, Scene, SceneConfig, run
from asmc.sim.arms import DEFAULT_MAX_ACCELERATION
from asmc.sim.loop import IDEAL, SAWYER, CommandQueue, Delay, Loop, LoopConfig
from asmc.sim.scenario import ScenarioError

from obstacles import obstacle_scenarios

STEPS = 10  # physics steps per 20 ms tick


def column(n: int, start: int = 0) -> np.ndarray:
    """Rows start, start + 1, … as a one-column block (a step's index as its value)."""
    return np.arange(start, start + n, dtype=float)[:, None]


def test_a_delay_reads_lag_steps_late_and_holds_samples():
    d = Delay(lag=3)
    d.push(column(1))  # step 0: the start
    assert d.read()[0] == 0.0
    d.push(column(10, 1))  # steps 1 … 10
    assert d.read()[0] == 7.0
    d.push(column(10, 11))
    assert d.read()[0] == 17.0
    held = Delay(lag=1, hold=5)  # published every 5 steps, read 1 step late
    held.push(column(1))
    assert held.read()[0] == 0.0  # before the history reaches back: the oldest
    reads = []
    for tick in range(3):
        held.push(column(10, 1 + 10 * tick))
        reads.append(held.read()[0])
    assert reads == [5.0, 15.0, 25.0]  # step 10k − 1 falls in the sample taken at 10k − 5
    exact = Delay(lag=0)
    exact.push(column(4))
    assert exact.exact and exact.read()[0] == 3.0
    with pytest.raises(ValueError):
        Delay(lag=-1)


def test_commands_reach_the_servos_after_their_latency():
    q = CommandQueue(latency=2, steps_per_tick=STEPS, width=1)
    first = q.rows(np.array([1.0]))
    assert first[:, 0].tolist() == [0.0] * 2 + [1.0] * 8
    second = q.rows(np.array([2.0]))
    assert second[:, 0].tolist() == [1.0] * 2 + [2.0] * 8
    slow = CommandQueue(latency=13, steps_per_tick=STEPS, width=1)  # longer than a tick
    acting = np.concatenate([slow.rows(np.array([float(k + 1)]))[:, 0] for k in range(3)])
    assert acting.tolist() == [0.0] * 13 + [1.0] * 10 + [2.0] * 7


@pytest.mark.parametrize("lag,hold", [(0, 1), (3, 1), (1, 5), (2, 5), (12, 1), (7, 3), (0, 10)])
def test_a_delay_reads_what_a_full_history_would_give(lag, hold):
    """The ring buffer against the plain rule on the whole history: step
    max(⌊(newest − lag) / hold⌋ hold, 0), blocks of any length."""
    rng = np.random.default_rng(lag * 10 + hold)
    d, history = Delay(lag, hold), []
    for _ in range(40):
        n = int(rng.integers(1, 25))
        block = rng.normal(size=(n, 3))
        d.push(block)
        history.extend(block)
        newest = len(history) - 1
        expected = history[max((newest - lag) // hold * hold, 0)]
        np.testing.assert_array_equal(d.read(), expected)


@pytest.mark.parametrize("latency", [0, 1, 2, 9, 10, 11, 23])
def test_the_command_queue_matches_a_step_by_step_rule(latency):
    """Each physics step acts on the newest command sent at least `latency`
    steps before it (zero before the first)."""
    rng = np.random.default_rng(latency)
    q, sent = CommandQueue(latency, STEPS, width=2), []
    for tick in range(12):
        command = rng.normal(size=2)
        sent.append((tick * STEPS + latency, command))
        rows = q.rows(command)
        for j in range(STEPS):
            due = [c for at, c in sent if at <= tick * STEPS + j]
            np.testing.assert_array_equal(rows[j], due[-1] if due else np.zeros(2))


def settled(config: SceneConfig, loop: LoopConfig = SAWYER) -> tuple[Scene, ForceTorqueSensor, Loop]:
    scene = Scene.build(config)
    sensor = ForceTorqueSensor(scene)
    sd = np.empty((50, scene.model.nsensordata))
    scene.advance(np.zeros(7), mocap(scene, 50), sd)
    sensor.update_block(sd)
    return scene, sensor, Loop(scene, STEPS, sensor.filtered.copy(), loop)


def mocap(scene: Scene, steps: int = STEPS) -> np.ndarray:
    """Control rows that keep the mocap bodies (the plate's base) where they are."""
    pos = np.repeat(scene.data.mocap_pos[None], steps, axis=0)
    quat = np.repeat(scene.data.mocap_quat[None], steps, axis=0)
    return scene.mocap_controls(pos[:, scene.mocap_ids], quat[:, scene.mocap_ids])


def velocity_response(config: SceneConfig, ticks: int = 3, loop_config: LoopConfig = IDEAL) -> np.ndarray:
    """Joint 3's velocity per physics step after a 0.2 rad/s command at tick 0."""
    scene, _, loop = settled(config, loop_config)
    sd = np.empty((STEPS, scene.model.nsensordata))
    state = np.empty((STEPS, scene.state_size))
    out = []
    for _ in range(ticks):
        command = np.zeros(7)
        command[3] = 0.2
        acting = loop.commands.rows(command) if loop.commands.latency else command
        scene.advance(acting, mocap(scene), sd, state)
        out.append(state[:, scene.state_qd][:, 3].copy())
    return np.concatenate(out)


def test_a_command_latency_delays_the_servos_response_by_it():
    free = SceneConfig(preload=-0.05)  # off the plate
    now = velocity_response(free)
    late = velocity_response(free, loop_config=replace(IDEAL, command_latency=0.004))
    assert np.abs(late[:2]).max() < 1e-6 < now[1]  # nothing moves for 2 steps
    assert late[2:] == pytest.approx(now[:-2], abs=1e-6)


def test_the_full_state_rows_are_the_joints_after_each_step():
    scene, _, _ = settled(SceneConfig(preload=-0.05))
    state = np.empty((STEPS, scene.state_size))
    scene.advance(np.full(7, 0.1), mocap(scene), np.empty((STEPS, scene.model.nsensordata)), state)
    assert state[-1, scene.state_q] == pytest.approx(scene.q, abs=0) and state[-1, scene.state_qd] == pytest.approx(
        scene.qd, abs=0
    )


def test_the_controller_reads_the_joint_state_as_old_as_the_loop_makes_it():
    """With 2 ms latency the reading is the state 1 step before the tick;
    with 100 Hz sampling on top, the sample 5 steps before it."""
    for config, back in ((replace(IDEAL, state_latency=0.002), 1), (SAWYER, 5)):
        scene, sensor, loop = settled(SceneConfig(preload=-0.05), config)
        sd = np.empty((STEPS, scene.model.nsensordata))
        for _ in range(3):
            loop.advance(np.full(7, 0.1), mocap(scene), sd, sensor)
        q, qd = loop.state()
        rows = loop.state_rows
        assert q == pytest.approx(rows[STEPS - 1 - back, scene.state_q], abs=0)
        assert qd == pytest.approx(rows[STEPS - 1 - back, scene.state_qd], abs=0)
        assert not np.allclose(q, scene.q, rtol=0, atol=1e-9)


def test_the_controller_reads_the_wrench_as_old_as_the_loop_makes_it():
    scene, sensor, loop = settled(SceneConfig(preload=0.0017), replace(IDEAL, sensor_latency=0.006))
    twin, twin_sensor, _ = settled(SceneConfig(preload=0.0017), IDEAL)
    sd, twin_sd = np.empty((STEPS, scene.model.nsensordata)), np.empty((STEPS, twin.model.nsensordata))
    filtered = np.empty((STEPS, 6))
    for _ in range(3):
        command = np.array([0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 0.0])  # the elbow drags the tool: the wrench changes
        w = loop.advance(command, mocap(scene), sd, sensor)
        twin.advance(command, mocap(twin), twin_sd)
        now = twin_sensor.update_block(twin_sd, filtered_out=filtered)
    assert w == pytest.approx(filtered[STEPS - 1 - 3], abs=1e-12)  # 3 steps old
    assert w[2] < -5.0  # in contact
    assert now == pytest.approx(filtered[-1]) and not np.allclose(w, now, rtol=0, atol=0.1)


@pytest.mark.parametrize("noise", [0.0, 0.1])  # 0: the fused block (the map after the filter's sum)
def test_the_filter_gives_the_same_reading_per_step_as_per_block(noise):
    scene, _, _ = settled(SceneConfig(preload=0.0017))
    sd = np.empty((2, STEPS, scene.model.nsensordata))
    for k in range(2):  # two blocks: the filter starts in the first
        scene.advance(np.array([0, 0, 0, 0.05, 0, 0, 0.0]), mocap(scene), sd[k])
    bias = (0.3, -0.2, 0.5, 0.01, -0.02, 0.03)
    make = lambda: ForceTorqueSensor(scene, noise=noise, bias=bias, seed=3)  # noqa: E731
    block, steps, one = make(), make(), make()
    filtered = np.empty((2, STEPS, 6))
    for k in range(2):
        a = block.update_block(sd[k])
        b = steps.update_block(sd[k], filtered_out=filtered[k])
        assert a == pytest.approx(b, rel=1e-12, abs=1e-12) and filtered[k, -1] == pytest.approx(b, abs=0)
    singles = [one.update_block(row[None]).copy() for row in sd.reshape(-1, sd.shape[-1])]
    assert np.array(singles) == pytest.approx(filtered.reshape(-1, 6), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("scale", [0.5, 2.0])
def test_servo_bandwidth_scales_the_velocity_step_response_in_time(scale):
    def t90(config: SceneConfig) -> float:
        qd = velocity_response(config, ticks=10)
        return float(np.argmax(qd >= 0.9 * 0.2) + 1) * config.timestep

    base = t90(SceneConfig(preload=-0.05))
    scaled = t90(SceneConfig(preload=-0.05, servo_bandwidth=scale))
    assert scaled == pytest.approx(base / scale, rel=0.2, abs=0.002), (base, scaled)


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"loop.command_latency": -0.001}, "loop.command_latency: must be a finite number ≥ 0"),
        ({"loop.sensor_latency": 2.0}, "loop.sensor_latency: 2.0 s is more than 1.0 s"),
        ({"loop.state_rate_hz": 1000.0}, "faster than the physics (500 Hz)"),
        ({"scene.servo_bandwidth": 0.0}, "scene.servo_bandwidth: must be > 0"),
        ({"loop.velocity_command": "euler"}, "loop.velocity_command: expected one of 'integrated', 'from-state'"),
        ({"loop.latency": 0.1}, "loop.latency: unknown key"),
        ({"scene.command_latency": 0.004}, "scene.command_latency: a key of the loop now: set loop.command_latency"),
    ],
)
def test_bad_loop_settings_are_refused(override, message):
    with pytest.raises(ScenarioError) as e:
        Scenario.load("circle", override)
    assert message in str(e.value)


def as_keys(loop: LoopConfig) -> dict:
    """A loop (:data:`SAWYER`, :data:`IDEAL`) as scenario keys."""
    return {f"loop.{k}": v for k, v in loop.keys().items()}


def test_a_scenario_runs_the_sawyers_loop_by_default():
    assert LoopConfig() == SAWYER
    assert SAWYER.command_latency == 0.004 and SAWYER.state_rate_hz == 100.0
    assert Scenario.load("circle").resolve().loop == SAWYER
    assert Scenario.load("circle", as_keys(IDEAL)).resolve().loop == IDEAL


def test_a_run_with_the_sawyers_loop_holds_the_force_and_is_deterministic():
    s = Scenario.load("circle", {"duration": 3.0})
    a, b = run(s), run(s)
    assert a.faults == [] and np.array_equal(a.traces.wrench, b.traces.wrench)
    ideal = run(Scenario.load("circle", {"duration": 3.0} | as_keys(IDEAL)))
    assert not np.array_equal(a.traces.wrench, ideal.traces.wrench)
    assert abs(a.metrics()["fz_mean"] + 15.0) < 2.0


@pytest.mark.parametrize("loop", ["ideal", "sawyer"])
@pytest.mark.parametrize(("name", "duration"), [("obstacle-mid", 30.0), ("dynamic", 64.0)])
def test_with_the_reaching_floor_the_lateral_force_keeps_its_bound_where_the_papers_law_does_not(name, duration, loop):
    """The shortened obstacle scenarios (two to three laps past a static
    obstacle; `dynamic` until obstacle 0 has slid in, stayed and left),
    with the ideal loop and with the Sawyer's: with the reaching floor (15)
    (the `sawyer` preset's) the inequality holds |Fx|, |Fy| within Fmax +
    0.5 N (docs/lateral-force-bound.md, "The band"); with the paper's law
    from W̄ = 0.069 the obstacle pushes it well past."""
    setting = {"duration": duration} | (as_keys(IDEAL) if loop == "ideal" else {})
    paper = run(Scenario.load(name, setting | {"config.reaching_floor": "none"})).metrics()
    floor = run(Scenario.load(name, setting)).metrics()
    assert floor["faults"] == [] and floor["active_phases"]["x"] + floor["active_phases"]["y"] >= 2, floor
    worst = max(floor["max_abs_fx"], floor["max_abs_fy"])
    assert worst > 15.0, "the obstacle never pushed: the test tests nothing"
    assert worst <= 20.0 + 0.5 and floor["true_max_abs_lateral"] <= 20.0 + 1.0, floor
    assert max(paper["max_abs_fx"], paper["max_abs_fy"]) > 25.0, paper
    assert floor["tracking_rms"] < 0.008 and floor["fz_error_rms"] < 3.0, floor


@pytest.mark.parametrize("name", obstacle_scenarios())
def test_every_obstacle_scenario_keeps_the_bound_with_the_ideal_loop(name):
    """Each shipped obstacle scenario with the ideal loop, shortened to its
    first minute (the obstacle pushes within it: the inequality row switches
    on and the force reaches the limit): |Fx|, |Fy| within Fmax + 0.5 N. As
    shipped (the Sawyer's loop) each runs at full length in
    tests/test_full_length.py."""
    setting = {"duration": min(Scenario.load(name).duration, 60.0)} | as_keys(IDEAL)
    m = run(Scenario.load(name, setting)).metrics()
    assert m["faults"] == [] and m["active_phases"]["x"] + m["active_phases"]["y"] >= 1, m
    assert 15.0 < m["max_abs_lateral"] <= 20.0 + 0.5, m
    assert m["true_max_abs_lateral"] <= 20.0 + 1.0, m


def test_the_velocity_command_integrates_the_acceleration_or_adds_it_to_the_state_read():
    """§4.6.1: q̈c integrated once for velocity-controlled joints. Integrated,
    the command is the running sum of Ts q̈c from the command the servos held
    (0), whatever the reading; from the state, the reading plus Ts q̈c."""
    integrated = settled(SceneConfig(preload=-0.05))[2]
    from_state = settled(SceneConfig(preload=-0.05), replace(SAWYER, velocity_command="from-state"))[2]
    qdd = [np.arange(7.0), -2.0 * np.arange(7.0)]
    stale = np.full(7, 0.3)  # a reading that has nothing to do with the commands
    a = [integrated.velocity_command(stale, x) for x in qdd]
    b = [from_state.velocity_command(stale, x) for x in qdd]
    assert a[0] == pytest.approx(0.02 * qdd[0], abs=0) and a[1] == pytest.approx(0.02 * (qdd[0] + qdd[1]), abs=1e-15)
    assert b[1] == pytest.approx(stale + 0.02 * qdd[1], abs=0)
    # Both within the arm's limits (asmc.VelocityCommand): 50 rad/s² asked of
    # every joint moves each by the Sawyer's default limit only.
    big = integrated.velocity_command(stale, np.full(7, 1e4))
    assert big - a[1] == pytest.approx(np.full(7, 0.02 * DEFAULT_MAX_ACCELERATION), abs=1e-12)


def test_with_the_sawyers_loop_an_integrated_command_keeps_the_tracking_a_command_from_the_state_loses_it():
    """The joint state the Sawyer's loop hands the controller is 10 ms old;
    adding Ts q̈c to it carries that age into every command (measured on
    the full circle: 5 mm RMS against 0.4 mm integrated)."""
    setting = {"duration": 10.0}
    integrated = run(Scenario.load("circle", setting)).metrics()
    from_state = run(Scenario.load("circle", setting | {"loop.velocity_command": "from-state"})).metrics()
    assert integrated["faults"] == [] and from_state["faults"] == []
    assert integrated["tracking_rms"] < 0.001 < 0.003 < from_state["tracking_rms"], (integrated, from_state)
    assert abs(integrated["fz_mean"] + 15.0) < 1.0, integrated
