"""What a Franka run keeps to and sets, without a robot: the FR3's
position-dependent velocity envelope and the 1 kHz command that keeps to
it (on an ideal arm, q integrating the command), the tool frame and load
read from the URDF, the collision thresholds. (The same against
franka-sim's enforcement: tests/test_franka.py.)"""

from __future__ import annotations

import numpy as np
import pytest

import asmc
from asmc.robots import fr3, franka, tool
from asmc.sim import Scenario, arms

PANDA = arms.load("panda")


def chain() -> asmc.Chain:
    return PANDA.chain()


def test_the_envelope_is_the_joints_speed_in_mid_range_and_zero_at_the_stops():
    mid = fr3.POSITION.mean(axis=1)
    lower, upper = fr3.envelope(mid)
    np.testing.assert_array_equal(upper, fr3.MAX_VELOCITY)
    np.testing.assert_array_equal(lower, -fr3.MAX_VELOCITY)
    lower, upper = fr3.envelope(fr3.POSITION[:, 1])  # at the upper stops: no further
    np.testing.assert_array_equal(upper, 0.0)
    assert (lower < -1.0).all()  # and back freely
    lower, upper = fr3.envelope(fr3.POSITION[:, 0])
    np.testing.assert_array_equal(lower, 0.0)


def test_the_envelope_lets_a_joint_stop_at_its_deceleration_limit():
    """At d from the stop the limit is √(2 a d) − offset: from there, at
    the deceleration limit, the joint comes to rest before the stop."""
    d = 0.2
    q = fr3.POSITION[:, 1] - d
    _, upper = fr3.envelope(q)
    expected = np.minimum(fr3.MAX_VELOCITY, np.sqrt(2 * fr3.DECELERATION * d) - fr3.VELOCITY_OFFSET)
    np.testing.assert_allclose(upper, expected)
    assert (upper**2 / (2 * fr3.DECELERATION) < d).all()


def test_the_envelope_is_the_intersection_with_the_urdfs_range():
    c = chain()
    position = np.column_stack([c.lower_limits, c.upper_limits])
    q = np.array(PANDA.home)
    q[5] = 0.6  # the Panda's joint 6 may go to −0.0175; the FR3's only to 0.5409
    lower, upper = fr3.envelope(q, position, c.velocity_limits)
    assert lower[5] > -0.5 and upper[5] == pytest.approx(min(2.61, 4.18))
    assert (upper <= c.velocity_limits).all()


def test_the_commands_envelope_is_within_the_fr3s_everywhere():
    c = chain()
    cmd = franka.Command(c)
    position = np.column_stack([c.lower_limits, c.upper_limits])
    rng = np.random.default_rng(7)
    lo, hi = np.maximum(fr3.POSITION[:, 0], c.lower_limits), np.minimum(fr3.POSITION[:, 1], c.upper_limits)
    for q in rng.uniform(lo, hi, (500, 7)):
        lower, upper = cmd.envelope(q)
        fr3_lower, fr3_upper = fr3.envelope(q, position, c.velocity_limits)
        assert (upper <= fr3_upper).all() and (lower >= fr3_lower).all()
        assert (upper >= 0).all() and (lower <= 0).all()
    lower, upper = cmd.envelope(np.array(PANDA.home))  # and in mid-range the joints' own speed, times the margin
    np.testing.assert_allclose(upper, franka.MARGIN * np.minimum(fr3.MAX_VELOCITY, c.velocity_limits))


