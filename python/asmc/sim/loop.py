"""The loop between the controller and the arm, as a real robot has it:
commands that reach the servos late, joint states that are sampled and
arrive late, and a force/torque reading that arrives late.

The simulation steps physics at 2 ms; the controller runs every 20 ms.
With these options all 0 (:data:`IDEAL`) the controller reads the state and
the sensor at the end of the physics steps before its tick and its command
acts from the next physics step on. The options, the fields of
:class:`LoopConfig` (a scenario's ``[loop]`` table; latencies rounded to
whole physics steps; the defaults are the Sawyer's, :data:`SAWYER`):

- ``command_latency`` (s): from the controller's output to the servos; the
  previous command acts until then.
- ``state_latency`` (s) and ``state_rate_hz``: the robot samples its
  joint positions and velocities at ``state_rate_hz`` (0: every physics
  step; the samples fall on the controller's ticks, at multiples of the
  period from the start), and the controller reads the newest sample
  taken at least ``state_latency`` before its tick. At 100 Hz and 2 ms
  the state it reads is 10 ms old.
- ``sensor_latency`` (s): the age of the wrench reading (after the sensor's
  own low-pass filter, ``sensor.cutoff_hz``).
- (``scene.servo_bandwidth``, :mod:`asmc.sim.scene`: the servos' speed.)
- ``velocity_command``: ``"integrated"`` (a pure integrator of q̈c, the
  default) or ``"from-state"`` (the joint velocity read plus Ts q̈c); see
  :meth:`Loop.velocity_command`. Either way the command is the core's
  :class:`asmc.VelocityCommand`, within the arm's velocity and acceleration
  limits (:meth:`asmc.sim.arms.Arm.velocity_command`).

What a Sawyer driven through its SDK in joint velocity mode has, from
public documentation (Rethink Robotics, Intera SDK wiki, "Arm Control
Systems", section "Joint Command Timing"; ATI Industrial Automation, "F/T
System Interfaces" and the Net F/T manual 9620-05, section 10, "UDP
Interface Using RDT"):

- a joint command is published over ROS to the robot (≈ 1.6 ms), picked up
  by the 1 kHz real-time motor control loop (≤ 1 ms) and handed to the
  joint control boards (1 ms): ≈ 3.6 ms, :data:`SAWYER` rounds it to 4 ms;
- joint states are read on the next 1 ms cycle and published at 100 Hz by
  default (up to 800 Hz "reliably"), then cross the network (≈ 1.6 ms):
  100 Hz, ≈ 2.6 ms → 2 ms;
- the Net F/T streams over UDP (RDT) at up to 7 kHz with 288 µs from event
  to Ethernet output (a polled request can take up to 5 ms): under one
  physics step, 0 ms.

:class:`Loop` runs them for :func:`asmc.sim.run`. These are the robot's
and sensor's own numbers; the workstation's
scheduling adds to them and is not known for the paper's setup, so a study
sweeps them (``asmc-sim sweep``).
"""

from __future__ import annotations

import dataclasses
from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

import asmc

if TYPE_CHECKING:
    from asmc.sim.scene import Scene
    from asmc.sim.sensor import ForceTorqueSensor

#: Latencies above this are refused (s): beyond it nothing force-controls.
MAX_LATENCY = 1.0
#: How q̈c may become the velocity command (:meth:`Loop.velocity_command`).
VELOCITY_COMMANDS = ("integrated", "from-state")


class LoopError(ValueError):
    """A loop that cannot run; the message names the field."""


@dataclass(frozen=True)
class LoopConfig:
    """The loop between controller and arm (see the module docs), SI units:
    `command_latency`, `state_latency` and `sensor_latency` in s (0 to
    :data:`MAX_LATENCY`), `state_rate_hz` (0: every physics step) and how
    q̈c becomes the joint velocity command, `velocity_command`
    (:data:`VELOCITY_COMMANDS`). The defaults are the Sawyer's loop,
    :data:`SAWYER`."""

    command_latency: float = 0.004
    state_latency: float = 0.002
    state_rate_hz: float = 100.0
    sensor_latency: float = 0.0
    velocity_command: str = "integrated"

    def validate(self, timestep: float) -> None:
        """Check every field for physics steps of `timestep` s; raises
        :class:`LoopError` naming the field."""
        for key in ("command_latency", "state_latency", "sensor_latency", "state_rate_hz"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value) or value < 0:
                raise LoopError(f"loop.{key}: must be a finite number ≥ 0, not {value!r}")
        for key in ("command_latency", "state_latency", "sensor_latency"):
            if getattr(self, key) > MAX_LATENCY:
                raise LoopError(f"loop.{key}: {getattr(self, key)} s is more than {MAX_LATENCY} s")
        if self.state_rate_hz > 1.0 / timestep + 1e-9:
            raise LoopError(
                f"loop.state_rate_hz: {self.state_rate_hz} Hz is faster than the physics ({1.0 / timestep:g} Hz)"
            )
        if self.velocity_command not in VELOCITY_COMMANDS:
            raise LoopError(
                f"loop.velocity_command: expected one of {', '.join(map(repr, VELOCITY_COMMANDS))}, "
                f"got {self.velocity_command!r}"
            )

    def keys(self) -> dict[str, float | str]:
        """The fields as a scenario's ``[loop]`` table."""
        return dataclasses.asdict(self)


