"""A Franka (FR3, Panda) through its own protocol: libfranka's Python
bindings (``pylibfranka``, ``pip install 'asmc[franka]'``), joint-velocity
control at 1 kHz around :class:`asmc.Driver`.

**Rates.** The controller ticks every :data:`CYCLES_PER_TICK` = 20 cycles
of the robot's clock (lost cycles counted: :func:`cycles_elapsed`; Ts =
20 ms, the period its presets are tuned for: the adaptive law (21) and the
chattering band (20) scale with Ts, so running it every 1 ms would be
another controller). Between ticks the command is q̈c integrated every
cycle by a 1 kHz :class:`asmc.VelocityCommand` within Franka's joint
velocity, acceleration and jerk limits (libfranka's
``include/franka/rate_limiting.h``: ``kMaxJointAcceleration``,
``kMaxJointJerk``; the velocity limits of Franka's "Robot and interface
specifications", in ``asmc/data/arms/panda.toml``): a command that is
continuous in velocity and acceleration, whose jerk stays within Franka's
(the FCI aborts on a discontinuity, franka_ros2 #127, libfranka #169).
Without clamping, the velocity at each tick equals the 50 Hz integrator's.

**Start and finish.** The motion starts from the arm's last commanded
velocity (``dq_d``: at rest, zero; the FCI judges continuity against it).
It first moves the joints to the controller's home posture at no more than
:data:`HOME_SPEED`, then runs the controller; on the
end of the run, a stop of the driver (a fault, a stale stream) or a
libfranka error, the command ramps to zero within the limits and the
motion ends with ``motion_finished``. An error is reported as it came;
automatic error recovery is never called.

**Setup.** Before it moves, the robot is given its collision
thresholds, the tool's load and the tool frame (:class:`Setup`), and the
tool pose it then reports is checked against the URDF's
(:func:`check_frames`): a URDF that is not the arm's is refused at rest.

**The wrench** is the robot's own estimate ``O_F_ext_hat_K``
(:func:`estimated_wrench`) or, where the robot has none (``franka-sim``),
a virtual plate (:mod:`asmc.robots.virtual`).

**Near a joint's stop** the FCI's velocity limit shrinks
(:mod:`asmc.robots.fr3`); :class:`Command` keeps to it, so a joint driven
towards its stop slows and stops short of it.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

import asmc
from asmc.robots import fr3
from asmc.robots import tool as tool_
from asmc.robots.virtual import VirtualPlate

#: The FCI's cycle, s.
CYCLE = 0.001
#: Controller ticks every this many cycles (Ts = 20 ms).
CYCLES_PER_TICK = 20
#: The joints' speed towards the home posture, rad/s.
HOME_SPEED = 0.3
#: Position kept from the joints' stops by the velocity envelope, rad.
STOP_CLEARANCE = 0.03
#: The time the 1 kHz command takes to come back inside the envelope, s.
BRAKE = 0.005
#: The share of the command's acceleration limit a joint brakes with
#: towards a stop (the rest is room for the jerk limit and the controller).
BRAKE_SHARE = 0.5
#: Cycles the motion holds its first command (the last one, ``dq_d``)
#: before it changes: measured against franka-sim, a change in the first
#: cycle or two trips the acceleration-discontinuity reflex even within the
#: jerk limit (its differencing has no history yet), three held cycles never.
START_HOLD = 3
#: Below the limits: the FCI judges discontinuities from differenced
#: commands, which rounding and a late cycle can push over an exact limit.
MARGIN = 0.9


#: The robot's Jacobian (its own model) must be the URDF's to within
#: this, m/s or rad/s per rad/s.
MODEL_TOLERANCE = 1e-3
#: States read after the robot first reports a new EE frame, before the
#: tool pose it reports is taken (franka-sim updates ``O_T_EE`` a cycle
#: after ``F_T_EE``).
SETTLE_STATES = 10
#: Where the controller's wrench comes from (:func:`run`).
WRENCH_SOURCES = ("virtual", "estimated")
#: libfranka's examples' collision thresholds (``examples/examples_common``
#: callers, e.g. ``generate_joint_velocity_motion.cpp``): joint torques,
#: N·m, and Cartesian forces and torques, N and N·m. Contact above them
#: is a reflex (the motion aborts).
EXAMPLE_TORQUE_THRESHOLDS = (20.0, 20.0, 18.0, 18.0, 16.0, 14.0, 12.0)
EXAMPLE_FORCE_THRESHOLDS = (20.0, 20.0, 20.0, 25.0, 25.0, 25.0)
#: The tool frame the robot reports (``O_T_EE``) must be the chain's tool
#: to within this, m and rad, or the URDF is not this arm's.
FRAME_TOLERANCE = (1e-3, 1e-2)


class FrankaError(RuntimeError):
    """The run could not start or was stopped; the message says why."""


@dataclass(frozen=True)
class Setup:
    """What is set on the robot before it moves: the collision thresholds
    (``setCollisionBehavior``; lower = upper, N·m and N), the tool's load
    (``setLoad``: mass, kg, centre of mass in the flange frame, m, inertia,
    kg·m²) and the end-effector frame (``setEE``: the tool frame in the
    flange frame, so that the robot's ``O_T_EE`` and ``O_F_ext_hat_K`` are
    the chain's tool's). :meth:`for_controller` makes the defaults."""

    torque_thresholds: tuple[float, ...]
    force_thresholds: tuple[float, ...]
    tool: tool_.Tool
    #: The URDF link that is the robot's flange frame F: ``panda_link8`` on a
    #: real arm; franka-sim reports ``link7``'s pose as the flange.
    flange: str = "panda_link8"

    @classmethod
    def for_controller(cls, controller: asmc.Asmc | asmc.Admittance, flange: str = "panda_link8") -> Setup:
        """The defaults for `controller` on the project's Panda: libfranka's
        example thresholds (:data:`EXAMPLE_TORQUE_THRESHOLDS`,
        :data:`EXAMPLE_FORCE_THRESHOLDS`) scaled up, all by one factor,
        until every force threshold is at least twice the largest force
        the controller holds or allows (``|Fz,ref|``, the lateral bounds):
        pressing is contact the robot must not take for a collision. The
        tool and its load are the URDF's (:func:`asmc.robots.tool.from_urdf`)."""
        from asmc.sim import arms

        targets = controller.force_targets
        largest = max(abs(v) for v in targets.values())
        scale = max(1.0, 2.0 * largest / min(EXAMPLE_FORCE_THRESHOLDS))
        panda = arms.load("panda")
        return cls(
            tuple(scale * t for t in EXAMPLE_TORQUE_THRESHOLDS),
            tuple(scale * f for f in EXAMPLE_FORCE_THRESHOLDS),
            tool_.from_urdf(panda.urdf, panda.base, flange, panda.tip),
            flange,
        )

    def flange_chain(self) -> asmc.Chain:
        """The URDF's chain from the base to the real arm's flange
        (``panda_link8``, whatever :attr:`flange` the robot reports)."""
        from asmc.sim import arms

        panda = arms.load("panda")
        return asmc.Chain.from_urdf(str(panda.urdf), panda.base, "panda_link8")

    def apply(self, robot):
        """Set it all on a ``pylibfranka.Robot`` (not in motion); the first
        state that reports the new EE frame."""
        robot.set_collision_behavior(
            list(self.torque_thresholds),
            list(self.torque_thresholds),
            list(self.force_thresholds),
            list(self.force_thresholds),
        )
        t = self.tool
        robot.set_load(t.mass, t.com.tolist(), t.inertia.flatten(order="F").tolist())
        f_t_ne = np.array(robot.read_once().F_T_NE).reshape(4, 4, order="F")
        robot.set_EE((np.linalg.inv(f_t_ne) @ t.flange_to_tool).flatten(order="F").tolist())
        # The state that reports the new frame (the next one or two may not yet).
        deadline = time.monotonic() + 1.0
        while True:
            state = robot.read_once()
            f_t_ee = np.array(state.F_T_EE).reshape(4, 4, order="F")
            if np.abs(f_t_ee - t.flange_to_tool).max() < 1e-6:
                for _ in range(SETTLE_STATES):  # and O_T_EE after it (franka-sim: a cycle later)
                    state = robot.read_once()
                return state
            if time.monotonic() > deadline:
                raise FrankaError(f"the robot does not report the EE frame it was given (F_T_EE {f_t_ee.tolist()})")