def drive_towards_the_stops(cmd: franka.Command, q: np.ndarray, qdd: np.ndarray, seconds: float):
    """An ideal arm (q integrates the command) under `qdd` for `seconds`;
    yields q and the command each cycle."""
    cmd.hold(np.zeros(7))
    for _ in range(int(seconds / franka.CYCLE)):
        v = cmd.update(q, qdd).copy()
        q = q + franka.CYCLE * v
        yield q, v


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_franka_command_slows_every_joint_into_its_envelope_and_stops_short_of_the_stop(sign):
    """Every joint pushed at full acceleration towards a stop for 3 s: the
    command never leaves the FR3's envelope (unscaled: the FCI's) by more
    than the FCI's tolerance, and each joint comes to rest before its stop;
    the jerk stays within the limit."""
    c = chain()
    cmd = franka.Command(c)
    position = np.column_stack([c.lower_limits, c.upper_limits])
    accelerations, outside = [], 0.0
    for q, v in drive_towards_the_stops(cmd, np.array(PANDA.home), np.full(7, sign * 100.0), 3.0):
        lower, upper = fr3.envelope(q - franka.CYCLE * v, position, c.velocity_limits)  # at the q it was sent at
        outside = max(outside, float(np.max(v - upper)), float(np.max(lower - v)))
        accelerations.append(cmd.inner.acceleration.copy())
    assert outside <= 0.0, f"the command left the envelope by {outside} rad/s"
    assert np.abs(v).max() < 1e-5, v  # at rest (to within a creep), pressed against the envelope's end
    lo, hi = np.maximum(fr3.POSITION[:, 0], position[:, 0]), np.minimum(fr3.POSITION[:, 1], position[:, 1])
    assert ((q > lo) & (q < hi)).all(), q
    jerk = np.abs(np.diff(np.array(accelerations), axis=0)).max(axis=0) / franka.CYCLE
    assert (jerk <= franka.MARGIN * fr3.JERK * (1 + 1e-9)).all(), jerk


def test_without_the_envelope_the_same_push_would_leave_it():
    """The test above can fail: the plain command under the same push runs
    joint 1 past its envelope."""
    c = chain()
    plain = franka.command(c, franka.CYCLE)
    q = np.array(PANDA.home)
    worst = 0.0
    for _ in range(3000):
        v = plain.update(np.full(7, 100.0)).copy()
        _, upper = fr3.envelope(q)
        worst = max(worst, float(np.max(v - upper)))
        q = q + franka.CYCLE * v
    assert worst > 0.5


def test_the_tool_is_the_urdfs_sensor_and_tool_beyond_the_flange():
    t = tool.from_urdf(PANDA.urdf, PANDA.base, "panda_link8", PANDA.tip)
    # urdf/panda.urdf: the sensor 21.6 mm and the tool face 10 mm beyond the flange
    np.testing.assert_allclose(t.flange_to_tool, np.eye(4) + np.pad([[0.0316]], ((2, 1), (3, 0)))[:4, :4], atol=1e-12)
    sensor, tool_ = (0.0634, 0.0108), (0.0499, 0.0266)  # mass, kg; centre of mass along z, m
    assert t.mass == pytest.approx(sensor[0] + tool_[0])
    np.testing.assert_allclose(t.com, [0, 0, (sensor[0] * sensor[1] + tool_[0] * tool_[1]) / t.mass], atol=1e-12)
    # the inertia about the joint centre of mass: each link's own plus m d² off the axis
    izz = 4.953e-06 + 1.5377e-05
    ixx = 4.942e-06 + 8.105e-06 + sensor[0] * (sensor[1] - t.com[2]) ** 2 + tool_[0] * (tool_[1] - t.com[2]) ** 2
    np.testing.assert_allclose(np.diag(t.inertia), [ixx, ixx, izz], rtol=1e-9)
    # its frame against the chains' own poses at another posture
    q = np.array(PANDA.home) + 0.3
    p, r = chain().pose(q)
    pf, rf = asmc.Chain.from_urdf(str(PANDA.urdf), PANDA.base, "panda_link8").pose(q)
    np.testing.assert_allclose(pf + rf @ t.flange_to_tool[:3, 3], p, atol=1e-12)
    np.testing.assert_allclose(rf @ t.flange_to_tool[:3, :3], r, atol=1e-12)


def test_a_tool_behind_a_moving_joint_is_refused():
    with pytest.raises(tool.ToolError, match="panda_joint7 moves"):
        tool.from_urdf(PANDA.urdf, PANDA.base, "panda_link5", PANDA.tip)


def test_the_collision_thresholds_leave_room_for_the_contact_the_controller_holds():
    s = Scenario.load("circle-panda")
    ctl = asmc.Asmc(chain(), s.controller_config())
    setup = franka.Setup.for_controller(ctl)
    # |Fz,ref| 15 N, the lateral bounds 20 N: every force threshold at least 40 N
    assert min(setup.force_thresholds) == pytest.approx(2 * 20.0)
    ratio = np.array(setup.torque_thresholds) / franka.EXAMPLE_TORQUE_THRESHOLDS
    np.testing.assert_allclose(ratio, 2.0)
    assert setup.flange == "panda_link8" and setup.tool.mass > 0