#: The Sawyer's and the Net F/T's loop (see the module docs): the default.
SAWYER = LoopConfig()
#: A loop without delay: state and sensor read at the tick, the command
#: acting from the next physics step (the scene's default before the
#: Sawyer's loop).
IDEAL = LoopConfig(command_latency=0.0, state_latency=0.0, state_rate_hz=0.0, sensor_latency=0.0)


def to_steps(seconds: float, timestep: float) -> int:
    """A latency in whole physics steps."""
    return round(seconds / timestep)


class Delay:
    """Per-physics-step values read `lag` steps late and, with a `hold`
    period of more than one step, sampled every `hold` steps and held (a
    robot publishing its state at a fixed rate).

    Steps are counted from the first :meth:`push`; sample times are the
    multiples of `hold`. Before the history reaches back far enough the
    oldest value stands in (the robot at rest before the start)."""

    def __init__(self, lag: int, hold: int = 1):
        if lag < 0 or hold < 1:
            raise ValueError(f"lag {lag} must be ≥ 0 and hold {hold} ≥ 1")
        self.lag, self.hold = lag, hold
        # The last lag + hold steps (enough for any read), oldest first: the
        # newest step at the last row, allocated at the first push.
        self._capacity = lag + hold
        self._window: np.ndarray | None = None
        self._rows: list[np.ndarray] = []  # the window's rows as views, made once
        self._newest = -1  # index of the newest step pushed
        self._age, self._row = 0, 0  # what `age` and `read` give, set at each push

    @property
    def exact(self) -> bool:
        """True when reading gives the newest value (no lag, no hold)."""
        return self.lag == 0 and self.hold == 1

    def age(self) -> int:
        """How many steps old the value :meth:`read` gives is (0 before any
        push, and when exact)."""
        return self._age

    def push(self, rows: np.ndarray) -> None:
        """The values of the steps just run, oldest first (steps × width)."""
        n, cap = len(rows), self._capacity
        if self._window is None:
            self._window = np.empty((cap, np.shape(rows)[1]))
            self._rows = list(self._window)
        if n >= cap:  # the block reaches back further than any read
            self._window[:] = rows[n - cap :]
        else:
            self._window[: cap - n] = self._window[n:]
            self._window[cap - n :] = rows
        self._newest += n
        # The newest sample at least `lag` steps old; it is never older than
        # the window (lag + hold steps), and before the history reaches back
        # that far the first step stands in.
        sample = max((self._newest - self.lag) // self.hold * self.hold, 0)
        self._age, self._row = self._newest - sample, cap - 1 - self._newest + sample

    def read(self) -> np.ndarray:
        """The value the controller sees now (a view, valid until the next
        :meth:`push`)."""
        if self._window is None:
            raise ValueError("Delay.read before any push")
        return self._rows[self._row]


class CommandQueue:
    """Joint velocity commands reaching the servos `latency` physics steps
    after the controller sends them; until then the previous one acts."""

    def __init__(self, latency: int, steps_per_tick: int, width: int = 7):
        if latency < 0:
            raise ValueError(f"latency {latency} must be ≥ 0")
        self.latency, self.steps = latency, steps_per_tick
        self._pending: deque[tuple[int, np.ndarray]] = deque()
        self._acting = np.zeros(width)
        self._step = 0  # the first physics step of the coming tick

    def rows(self, command: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """`command`, sent now, and the physics steps of the coming tick:
        the command acting at each (steps × width), written to `out` if
        given (e.g. the control rows' command columns)."""
        self._pending.append((self._step + self.latency, np.array(command, dtype=float)))
        if out is None:
            out = np.empty((self.steps, len(self._acting)))
        start = 0  # rows before it are written
        while self._pending and self._pending[0][0] < self._step + self.steps:
            at, acting = self._pending.popleft()
            j = max(at - self._step, start)
            out[start:j] = self._acting
            self._acting, start = acting, j
        out[start:] = self._acting
        self._step += self.steps
        return out


class Loop:
    """A scene's loop between controller and arm, as `config` sets it:
    the joint state and wrench the controller reads (:meth:`state`, the
    wrench :meth:`advance` returns) and the commands its servos act on.
    With no latency and no sampling it reads the scene directly.

    `steps` physics steps make one controller tick; `wrench` is the
    sensor's reading at the start; `command` turns q̈c into the joint
    velocity command (default: the arm's,
    :meth:`asmc.sim.arms.Arm.velocity_command`, at the tick's period)."""

    def __init__(
        self,
        scene: Scene,
        steps: int,
        wrench: np.ndarray,
        config: LoopConfig = SAWYER,
        command: asmc.VelocityCommand | None = None,
    ):
        c, dt = config, scene.config.timestep
        c.validate(dt)
        self.scene, self.config, self.steps, self._dt = scene, config, steps, dt
        self._q, self._qd, self._dof = scene.state_q, scene.state_qd, scene.dof
        self.commands = CommandQueue(to_steps(c.command_latency, dt), steps, scene.dof)
        hold = to_steps(1.0 / c.state_rate_hz, dt) if c.state_rate_hz > 0 else 1
        self.joints = Delay(to_steps(c.state_latency, dt), max(hold, 1))
        self.wrenches = Delay(to_steps(c.sensor_latency, dt))
        # The full physics state after each step (its joints at the scene's
        # `state_q`, `state_qd`), the joint Delay's rows.
        self.state_rows = None if self.joints.exact else np.empty((steps, scene.state_size))
        if self.state_rows is not None:
            start = np.zeros((1, scene.state_size))
            start[0, scene.state_q], start[0, scene.state_qd] = scene.q, scene.qd
            self.joints.push(start)
        self.filtered = None if self.wrenches.exact else np.empty((steps, 6))
        if self.filtered is not None:
            self.wrenches.push(wrench[None])
        self.integrated = c.velocity_command == "integrated"
        # The servos held zero while the scene settled: the command starts there.
        self.command = command if command is not None else scene.arm.velocity_command(steps * dt)

    def velocity_command(self, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """The joint velocity command for the controller's `qdd` (§4.6.1:
        q̈c integrated once for velocity-controlled joints), within the
        arm's limits (:class:`asmc.VelocityCommand`). Integrated, it is the
        previous command plus Ts · `qdd`, independent of how old the reading
        `qd` is; from the state, `qd` + Ts · `qdd`: with a joint state 10 ms
        old (the Sawyer's loop) that costs the circle's tracking ten times
        (0.4 → 5 mm RMS, docs/lateral-force-bound.md)."""
        if not self.integrated:
            self.command.hold(np.asarray(qd, dtype=float))
        return self.command.update(np.asarray(qdd, dtype=float))

    def driver(
        self, controller: asmc.Asmc | asmc.Admittance, pipeline: asmc.WrenchPipeline | None = None
    ) -> asmc.Driver:
        """The driver's tick (:class:`asmc.Driver`) around `controller` with
        this loop's velocity command (a copy) and the sensor's `pipeline`
        (None: the sensor reports in the tool frame already). Its
        stale-stream limits are the driver's defaults (two ticks), or the
        loop's own latencies plus a tick where a scenario studies longer
        ones: the simulated delays are the experiment, not a fault."""
        ts, dt = controller.ts, self.scene.config.timestep
        worst = self.config.state_latency + (1.0 / self.config.state_rate_hz if self.config.state_rate_hz else dt)
        return asmc.Driver(
            controller,
            self.command,
            pipeline,
            max_state_age=max(2.0 * ts, worst + ts),
            max_wrench_age=max(2.0 * ts, self.config.sensor_latency + ts),
        )

    def drive(
        self, driver: asmc.Driver, q: np.ndarray, qd: np.ndarray, wrench: np.ndarray, reference: np.ndarray
    ) -> tuple[np.ndarray, asmc.Diagnostics | None]:
        """One tick of `driver` on what the controller reads now, with the
        ages of the state and the wrench; ``(command, diagnostics)`` as
        :meth:`asmc.Driver.tick` (diagnostics None once it stopped: its
        ``stop_reason`` says why). From the state (``velocity_command =
        "from-state"``) the command restarts from the `qd` read each tick
        (:meth:`velocity_command`)."""
        if not self.integrated:
            driver.hold(qd)
        dt = self._dt
        return driver.tick(q, qd, wrench, reference, self.joints.age() * dt, self.wrenches.age() * dt)

    def state(self) -> tuple[np.ndarray, np.ndarray]:
        """q, q̇ as the controller reads them now: with a state latency or
        sampling, views into the loop's history, valid until the next
        :meth:`advance` (copy them to keep them)."""
        if self.state_rows is None:
            return self.scene.q, self.scene.qd
        row = self.joints.read()
        return row[self._q], row[self._qd]

    def advance(
        self,
        command: np.ndarray,
        controls: np.ndarray,
        sd: np.ndarray,
        sensor: ForceTorqueSensor,
        raw: np.ndarray | None = None,
    ) -> np.ndarray:
        """One tick of physics with `command` sent now; the wrench the
        controller reads at the next tick."""
        if self.commands.latency:
            self.commands.rows(command, out=controls[:, : self._dof])
            self.scene.advance(None, controls, sd, self.state_rows)
        else:
            self.scene.advance(command, controls, sd, self.state_rows)
        if self.state_rows is not None:
            self.joints.push(self.state_rows)
        w = sensor.update_block(sd, raw, self.filtered)
        if self.filtered is None:
            return w
        self.wrenches.push(self.filtered)
        return self.wrenches.read().copy()