def check_model(model, state, flange: asmc.Chain) -> float:
    """The largest difference between the robot's own model of its arm
    (libfranka's ``zeroJacobian`` of the EE frame, from the URDF the robot
    serves) and the URDF's, `flange` (the chain from the base to the real
    flange, ``panda_link8``) with the robot's ``F_T_EE`` on it, m/s or rad/s
    per rad/s; raises :class:`FrankaError` beyond :data:`MODEL_TOLERANCE`.
    Independent of where the robot says its tool is (:func:`check_frames`)."""
    q = np.array(state.q)
    k = flange.kinematics(q)
    f_t_ee = np.array(state.F_T_EE).reshape(4, 4, order="F")
    j = k.jacobian_base.copy()
    arm = k.rotation @ f_t_ee[:3, 3]  # flange to EE, base axes: v_ee = v_f + ω × arm
    j[:3] -= np.cross(arm, j[3:].T).T
    theirs = np.array(model.zero_jacobian(state)).reshape(6, 7, order="F")
    error = float(np.abs(theirs - j).max())
    if error > MODEL_TOLERANCE:
        raise FrankaError(
            f"the robot's model of the arm (its Jacobian) differs from the URDF's by {error:.3g}: "
            "the URDF is not this arm's"
        )
    return error


def check_frames(state, chain: asmc.Chain) -> tuple[float, float]:
    """The distance (m) and angle (rad) between the robot's end-effector
    pose ``O_T_EE`` and the chain's tool at the measured q; raises
    :class:`FrankaError` beyond :data:`FRAME_TOLERANCE`: the URDF is not
    this arm's, or the EE frame (:class:`Setup`) is not set."""
    o_t_ee = np.array(state.O_T_EE).reshape(4, 4, order="F")
    p, r = chain.pose(np.array(state.q))
    distance = float(np.linalg.norm(o_t_ee[:3, 3] - p))
    angle = float(np.arccos(np.clip((np.trace(r.T @ o_t_ee[:3, :3]) - 1.0) / 2.0, -1.0, 1.0)))
    if distance > FRAME_TOLERANCE[0] or angle > FRAME_TOLERANCE[1]:
        raise FrankaError(
            f"the robot's end effector (O_T_EE) is {distance * 1e3:.1f} mm and {np.degrees(angle):.2f}° "
            f"from the URDF's tool at the same joint angles: the URDF is not this arm's, or its flange "
            f"is not the robot's (Setup.flange)"
        )
    return distance, angle


