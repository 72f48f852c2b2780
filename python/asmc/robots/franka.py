"""A Franka (FR3, Panda) through its own protocol: libfranka's Python
bindings (``pylibfranka``, ``pip install 'asmc[franka]'``), joint-velocity
control at 1 kHz around :class:`asmc.Driver`.

**Rates.** The controller ticks every :data:`CYCLES_PER_TICK` = 20 cycles
(Ts = 20 ms, the period its presets are tuned for: the adaptive law (21)
and the chattering band (20) scale with Ts, so running it every 1 ms would
be another controller). Between ticks the command is q̈c integrated every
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

This first version drives the plate of :mod:`asmc.robots.virtual` (a
robot without a wrench estimate, as ``franka-sim``); ``O_F_ext_hat_K`` as
the wrench source is :func:`estimated_wrench`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

import asmc
from asmc.robots.virtual import VirtualPlate

#: The FCI's cycle, s.
CYCLE = 0.001
#: Controller ticks every this many cycles (Ts = 20 ms).
CYCLES_PER_TICK = 20
#: The joints' speed towards the home posture, rad/s.
HOME_SPEED = 0.3
#: Joint acceleration (rad/s²) and jerk (rad/s³) limits a command must keep,
#: for an FR3 and a Panda alike: the element-wise smaller of the FR3's
#: (10 rad/s², 5000 rad/s³ on every joint: Franka's FR3 "Robot and interface
#: specifications", as franka-sim's ``limits/tables.py`` enforces them) and
#: the Panda's (libfranka's ``kMaxJointAcceleration``, ``kMaxJointJerk``,
#: ``asmc/data/arms/panda.toml``), times :data:`MARGIN`.
FR3_ACCELERATION = (10.0,) * 7
FR3_JERK = (5000.0,) * 7
#: Cycles the motion holds its first command (the last one, ``dq_d``)
#: before it changes: measured against franka-sim, a change in the first
#: cycle or two trips the acceleration-discontinuity reflex even within the
#: jerk limit (its differencing has no history yet), three held cycles never.
START_HOLD = 3
#: Below the limits: the FCI judges discontinuities from differenced
#: commands, which rounding and a late cycle can push over an exact limit.
MARGIN = 0.9


class FrankaError(RuntimeError):
    """The run could not start or was stopped; the message says why."""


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
) -> FrankaRun:
    """Drive the Franka at `host` with `controller` (its ``posture.q0`` the
    home it moves to first) for `duration` s of control, the reference
    `reference(t, p0)` (p0: the tool pose at home), pressing on a virtual
    plate `plate_gap` m below the tool at home (with a `wall` across x at
    that offset from the tool at home, :class:`VirtualPlate`). `realtime`: libfranka's
    real-time check (off against franka-sim on a kernel without real-time
    scheduling). Raises :class:`FrankaError` if it cannot connect or start;
    a stop during the run ends it (``FrankaRun.stop``), the arm at rest."""
    import pylibfranka as pf

    try:
        robot = pf.Robot(host, pf.RealtimeConfig.kEnforce if realtime else pf.RealtimeConfig.kIgnore)
    except Exception as e:  # a bad host, a refused connection
        raise FrankaError(f"could not connect to the Franka at {host}: {type(e).__name__}: {e}") from None
    fine = command(chain, CYCLE)
    driver = asmc.Driver(controller, command(chain, controller.ts))
    home = np.array(controller.config["posture.q0"], dtype=float)
    out = FrankaRun()
    try:
        active = robot.start_joint_velocity_control(pf.ControllerMode.JointImpedance)
        _move_home(active, fine, home, out)
        _control(active, fine, driver, chain, reference, duration, (plate_gap, wall), out, recorder)
    except Exception as e:  # libfranka's ControlException, a comm violation, …
        out.stop = out.stop or f"{type(e).__name__}: {e}"
    finally:
        try:
            robot.stop()
        except Exception:  # the connection may be gone already
            pass
    return out


def command(chain: asmc.Chain, ts: float) -> asmc.VelocityCommand:
    """The velocity command at period `ts` (s) within the joints' velocity
    limits (the URDF's), and the acceleration and jerk limits an FR3 and a
    Panda both accept (:data:`FR3_ACCELERATION`, :data:`FR3_JERK`)."""
    from asmc.sim import arms

    panda = arms.load("panda")
    assert panda.max_acceleration is not None and panda.max_jerk is not None  # the Panda publishes both
    acc = MARGIN * np.minimum(FR3_ACCELERATION, panda.max_acceleration)
    jerk = MARGIN * np.minimum(FR3_JERK, panda.max_jerk)
    return asmc.VelocityCommand(chain, ts, acc, max_jerk=jerk)


def _cycle(active, out: FrankaRun):
    """One readOnce, its lateness counted."""
    state, period = active.readOnce()
    steps = round(period.to_sec() / CYCLE)
    out.cycles += 1
    if steps > 1:
        out.late += 1
        out.lost += steps - 1
    return state, time.perf_counter()


def _write(active, command: np.ndarray, out: FrankaRun, started: float, finished: bool = False) -> None:
    import pylibfranka as pf

    cmd = pf.JointVelocities(command.tolist())
    cmd.motion_finished = finished
    active.writeOnce(cmd)
    out.compute.append(time.perf_counter() - started)


def _move_home(active, fine: asmc.VelocityCommand, home: np.ndarray, out: FrankaRun) -> None:
    """Joints to `home` at ≤ HOME_SPEED, then still (a proportional
    velocity, through the jerk-limited command)."""
    for n in range(int(30.0 / CYCLE)):
        state, started = _cycle(active, out)  # (one readOnce, one writeOnce a cycle)
        if n == 0:  # start from the last command: the FCI checks continuity against it
            fine.hold(np.array(state.dq_d))
        q, dq = np.array(state.q), np.array(state.dq)
        error = home - q
        target = np.clip(2.0 * error, -HOME_SPEED, HOME_SPEED)
        command = fine.update((target - fine.command) / (5 * CYCLE)) if n >= START_HOLD else fine.command
        _write(active, command, out, started)
        if np.abs(error).max() < 2e-3 and np.abs(dq).max() < 2e-3:
            return
    raise FrankaError("the arm did not reach the home posture in 30 s")


def _control(active, fine, driver, chain, reference, duration, plate, out, recorder) -> None:
    """The controller's run, then the ramp to rest and motion_finished."""
    state, started = _cycle(active, out)
    q0 = np.array(state.q)
    p0 = chain.kinematics(q0).pose_vector
    plate = VirtualPlate(chain, q0, gap=plate[0], wall=plate[1])
    driver.hold(fine.command)
    qdd = np.zeros(len(q0))
    ticks = round(duration / (CYCLE * CYCLES_PER_TICK))
    cycle = 0
    stopping = False
    while True:
        if cycle % CYCLES_PER_TICK == 0 and not stopping:
            tick = cycle // CYCLES_PER_TICK
            q, dq = np.array(state.q), np.array(state.dq)
            t = tick * CYCLE * CYCLES_PER_TICK
            wrench, at = plate.wrench(q, dq)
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
                out.command.append(fine.command.copy())
                if recorder is not None:
                    recorder.record(t, diag, fine.command)
        if stopping:
            command = fine.stop()
            done = fine.at_rest
            _write(active, command, out, started, finished=done)
            if done:
                return
        else:
            _write(active, fine.update(qdd), out, started)
        cycle += 1
        state, started = _cycle(active, out)
