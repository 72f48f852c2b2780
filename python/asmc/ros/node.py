"""asmc as a ROS 2 lifecycle node in a ros2_control system
(``pip install 'asmc[ros]'``; ``asmc-ros`` or ``python -m asmc.ros``).

It subscribes the joint states and the wrist sensor's raw wrench, and
publishes joint velocity commands for a ``forward_command_controller`` at
the controller's rate, from a timer, through :class:`asmc.Driver` (the
velocity, acceleration and jerk limits, the ramp to rest, the tare, the
wrench pipeline from the sensor's frame). The topics: :mod:`asmc.ros.topics`;
the parameters: :mod:`asmc.ros.params`.

**Lifecycle.** *configure*: the parameters read and checked (an unknown or
bad one fails the transition, named), the arm's chain built, the
subscriptions made. *activate*: the controller and its driver made new, the
sensor tared (the arm held at rest for ``tare_ticks`` readings, out of
contact), the reference path started from the tool's pose, the timer
started, the log opened. *deactivate*: the command ramped to rest within
the limits, the timer stopped, the log closed. *cleanup*: back to
unconfigured. While active a parameter change is refused: a new
configuration is a new controller, started over from rest, which would make
the command jump (deactivate first).

**What is refused.** A joint state or wrench older than its limit (by its
stamp, on the node's clock), one stamped before the last one taken
(out of order), a joint state without one of the chain's joints, a NaN or
infinite value: each stops the arm with zero velocities at once and a log
line saying which and why (there is no state to ramp against), until the
node is deactivated and activated again. A controller fault ramps the
command to rest (the driver's stop).

**Services.** ``asmc/tare`` (``std_srvs/Trigger``): tare again, the arm
held at rest (refused in contact).
"""

from __future__ import annotations

import sys
import time
from array import array
from pathlib import Path
from typing import Any

import numpy as np

import asmc
from asmc.ros import params as params_
from asmc.ros import topics
from asmc.ros.params import ParameterError

NAME = "asmc"


def _chain_of(values: dict[str, Any], scenario) -> tuple[asmc.Chain, str, str, str]:
    """The chain the parameters name, and its URDF text, base and tip."""
    from asmc.sim import arms

    arm = arms.load(scenario.robot)
    base = values["base_link"] or arm.base
    tip = values["tip_link"] or arm.tip
    if values["robot_description"]:
        urdf = values["robot_description"]
    else:
        path = Path(values["urdf_path"] or arm.urdf)
        if not path.is_file():
            raise ParameterError(f"urdf_path: no file {path}")
        urdf = path.read_text()
    try:
        return asmc.Chain.from_urdf_string(urdf, base, tip), urdf, base, tip
    except Exception as e:  # ChainError: links that are not there
        raise ParameterError(f"robot_description / base_link / tip_link: {e}") from None


def pipeline_of(urdf: str, base: str, sensor: str, tip: str, cutoff_hz: float | None, ts: float):
    """The wrench pipeline of a sensor at the URDF link `sensor` to the tool
    at `tip`: the mount from the URDF's poses, the load beyond the sensor."""
    import tempfile

    from asmc.robots import tool

    with tempfile.NamedTemporaryFile("w", suffix=".urdf") as f:
        f.write(urdf)
        f.flush()
        try:
            t = tool.from_urdf(f.name, base, sensor, tip)
        except Exception as e:  # ToolError, a ChainError for a link that is not there
            raise ParameterError(f"sensor_link: {e}") from None
    inverse = np.linalg.inv(t.flange_to_tool)  # tool ← sensor
    try:
        return asmc.WrenchPipeline(
            mount_rotation=inverse[:3, :3],
            mount_translation=inverse[:3, 3],
            mass=t.mass,
            com=t.com,
            cutoff_hz=cutoff_hz,
            ts=ts,
        )
    except ValueError as e:
        raise ParameterError(f"wrench_cutoff_hz: {e}") from None