@dataclass
class FrankaRun:
    """What a run did, cycle by cycle and tick by tick."""

    #: Cycles written, and those that came late (libfranka's period > 1 ms).
    cycles: int = 0
    late: int = 0
    #: Cycles lost (libfranka's period counts more than one cycle).
    lost: int = 0
    #: Time from ``readOnce`` to ``writeOnce`` of every cycle, s.
    compute: list[float] = field(default_factory=list)
    #: Per controller tick: time (s), the wrench the controller read (tool
    #: frame), the phase, the velocity command (rad/s).
    t: list[float] = field(default_factory=list)
    wrench: list[np.ndarray] = field(default_factory=list)
    contact: list[bool] = field(default_factory=list)
    command: list[np.ndarray] = field(default_factory=list)
    #: How the run ended: None, or the driver's stop reason / libfranka's error.
    stop: str | None = None

    def fz_error_rms(self, fz_ref: float, since: float = 0.0) -> float:
        """RMS of Fz − fz_ref over the ticks in contact after `since` s, N."""
        fz = np.array([w[2] for w, c, t in zip(self.wrench, self.contact, self.t, strict=True) if c and t >= since])
        return float(np.sqrt(np.mean((fz - fz_ref) ** 2))) if len(fz) else float("nan")


def estimated_wrench(state) -> tuple[np.ndarray, np.ndarray]:
    """The environment's wrench on the robot from a Franka's own estimate,
    ``O_F_ext_hat_K`` (base frame, about the stiffness frame ``K``, which
    is the end effector's unless set otherwise), and the point it is
    about, for :class:`asmc.Driver`'s base-frame input (``wrench_at``)."""
    o_t_k = np.array(state.O_T_EE).reshape(4, 4, order="F")  # column-major
    return np.array(state.O_F_ext_hat_K), o_t_k[:3, 3].copy()


