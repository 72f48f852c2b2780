"""asmc's ROS 2 node closing the loop over DDS with the simulation served
as a ROS 2 robot (issue 29): two processes, each started and stopped here,
on a domain of their own and localhost only (tests/ros_helpers.py). The
node's own MCAP log is read back for the verdicts."""

from __future__ import annotations

import itertools
import re
import time

import numpy as np
import pytest
from host_timing import blamed_on_the_host, until_the_host_keeps_time
from ros_helpers import NODE, ROBOT, Observer, lost_time, process, stop, wait_for

from asmc.ros import topics
from asmc.sim import Scenario, run
from asmc.sim.logs import read

#: Real time, two processes: run alone (scripts/test runs these after the rest).
pytestmark = pytest.mark.realtime


def served(tmp_path, scenario: str, *node_params: str, robot_sets: tuple[str, ...] = ()):
    """The robot serving `scenario` (with `robot_sets`, scenario keys of its
    scene) and the node driving it, both running."""
    robot_log, node_log = tmp_path / "robot.log", tmp_path / "node.log"
    sets = [arg for key in robot_sets for arg in ("--set", key)]
    robot = process([*ROBOT, scenario, "--ros", *sets], robot_log)
    node = process([*NODE, "-p", f"scenario:={scenario}", *node_params], node_log)
    return robot, node, robot_log, node_log


def run_dirs(tmp_path):
    """A directory for each run of a test (tests/host_timing.py may run it
    again) and its node's MCAP log there."""
    for n in itertools.count(1):
        here = tmp_path / f"run{n}"
        here.mkdir()
        yield here, here / "node.mcap"


#: The circle's contact for the force test (docs/friction-cone.md, "The
#: contact's time constant"): 30 ms, where issue 29's 2 N lies between a
#: node that is on time and one a tick late.
CIRCLE_CONTACT = 0.03


#: The stale-stream limits of the tests about the force over DDS: three
#: ticks, not the default one (a host stall of over 20 ms stopped the node
#: there in CI: measured up to 19 ms in one process on a loaded day, and
#: robot cycles up to 130 ms late on this 2-core VM); the one-tick limit is
#: the killed robot's test's.
THREE_TICKS = ("-p", "max_state_age:=0.06", "-p", "max_wrench_age:=0.06")


def fz_error_rms(traces, limits) -> float:
    """The circle's force error once it runs (after 5 s, in contact)."""
    fz = traces.wrench[(traces.t >= 5.0) & traces.contact, 2]
    return float(np.sqrt(np.mean((fz - limits.fz_ref) ** 2)))


def performance(node_log) -> str:
    found = re.search(r"arrival to publication .*", node_log.read_text())
    return found.group(0) if found else "(no performance line)"


def test_the_circle_over_dds_holds_the_force(tmp_path):
    """Issue 29's circle: the force error within 2 N RMS over 20 s, and
    within 0.4 N of the same circle in one process.

    The circle's error is mostly the scene's contact model's, not the
    loop's (docs/friction-cone.md, `scripts/cone-map --latency`: this
    window in one process, as shipped and under three noise seeds). On the
    shipped contact (20 ms time constant) and the Sawyer's loop (4 ms) the
    law gives 1.73–1.94 N, and 2.65–2.99 N with the command a tick late;
    over DDS 1.6–2.3 N, where 2 N would say nothing about the node. On the
    30 ms contact served here: 1.45–1.70 N on time, 2.44–2.52 N a tick
    late, so 2 N fails a node that is a tick late (tried: a node publishing
    the previous tick's command read 2.42 and 2.44 N) and holds one that is
    on time."""
    contact = f"scene.contact_timeconst={CIRCLE_CONTACT}"
    alone = run(Scenario.load("circle", {"duration": 20.5, "scene.contact_timeconst": CIRCLE_CONTACT}))
    in_process = fz_error_rms(alone.traces, alone.limits)
    runs = run_dirs(tmp_path)

    def attempt():
        here, log = next(runs)
        robot, node, robot_log, node_log = served(
            here, "circle", "-p", f"log:={log}", *THREE_TICKS, robot_sets=(contact,)
        )
        with robot as r:
            wait_for(robot_log, "serving circle", 60, r)
            with node as n, blamed_on_the_host(lambda: lost_time(robot_log, node_log)):
                wait_for(node_log, "tared: running", 30, n)  # DDS discovery can take seconds
                time.sleep(20.5)
                assert stop(n) == 0, node_log.read_text()[-2000:]
        traces, limits, meta = read(log)
        with blamed_on_the_host(lost_time(robot_log, node_log, traces.t)):
            assert traces.t[-1] >= 20.0 and meta["robot"] == "ros2"
            assert traces.contact[traces.t >= 2.0].all()
            rms = fz_error_rms(traces, limits)
            assert rms <= 2.0, (rms, in_process)
            assert rms <= in_process + 0.4, (rms, in_process)  # what DDS and two processes add
            p99 = float(re.search(r"arrival to publication p50 \d+ µs, p99 (\d+) µs", node_log.read_text()).group(1))
            assert p99 <= 10_000, performance(node_log)  # from a state's arrival to the command: within half a tick
        return log, node_log, traces, rms

    log, node_log, traces, rms = until_the_host_keeps_time(attempt)
    print(
        f"Fz error RMS {rms:.2f} N (one process {in_process:.2f} N) over {traces.t[-1]:.1f} s; {performance(node_log)}"
    )
    from asmc.sim.cli import main

    assert main(["report", str(log)]) == 0  # the simulation's report reads a node's log
    from asmc.sim.render import render

    video = render(log, tmp_path / "node.mp4", fps=10, size=(160, 120), start=5.0, end=6.0)
    assert video["frames"] >= 10  # and so does the video