class LossyFci:
    """An FCI connection that answers ``readOnce`` with the arm where the
    commands put it (each applied for the cycles the clock moved) and loses
    `lose` cycles every `every` reads; it keeps every command written with
    the cycles since the one before."""

    def __init__(self, q: np.ndarray, every: int = 7, lose: int = 3):
        self.q, self.dq = q.copy(), np.zeros(len(q))
        self.every, self.lose, self.reads = every, lose, 0
        self.written: list[tuple[int, np.ndarray]] = []
        self.cycles = 1
        #: The robot's clock: cycles since the start, lost ones included.
        self.clock = 0

    def readOnce(self):
        import types

        self.reads += 1
        self.cycles = 1 + (self.lose if self.reads > 5 and self.reads % self.every == 0 else 0)
        self.clock += self.cycles
        self.q = self.q + self.dq * 1e-3 * self.cycles
        state = types.SimpleNamespace(q=self.q.tolist(), dq=self.dq.tolist(), dq_d=self.dq.tolist())
        return state, types.SimpleNamespace(to_sec=lambda: 1e-3 * self.cycles)

    def writeOnce(self, cmd) -> None:
        self.dq = np.array(cmd.dq)
        self.written.append((self.cycles, self.dq.copy()))


def differenced_jerk(written: list[tuple[int, np.ndarray]]) -> float:
    """The largest jerk the robot differences from the commands, each over
    the cycles between it and the one before (as the FCI and franka-sim do)."""
    jerk, last_v, last_a = 0.0, written[0][1], np.zeros(7)
    for cycles, v in written[1:]:
        a = (v - last_v) / (1e-3 * cycles)
        jerk = max(jerk, float(np.abs((a - last_a) / (1e-3 * cycles)).max()))
        last_v, last_a = v, a
    return jerk


def test_the_command_moves_on_by_the_cycles_lost_so_the_robot_sees_no_jerk_step():
    """Three cycles lost every seven: the move home's command is advanced
    by every cycle the robot's clock moved, so the jerk the robot takes
    from it stays within the command's own limit (without it, a one-cycle
    step differenced over four cycles reads as an acceleration drop: the
    reflex franka-sim raised on a loaded host)."""
    pytest.importorskip("pylibfranka")
    chain = arms.load("panda").chain()
    home = np.array(Scenario.load("circle-panda").resolve().config["posture.q0"])
    fci = LossyFci(home - 0.2)
    out = franka.FrankaRun()
    franka._move_home(fci, franka.Command(chain), home, out)
    assert np.abs(fci.q - home).max() < 3e-3  # it got there
    assert out.lost > 100 and out.cycles == len(fci.written)
    _, jerk = franka.joint_limits()
    assert differenced_jerk(fci.written) <= 1.01 * jerk.max(), differenced_jerk(fci.written)


def test_the_controller_ticks_on_the_robots_clock_when_cycles_are_lost():
    """Three cycles lost every seven reads: the controller still ticks
    every 20 of the robot's cycles (Ts = 20 ms of the robot's time, the
    period the law is tuned for), not every 20 reads (28.6 ms here), and
    the ramp to rest at the end keeps the robot's jerk limit."""
    pytest.importorskip("pylibfranka")
    scenario = Scenario.load("circle-panda")
    chain = arms.load("panda").chain()
    ctl = asmc.Asmc(chain, scenario.controller_config())
    home = np.array(scenario.resolve().config["posture.q0"])
    fci = LossyFci(home)
    fine = franka.Command(chain)
    fine.hold(np.zeros(7))
    driver = asmc.Driver(ctl, franka.command(chain, ctl.ts))
    ticks: list[int] = []

    class Clocked:  # a recorder that notes the robot's clock at each tick
        def record(self, t, diag, command):
            ticks.append(fci.clock)

    out = franka.FrankaRun()
    franka._control(fci, fine, driver, chain, lambda t, p0: p0, 2.0, (0.005, None), out, Clocked())
    assert out.stop is None and len(out.t) == len(ticks) == 100
    assert out.lost > 200  # cycles were lost all along
    ideal = franka.CYCLES_PER_TICK * np.arange(len(ticks)) + ticks[0]
    # Each tick at the first read on or after its cycle: at most the 3 lost late.
    assert np.all((ticks >= ideal) & (ticks <= ideal + fci.lose)), np.array(ticks) - ideal
    assert fine.at_rest
    _, jerk = franka.joint_limits()
    assert differenced_jerk(fci.written) <= 1.01 * jerk.max(), differenced_jerk(fci.written)