def run(
    host: str,
    controller: asmc.Asmc | asmc.Admittance,
    chain: asmc.Chain,
    reference: Callable[[float, np.ndarray], np.ndarray],
    duration: float,
    *,
    plate_gap: float = 0.005,
    wall: float | None = None,
    realtime: bool = True,
    recorder: asmc.Recorder | None = None,
    setup: Setup | None = None,
    wrench: str = "virtual",
) -> FrankaRun:
    """Drive the Franka at `host` with `controller` (its ``posture.q0`` the
    home it moves to first) for `duration` s of control, the reference
    `reference(t, p0)` (p0: the tool pose at home), pressing on a virtual
    plate `plate_gap` m below the tool at home (with a `wall` across x at
    that offset from the tool at home, :class:`VirtualPlate`). `realtime`: libfranka's
    real-time check (off against franka-sim on a kernel without real-time
    scheduling). `setup` (default :meth:`Setup.for_controller`) is set on
    the robot first, then its tool frame checked against the chain's
    (:func:`check_frames`). `wrench`: the source of the wrench, ``"virtual"``
    (the plate) or ``"estimated"`` (the robot's ``O_F_ext_hat_K``,
    :func:`estimated_wrench`). Raises :class:`FrankaError` if it cannot
    connect or start; a stop during the run ends it (``FrankaRun.stop``),
    the arm at rest."""
    import pylibfranka as pf

    if wrench not in WRENCH_SOURCES:
        raise FrankaError(f"wrench: {wrench!r} is not one of {', '.join(WRENCH_SOURCES)}")
    try:
        robot = pf.Robot(host, pf.RealtimeConfig.kEnforce if realtime else pf.RealtimeConfig.kIgnore)
    except Exception as e:  # a bad host, a refused connection
        raise FrankaError(f"could not connect to the Franka at {host}: {type(e).__name__}: {e}") from None
    setup = setup or Setup.for_controller(controller)
    try:
        state = setup.apply(robot)
        check_model(robot.load_model(), state, setup.flange_chain())
        check_frames(state, chain)
    except FrankaError:
        raise
    except Exception as e:  # the robot refused a setting
        raise FrankaError(f"the Franka at {host} refused its setup: {type(e).__name__}: {e}") from None
    fine = Command(chain)
    driver = asmc.Driver(controller, command(chain, controller.ts))
    home = np.array(controller.config["posture.q0"], dtype=float)
    out = FrankaRun()
    try:
        active = robot.start_joint_velocity_control(pf.ControllerMode.JointImpedance)
        _move_home(active, fine, home, out)
        plate = None if wrench == "estimated" else (plate_gap, wall)
        _control(active, fine, driver, chain, reference, duration, plate, out, recorder)
    except Exception as e:  # libfranka's ControlException, a comm violation, …
        out.stop = out.stop or f"{type(e).__name__}: {e}"
    finally:
        try:
            robot.stop()
        except Exception:  # the connection may be gone already
            pass
    return out


def joint_limits() -> tuple[np.ndarray, np.ndarray]:
    """The joint acceleration (rad/s²) and jerk (rad/s³) limits an FR3 and
    a Panda both accept: the element-wise smaller of the FR3's
    (:data:`asmc.robots.fr3.ACCELERATION`, :data:`~asmc.robots.fr3.JERK`)
    and the Panda's (libfranka's ``kMaxJointAcceleration``,
    ``kMaxJointJerk``, ``asmc/data/arms/panda.toml``), times :data:`MARGIN`."""
    from asmc.sim import arms

    panda = arms.load("panda")
    assert panda.max_acceleration is not None and panda.max_jerk is not None  # the Panda publishes both
    return MARGIN * np.minimum(fr3.ACCELERATION, panda.max_acceleration), MARGIN * np.minimum(fr3.JERK, panda.max_jerk)


def command(chain: asmc.Chain, ts: float) -> asmc.VelocityCommand:
    """The velocity command at period `ts` (s) within the joints' velocity
    limits (the URDF's) and :func:`joint_limits`."""
    acceleration, jerk = joint_limits()
    return asmc.VelocityCommand(chain, ts, acceleration, max_jerk=jerk)