def test_obstacle_mid_over_dds_keeps_the_lateral_bound(tmp_path):
    """A shortened `obstacle-mid` (the obstacle meets the path 4 to 6 s
    into the lap): the lateral force read within Fmax + 1 N, and past
    Fmax − 5 N (the obstacle was met). Its stale-stream limits at three
    ticks, as the circle's: the one-tick limit is the next test's."""
    runs = run_dirs(tmp_path)
    wrench = topics.DIAGNOSTIC["wrench"]

    def attempt():
        here, log = next(runs)
        robot, node, robot_log, node_log = served(here, "obstacle-mid", "-p", f"log:={log}", *THREE_TICKS)
        with Observer([wrench]) as seen, robot as r:
            wait_for(robot_log, "serving obstacle-mid", 60, r)
            with node as n, blamed_on_the_host(lambda: lost_time(robot_log, node_log)):
                wait_for(node_log, "tared: running", 30, n)
                # Until the tool has met the obstacle (the lateral force the
                # node read past Fmax − 5 N) and ridden along it for 2 s: when
                # that happens depends on how long the approach took, not on
                # a fixed sleep (8 s after the tare once met it at 14.3 N).
                met, deadline = None, time.monotonic() + 30.0
                while (met is None or time.monotonic() < met + 2.0) and time.monotonic() < deadline:
                    if "stopped" in node_log.read_text():
                        break  # (judged below)
                    read_so_far = [np.abs(topics.wrench_array(m)[:2]).max() for _, m in list(seen.got[wrench.name])]
                    if met is None and read_so_far and max(read_so_far) > 15.0:
                        met = time.monotonic()
                    time.sleep(0.05)
                assert "stopped" not in node_log.read_text(), node_log.read_text()[-2000:]
                assert met is not None, "the tool never met the obstacle within 30 s of the tare"
                assert stop(n) == 0
        traces, limits, _ = read(log)
        lateral = np.abs(traces.wrench[traces.contact, :2]).max()
        with blamed_on_the_host(lost_time(robot_log, node_log, traces.t)):
            assert limits.fx_max - 5.0 < lateral <= limits.fx_max + 1.0, lateral  # met, and yielded to
        return lateral, limits

    lateral, limits = until_the_host_keeps_time(attempt)
    print(f"lateral {lateral:.2f} N read (Fmax {limits.fx_max:g})")


def test_a_killed_robot_is_stopped_within_two_ticks_and_the_node_says_why(tmp_path):
    """The robot process killed once the node has moved it for a second:
    the node, at its default stale-stream limit (one tick), commands zero
    within two ticks
    (the limit and the tick that finds it), stays at zero, and says why on
    its status topic, in its log and in its MCAP log."""
    runs = run_dirs(tmp_path)

    def attempt():
        here, log = next(runs)
        robot, node, robot_log, node_log = served(here, "circle", "-p", f"log:={log}")
        with Observer([topics.COMMANDS, topics.DIAGNOSTIC["status"]]) as seen, robot as r:
            wait_for(robot_log, "serving circle", 60, r)
            with node as n:
                with blamed_on_the_host(lambda: lost_time(node_log=node_log)):  # (the robot alive: a stop is a stall)
                    wait_for(node_log, "tared: running", 30, n)
                    # Until the observer has seen a second of the node's motion
                    # (50 commands not zero: its discovery of the node can
                    # take longer than the tare).
                    deadline = time.monotonic() + 15.0
                    while time.monotonic() < deadline and "stopped" not in node_log.read_text():
                        if sum(1 for _, m in list(seen.got[topics.COMMANDS.name]) if any(m.data)) >= 50:
                            break
                        time.sleep(0.05)
                    assert "stopped" not in node_log.read_text(), node_log.read_text()[-2000:]
                    assert time.monotonic() < deadline, "the observer saw no second of motion within 15 s"
                r.kill()
                killed = time.monotonic()
                r.wait(5.0)
                time.sleep(1.0)
                commands = [(t, np.array(m.data)) for t, m in seen.got[topics.COMMANDS.name]]
                status = [m.data for _, m in seen.got[topics.DIAGNOSTIC["status"].name]]
                assert stop(n) == 0
        after = [(t - killed, c) for t, c in commands if t > killed]
        moving_before = [c for t, c in commands if t <= killed][-1]
        assert np.abs(moving_before).max() > 1e-3  # it was moving when the robot died
        first_zero = next(t for t, c in after if not c.any())
        assert all(not c.any() for t, c in after if t >= first_zero)  # and stays at zero
        # The node's ticks as the observer saw them, the second before the kill to the zero.
        around = [t for t, _ in commands if killed - 1.0 <= t <= killed + first_zero]
        with blamed_on_the_host(lost_time(ticks=around)):
            assert first_zero <= 0.040 + 0.004, first_zero  # two ticks, and the robot's last cycle
        assert any("stale" in s and "joint_states" in s for s in status), status[-3:]
        assert "stopped, zero velocities: joint_states: stale" in node_log.read_text()
        traces, _, _ = read(log)
        assert any("stale" in f for f in traces.faults), traces.faults
        return first_zero

    first_zero = until_the_host_keeps_time(attempt)
    print(f"zero {1e3 * first_zero:.0f} ms after the kill")