def make_node(**node_options):
    """The lifecycle node (a class made here: rclpy is imported on use)."""
    from rcl_interfaces.msg import SetParametersResult
    from rclpy.lifecycle import Node, State, TransitionCallbackReturn
    from std_srvs.srv import Trigger

    class AsmcNode(Node):
        def __init__(self) -> None:
            super().__init__(
                NAME,
                allow_undeclared_parameters=True,
                automatically_declare_parameters_from_overrides=True,
                **node_options,
            )
            # The scenario's keys declared with its values (those given in a
            # params file are declared already, with theirs).
            scenario = self._value("scenario", params_.NODE["scenario"])
            self._early_error: str | None = None
            try:
                self._declared = params_.declared(params_.Scenario.load(scenario))
            except Exception as e:  # reported at configure
                self._declared = params_.Declared(dict(params_.NODE), frozenset())
                self._early_error = f"scenario: {e}"
            for name, default in self._declared.defaults.items():
                if not self.has_parameter(name):
                    self.declare_parameter(name, default)
            self.add_on_set_parameters_callback(self._on_set)
            self._active = False
            self._pub: dict[str, Any] = {}
            self._subs: list[Any] = []
            self._timer: Any = None
            self._reset_inputs()
            self.latency: list[float] = []
            self.cpu: list[float] = []
            self.configure_error: str | None = None
            self.recorder: asmc.Recorder | None = None
            self.path: Any = None

        # ------------------------------------------------------- parameters

        def _value(self, name: str, default: Any) -> Any:
            return self.get_parameter(name).value if self.has_parameter(name) else default

        def values(self) -> dict[str, Any]:
            return {name: p.value for name, p in self.get_parameters_by_prefix("").items()}

        def _on_set(self, changes) -> SetParametersResult:
            if self._active:
                names = ", ".join(p.name for p in changes)
                return SetParametersResult(
                    successful=False,
                    reason=f"{names}: refused while active (a new configuration starts the controller over "
                    "from rest, which would make the command jump): deactivate first",
                )
            return SetParametersResult(successful=True)

        # -------------------------------------------------------- lifecycle

        def on_configure(self, state: State) -> TransitionCallbackReturn:
            try:
                if self._early_error:
                    raise ParameterError(self._early_error)
                values = self.values()
                self.scenario = params_.scenario_from(values)
                self.node_values = {k: values[k] for k in params_.NODE}
                self.chain, self.urdf, self.base, self.tip = _chain_of(values, self.scenario)
                self.joints = topics.JointOrder(self.chain.joint_names)
                ts = float(self.scenario.resolve().ts)
                cutoff = float(self.node_values["wrench_cutoff_hz"]) or None
                self.pipeline = pipeline_of(self.urdf, self.base, self.node_values["sensor_link"], self.tip, cutoff, ts)
            except Exception as e:  # ParameterError names the parameter; anything else is a bug, said as it is
                why = str(e) if isinstance(e, ParameterError) else f"{type(e).__name__}: {e}"
                self.get_logger().error(f"configure failed: {why}")
                self.configure_error = why
                return TransitionCallbackReturn.FAILURE
            self.configure_error = None
            qos = 10
            self._subs = [
                self.create_subscription(
                    topics.message_type(topics.JOINT_STATES), topics.JOINT_STATES.name, self._on_joints, qos
                ),
                self.create_subscription(topics.message_type(topics.WRENCH), topics.WRENCH.name, self._on_wrench, qos),
            ]
            self._pub = {
                "commands": self.create_publisher(topics.message_type(topics.COMMANDS), topics.COMMANDS.name, qos)
            }
            for key, topic in topics.DIAGNOSTIC.items():
                self._pub[key] = self.create_publisher(topics.message_type(topic), topic.name, qos)
            self._tare_service = self.create_service(Trigger, "asmc/tare", self._on_tare)
            self._messages()
            self.get_logger().info(
                f"configured: {self.scenario.name} ({self.scenario.controller}), "
                f"{self.chain.base_link} → {self.chain.tip_link}, {self.chain.dof} joints"
            )
            return TransitionCallbackReturn.SUCCESS

        def on_activate(self, state: State) -> TransitionCallbackReturn:
            s, v = self.scenario, self.node_values
            cfg = s.controller_config()
            self.controller = s.resolve().controller.build(self.chain, cfg)
            ts = self.controller.ts
            from asmc.sim import arms

            command = arms.load(s.robot).velocity_command(ts) if self.chain.dof == arms.load(s.robot).dof else None
            if command is None:
                command = asmc.VelocityCommand(self.chain, ts, np.full(self.chain.dof, arms.DEFAULT_MAX_ACCELERATION))
            self.max_age = (v["max_state_age"] or ts, v["max_wrench_age"] or ts)
            self.driver = asmc.Driver(
                self.controller,
                command,
                self.pipeline,
                max_state_age=self.max_age[0],
                max_wrench_age=self.max_age[1],
                tare_ticks=int(v["tare_ticks"]),
            )
            self._reset_inputs()
            self.refusal: str | None = None
            self.t0: float | None = None  # the reference's clock starts after the tare
            self.path = None
            self.recorder = None
            if v["log"]:
                from asmc.sim.runner import limits_of, metadata_of

                meta = metadata_of(s, cfg, limits_of(s, self.controller)) | {"robot": "ros2"}
                Path(v["log"]).parent.mkdir(parents=True, exist_ok=True)
                self.recorder = asmc.Recorder(str(v["log"]), meta, chain=self.chain)
            self._active = True
            self._timer = self.create_timer(ts, self._tick)
            self.get_logger().info(f"active: {1 / ts:g} Hz, taring over {int(v['tare_ticks'])} readings")
            return super().on_activate(state)

        def on_deactivate(self, state: State) -> TransitionCallbackReturn:
            self._stop_timer()
            self._ramp_to_rest()
            self._close_log("deactivated")
            self._active = False
            if self.latency:
                lat, cpu = 1e6 * np.array(self.latency), 1e6 * np.array(self.cpu)
                self.get_logger().info(
                    f"arrival to publication p50 {np.percentile(lat, 50):.0f} µs, p99 {np.percentile(lat, 99):.0f} µs; "
                    f"CPU per tick p50 {np.percentile(cpu, 50):.0f} µs, p99 {np.percentile(cpu, 99):.0f} µs "
                    f"over {len(lat)} ticks"
                )
            return super().on_deactivate(state)

        def on_cleanup(self, state: State) -> TransitionCallbackReturn:
            for sub in self._subs:
                self.destroy_subscription(sub)
            for pub in self._pub.values():
                self.destroy_publisher(pub)
            self.destroy_service(self._tare_service)
            self._subs, self._pub = [], {}
            return TransitionCallbackReturn.SUCCESS

        def on_shutdown(self, state: State) -> TransitionCallbackReturn:
            if self._active:
                self._stop_timer()
                self._publish_zero()
                self._close_log("shut down")
                self._active = False
            return TransitionCallbackReturn.SUCCESS

        # ------------------------------------------------------------ inputs

        def _reset_inputs(self) -> None:
            self.state: tuple[float, np.ndarray, np.ndarray, float] | None = None  # stamp, q, qd, arrival
            self.wrench: tuple[float, np.ndarray] | None = None

        def _on_joints(self, msg) -> None:
            arrival = time.perf_counter()
            if not self._active or self.refusal:
                return
            stamp = topics.stamp_seconds(msg.header.stamp)
            try:
                q, qd = self.joints(msg)
            except ValueError as e:
                return self._refuse(str(e))
            if not (np.isfinite(q).all() and np.isfinite(qd).all()):
                return self._refuse(f"joint_states: a non-finite value (q {q.tolist()}, qd {qd.tolist()})")
            if self.state is not None and stamp < self.state[0]:
                return self._refuse(f"joint_states: out of order (stamped {stamp:.6f} s after {self.state[0]:.6f} s)")
            self.state = (stamp, q, qd, arrival)

        def _on_wrench(self, msg) -> None:
            if not self._active or self.refusal:
                return
            stamp = topics.stamp_seconds(msg.header.stamp)
            w = topics.wrench_array(msg)
            if not np.isfinite(w).all():
                return self._refuse(f"wrench: a non-finite value ({w.tolist()})")
            if self.wrench is not None and stamp < self.wrench[0]:
                return self._refuse(f"wrench: out of order (stamped {stamp:.6f} s after {self.wrench[0]:.6f} s)")
            self.wrench = (stamp, w)

        def _refuse(self, why: str) -> None:
            """Stop at once: zero velocities, the reason logged and published."""
            if self.refusal is None:
                self.refusal = why
                self.driver.stop()
                self._publish_zero()
                self.get_logger().error(f"stopped, zero velocities: {why}")
                self._status(f"stopped: {why}")
                if self.recorder is not None:
                    self.recorder.log(self._t(), "error", f"stopped: {why}")

        # -------------------------------------------------------------- tick

        def _t(self) -> float:
            return 0.0 if self.t0 is None else time.monotonic() - self.t0

        def _take_waiting(self) -> None:
            """Every message waiting on the inputs, taken now, oldest first.
            rclpy's executor runs a due timer before the subscriptions that
            woke with it, so a tick that comes late (the process descheduled
            for a while) would otherwise act on a state a tick old, or call
            it stale, while the new one waits in the queue."""
            for sub in self._subs:
                with sub.handle:
                    while (taken := sub.handle.take_message(sub.msg_type, sub.raw)) is not None:
                        sub.callback(taken[0])

        def _tick(self) -> None:
            cpu = time.thread_time()
            self._take_waiting()
            if self.refusal:
                return self._publish_zero()
            now = self.get_clock().now().nanoseconds * 1e-9
            if self.state is None or self.wrench is None:
                return self._publish_zero()  # waiting for the robot: hold it at rest
            if self.path is None:
                self.get_logger().info("the robot found: joint states and wrench arriving")
            stamp, q, qd, arrival = self.state
            ages = (now - stamp, now - self.wrench[0])
            for age, limit, what in zip(ages, self.max_age, ("joint_states", "wrench"), strict=True):
                if not age <= limit:  # NaN too
                    return self._refuse(f"{what}: stale ({1e3 * age:.0f} ms old, the limit {1e3 * limit:.0f} ms)")
            if self.path is None:
                from asmc.sim.runner import reference_path

                self.p0 = self.chain.kinematics(q).pose_vector
                self.path = reference_path(self.scenario.reference, self.p0)
            if self.t0 is None and self.driver.status == "running":
                self.t0 = time.monotonic()
                self.get_logger().info("tared: running, the reference's clock starts now")
            t = self._t()
            reference = self.path(t) if self.t0 is not None else self.p0
            command, diag = self.driver.tick(
                q, qd, self.wrench[1], reference, state_age=max(ages[0], 0.0), wrench_age=max(ages[1], 0.0)
            )
            self._publish(command)
            self.latency.append(time.perf_counter() - arrival)
            if diag is not None:
                self._diagnostics(diag, reference)
                if self.recorder is not None and self.t0 is not None:
                    self.recorder.record(t, diag, command)
            elif self.driver.status in ("stopping", "stopped") and self.driver.stop_reason:
                self._status(f"{self.driver.status}: {self.driver.stop_reason}")
            self.cpu.append(time.thread_time() - cpu)

        # ---------------------------------------------------------- outputs

        def _messages(self) -> None:
            """The outgoing messages, made once and refilled every tick."""
            self._out = {key: topics.message_type(topic)() for key, topic in topics.DIAGNOSTIC.items()}
            self._out["commands"] = topics.message_type(topics.COMMANDS)()
            self._out["wrench"].header.frame_id = self.chain.tip_link

        def _publish(self, command: np.ndarray) -> None:
            msg = self._out["commands"]
            msg.data = array("d", np.asarray(command, dtype=float).tobytes())
            self._pub["commands"].publish(msg)

        def _publish_zero(self) -> None:
            self._publish(np.zeros(self.chain.dof))

        def _status(self, text: str) -> None:
            msg = self._out["status"]
            msg.data = text
            self._pub["status"].publish(msg)

        def _diagnostics(self, diag, reference: np.ndarray) -> None:
            for key, values in (
                ("sigma", diag.sigma),
                ("phi", diag.phi),
                ("weights", diag.weights),
                ("gains", diag.gains),
                ("active", np.array(diag.active, dtype=float)),
                ("reference", reference),
            ):
                msg = self._out[key]
                msg.data = array("d", np.asarray(values, dtype=float).tobytes())
                self._pub[key].publish(msg)
            self._out["phase"].data = diag.phase
            self._pub["phase"].publish(self._out["phase"])
            w = self._out["wrench"]
            w.header.stamp = self.get_clock().now().to_msg()
            topics.fill_wrench(w, diag.wrench)
            self._pub["wrench"].publish(w)
            self._status(self.driver.status)

        # ------------------------------------------------------------- misc

        def _on_tare(self, request, response):
            try:
                self.driver.tare(int(self.node_values["tare_ticks"]) or 25)
            except (ValueError, AttributeError) as e:
                response.success, response.message = False, f"tare refused: {e}"
            else:
                self.t0, self.path = None, None
                response.success, response.message = True, "taring, the arm held at rest"
            return response

        def _stop_timer(self) -> None:
            if self._timer is not None:
                self.destroy_timer(self._timer)
                self._timer = None

        def _ramp_to_rest(self) -> None:
            """The driver's stop, ticked until the command is at rest."""
            if self.refusal or self.state is None or self.wrench is None:
                return self._publish_zero()
            self.driver.stop()
            ts = self.controller.ts
            for _ in range(int(5.0 / ts)):
                _, q, qd, _ = self.state
                command, _ = self.driver.tick(q, qd, self.wrench[1], self.p0)
                self._publish(command)
                if not np.any(command):
                    break
                time.sleep(ts)
            self._publish_zero()

        def _close_log(self, why: str) -> None:
            if self.recorder is not None:
                self.recorder.log(self._t(), "info" if not self.refusal else "error", self.refusal or why)
                self.recorder.close()
                self.recorder = None

    return AsmcNode()


def main(argv: list[str] | None = None) -> int:
    """``asmc-ros [--autostart] [--ros-args …]``: the node; with
    ``--autostart`` configured and activated at once (otherwise through
    its lifecycle services). SIGINT or SIGTERM deactivates it (the ramp to
    rest, the log closed) before it exits. Exit status 1 when configuring
    fails (the message names the parameter)."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    argv = list(sys.argv if argv is None else argv)
    autostart = "--autostart" in argv
    argv = [a for a in argv if a != "--autostart"]
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    stop = until_signalled()
    node = make_node()
    try:
        if autostart:
            node.trigger_configure()
            if node.configure_error:
                print(f"asmc-ros: {node.configure_error}", file=sys.stderr)
                return 1
            node.trigger_activate()
        while not stop.is_set():
            rclpy.spin_once(node, timeout_sec=0.05)
        if node._active:
            node.trigger_deactivate()
    finally:
        node._close_log("shut down")  # the log complete whatever happened
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def until_signalled():
    """An event set by SIGINT or SIGTERM (a process's stop, handled in
    its loop rather than by rclpy's own handler, which would shut the
    context down before the node could bring the arm to rest)."""
    import signal
    import threading

    event = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: event.set())
    return event