class Command:
    """The 1 kHz joint velocity command a Franka accepts: :func:`command`
    (continuous velocity and acceleration, jerk within the limits) whose
    requested acceleration is first limited so that the velocity stays
    inside the FR3's position-dependent envelope (:func:`asmc.robots.fr3.envelope`
    at the measured q, times :data:`MARGIN`, :data:`STOP_CLEARANCE` from the
    stops of the chain's and the FR3's ranges): a joint driven towards a
    stop slows down and stops short of it instead of aborting the motion.

    Example::

        cmd = Command(chain)
        cmd.hold(np.array(state.dq_d))      # the first cycle
        v = cmd.update(np.array(state.q), qdd)  # every cycle after
    """

    def __init__(self, chain: asmc.Chain) -> None:
        self.inner = command(chain, CYCLE)
        # The chain's (URDF) range within the FR3's, STOP_CLEARANCE inside.
        lo = np.maximum(fr3.POSITION[:, 0], chain.lower_limits) + STOP_CLEARANCE
        hi = np.minimum(fr3.POSITION[:, 1], chain.upper_limits) - STOP_CLEARANCE
        # Where the FR3's envelope closes there (its velocity offset short
        # of the stop), and the deceleration this command brakes towards it.
        closes = fr3.VELOCITY_OFFSET**2 / (2 * fr3.DECELERATION)
        acceleration, jerk = joint_limits()
        self._half_over_jerk = 0.5 / jerk
        brake, d = BRAKE_SHARE * acceleration, fr3.DECELERATION
        # The four ramps √(max(0, k q + c)), one row each: the FR3's towards
        # the upper and the lower stop, this command's braking to where the
        # FR3's close (envelope(), in a form that costs a few array operations).
        self._k = np.array([-2 * d, 2 * d, -2 * brake, 2 * brake])
        self._c = np.array([2 * d * hi, -2 * d * lo, 2 * brake * (hi - closes), -2 * brake * (lo + closes)])
        self._cap = MARGIN * np.minimum(fr3.MAX_VELOCITY, chain.velocity_limits)

    @property
    def velocity(self) -> np.ndarray:
        """The current command, rad/s."""
        return self.inner.command

    @property
    def at_rest(self) -> bool:
        return self.inner.at_rest

    def hold(self, dq_d: np.ndarray) -> None:
        """Start from the arm's last command (``dq_d``)."""
        self.inner.hold(dq_d)

    def envelope(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The velocity range this command keeps to at `q`, rad/s: the
        FR3's envelope, and within it the speed from which the joint stops
        where that envelope closes at :data:`BRAKE_SHARE` of the command's
        acceleration limit (the FR3 asks for up to 17 rad/s² on joints 5
        and 7 where this command has 9)."""
        ramps = np.sqrt(np.maximum(0.0, self._k * q + self._c))
        fr3_ramps = MARGIN * np.maximum(0.0, ramps[:2] - fr3.VELOCITY_OFFSET)
        limit = np.minimum(np.minimum(fr3_ramps, ramps[2:]), self._cap)
        return -limit[1], limit[0]

    def update(self, q: np.ndarray, qdd: np.ndarray, cycles: int = 1) -> np.ndarray:
        """The command `cycles` cycles on (:func:`cycles_elapsed`: more than
        one after lost cycles) for the acceleration `qdd` (rad/s²) at the
        measured `q`: `qdd` itself where the envelope allows it, else the
        acceleration back into the envelope within :data:`BRAKE`."""
        lower, upper = self.envelope(q)
        for _ in range(cycles):
            # The velocity the joint reaches if its acceleration is taken
            # back to 0 at the jerk limit from now: what must stay inside.
            a = self.inner.acceleration
            v = self.inner.command + a * np.abs(a) * self._half_over_jerk
            self.inner.update(np.minimum(np.maximum(qdd, (lower - v) / BRAKE), (upper - v) / BRAKE))
        return self.inner.command

    def stop(self, cycles: int = 1) -> np.ndarray:
        """The ramp to rest, `cycles` cycles on."""
        for _ in range(cycles):
            self.inner.stop()
        return self.inner.command


def cycles_elapsed(period) -> int:
    """How many 1 ms cycles the robot's clock moved since the last
    ``readOnce`` (its ``Duration``; at least 1). More than one when cycles
    were lost: the command must move on by as many (:meth:`Command.update`),
    or the robot differences a one-cycle step over several and sees the
    acceleration drop and jump back, a jerk past its limit (franka-sim's
    ``joint_motion_generator_acceleration_discontinuity`` after 3 lost
    cycles on a loaded host)."""
    return max(1, round(period.to_sec() / CYCLE))


def _cycle(active, out: FrankaRun):
    """One readOnce, its lateness counted: the state, when it came, and
    :func:`cycles_elapsed`."""
    state, period = active.readOnce()
    steps = cycles_elapsed(period)
    out.cycles += 1
    if steps > 1:
        out.late += 1
        out.lost += steps - 1
    return state, time.perf_counter(), steps


def _write(active, command: np.ndarray, out: FrankaRun, started: float, finished: bool = False) -> None:
    import pylibfranka as pf

    cmd = pf.JointVelocities(command.tolist())
    cmd.motion_finished = finished
    active.writeOnce(cmd)
    out.compute.append(time.perf_counter() - started)


def _move_home(active, fine: Command, home: np.ndarray, out: FrankaRun) -> None:
    """Joints to `home` at ≤ HOME_SPEED, then still (a proportional
    velocity, through the jerk-limited command)."""
    for n in range(int(30.0 / CYCLE)):
        state, started, steps = _cycle(active, out)  # (one readOnce, one writeOnce a cycle)
        if n == 0:  # start from the last command: the FCI checks continuity against it
            fine.hold(np.array(state.dq_d))
        q, dq = np.array(state.q), np.array(state.dq)
        error = home - q
        target = np.clip(2.0 * error, -HOME_SPEED, HOME_SPEED)
        if n >= START_HOLD:  # on by as many cycles as the robot's clock moved
            fine.update(q, (target - fine.velocity) / (5 * CYCLE), steps)
        _write(active, fine.velocity, out, started)
        if np.abs(error).max() < 2e-3 and np.abs(dq).max() < 2e-3:
            return
    raise FrankaError("the arm did not reach the home posture in 30 s")


def _control(active, fine, driver, chain, reference, duration, plate, out, recorder) -> None:
    """The controller's run, then the ramp to rest and motion_finished.
    The controller ticks on the robot's clock: at every
    :data:`CYCLES_PER_TICK`-th cycle the robot counted (lost cycles
    included), its time that tick's."""
    state, started, steps = _cycle(active, out)
    q0 = np.array(state.q)
    p0 = chain.kinematics(q0).pose_vector
    virtual = None if plate is None else VirtualPlate(chain, q0, gap=plate[0], wall=plate[1])
    driver.hold(fine.velocity)
    qdd = np.zeros(len(q0))
    ticks = round(duration / (CYCLE * CYCLES_PER_TICK))
    cycle, next_tick = 0, 0  # the robot's cycles since the start, and the next tick's
    stopping = False
    while True:
        if cycle >= next_tick and not stopping:
            tick = cycle // CYCLES_PER_TICK
            next_tick = (tick + 1) * CYCLES_PER_TICK
            q, dq = np.array(state.q), np.array(state.dq)
            t = tick * CYCLE * CYCLES_PER_TICK
            wrench, at = estimated_wrench(state) if virtual is None else virtual.wrench(q, dq)
            _, diag = driver.tick(q, dq, wrench, reference(t, p0), wrench_at=at)  # (its 50 Hz command: unused)
            if diag is None or tick >= ticks:
                stopping = True
                if diag is None:
                    out.stop = driver.stop_reason
            else:
                qdd = diag.qdd
                out.t.append(t)
                out.wrench.append(diag.wrench)
                out.contact.append(diag.phase == "contact")
                out.command.append(fine.velocity.copy())
                if recorder is not None:
                    recorder.record(t, diag, fine.velocity)
        # The command moves on by as many cycles as the robot's clock did (_cycle).
        if stopping:
            fine.stop(steps)
            _write(active, fine.velocity, out, started, finished=fine.at_rest)
            if fine.at_rest:
                return
        else:
            _write(active, fine.update(np.array(state.q), qdd, steps), out, started)
        state, started, steps = _cycle(active, out)
        cycle += steps
