"""A scenario's simulated scene as a ROS 2 robot, in real time
(``asmc-sim serve SCENARIO --ros``): what a ros2_control system with a
``joint_state_broadcaster``, a ``force_torque_sensor_broadcaster`` and a
``forward_command_controller`` for joint velocities gives a controller.

Every cycle (:data:`RATE`, 250 Hz: 2 physics steps of 2 ms) it steps the scene
with the last velocity command received (held, as a forward command
controller holds it), then publishes the joint states and the sensor's raw
reading (its own frame and bias, the tool's weight in it, as a real
sensor's) stamped with the wall clock. The topics are
:mod:`asmc.ros.topics`' (the node's defaults).

**The tare.** As an operator tares a sensor before bringing the part, the
plate starts lowered :data:`asmc.sim.runner.TARE_CLEARANCE` out of reach and
comes back to the scenario's place with the first command that moves a
joint (after the node's tare, which holds the arm at rest).

No ``/clock``: the robot runs on the wall clock only.
"""

from __future__ import annotations

import time

import numpy as np

from asmc.ros import topics
from asmc.sim.runner import SETTLE_STEPS, TARE_CLEARANCE
from asmc.sim.scenario import Scenario
from asmc.sim.sensor import ForceTorqueSensor

#: The robot's rate, Hz: physics, joint states and the wrench (a
#: ros2_control system's update rate: a UR's 500 Hz, a Franka's 1 kHz; the
#: simulation's physics step is 2 ms).
RATE = 250.0


def serve(scenario: Scenario, duration: float | None = None, ready=None, rate: float = RATE) -> int:
    """Run `scenario`'s scene as a ROS 2 robot for `duration` s (None: the
    scenario's; 0: until stopped). `ready()` is called once it publishes."""
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    from asmc.ros.node import until_signalled

    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    stop = until_signalled()
    robot = Robot(scenario, rate)
    try:
        robot.run(scenario.duration if duration is None else duration, ready, stop)
    finally:
        robot.close()
        rclpy.try_shutdown()
    return 0


class Robot:
    """The scene, its sensor and the node that carries them."""

    def __init__(self, scenario: Scenario, rate: float = RATE):
        from rclpy.node import Node

        parts = scenario.resolve()
        self.scene, self.timeline = scenario.build()
        self.sensor = ForceTorqueSensor.from_config(self.scene, parts.sensor, seed=scenario.seed)
        self.chain = self.scene.arm.chain()
        dt = self.scene.config.timestep
        self.steps = max(1, round(1.0 / (rate * dt)))
        self.dt = dt
        self.node = Node("asmc_sim_robot")
        qos = 10
        self.joint_pub = self.node.create_publisher(
            topics.message_type(topics.JOINT_STATES), topics.JOINT_STATES.name, qos
        )
        self.wrench_pub = self.node.create_publisher(topics.message_type(topics.WRENCH), topics.WRENCH.name, qos)
        self.node.create_subscription(topics.message_type(topics.COMMANDS), topics.COMMANDS.name, self._on_command, qos)
        self.command = np.zeros(self.scene.dof)
        self.lowered = True
        self.commands = 0
        #: How late each late cycle was, s.
        self.late: list[float] = []
        self.sd = np.empty((self.steps, self.scene.model.nsensordata))
        self.joint_msg = topics.message_type(topics.JOINT_STATES)()
        self.joint_msg.name = list(self.chain.joint_names)
        self.wrench_msg = topics.message_type(topics.WRENCH)()
        self.wrench_msg.header.frame_id = "ft_sensor"

    def _on_command(self, msg) -> None:
        data = np.asarray(msg.data, dtype=float)
        if data.shape != self.command.shape or not np.isfinite(data).all():
            self.node.get_logger().error(f"commands: expected {self.scene.dof} finite values, got {list(msg.data)}")
            return
        self.command = data
        self.commands += 1
        if self.lowered and np.any(data):
            self.lowered = False  # the node's tare is done: the plate back in place

    def _controls(self, t: float) -> np.ndarray:
        rows = self.timeline.controls(t, self.steps)
        if self.lowered:
            rows[:, self.scene.model.nu + 3 * self.scene.mocap_ids[0] + 2] -= TARE_CLEARANCE
        return rows

    def run(self, duration: float, ready=None, stop=None) -> None:
        """Real time for `duration` s (0: until `stop`, an event, is set)."""
        import rclpy

        scene = self.scene
        scene.set_plate_stiffness(*(float(k) for k in self.timeline.stiffness(0.0)))
        settle = self.timeline.controls(-SETTLE_STEPS * self.dt, SETTLE_STEPS)
        settle[:, scene.model.nu + 3 * scene.mocap_ids[0] + 2] -= TARE_CLEARANCE
        scene.advance(np.zeros(scene.dof), settle, np.empty((SETTLE_STEPS, scene.model.nsensordata)))
        self.sensor.update()
        self._publish()
        if ready is not None:
            ready()
        start = time.monotonic()
        t = 0.0
        while (duration <= 0 or t < duration) and not (stop is not None and stop.is_set()):
            scene.advance(self.command, self._controls(t), self.sd)
            w = self.sensor.update_block(self.sd)
            t += self.steps * self.dt
            self._publish(w)
            # Until the next cycle: take the commands that arrive.
            left = start + t - time.monotonic()
            if left < 0:
                self.late.append(-left)
            while left > 0:
                rclpy.spin_once(self.node, timeout_sec=left)
                left = start + t - time.monotonic()

        late = np.array(self.late) * 1e3
        self.node.get_logger().info(
            f"{round(t / (self.steps * self.dt))} cycles of {1e3 * self.steps * self.dt:g} ms, {len(late)} late"
            + (f" (by up to {late.max():.1f} ms)" if len(late) else "")
            + f"; {self.commands} commands taken"
        )

    def _publish(self, wrench: np.ndarray | None = None) -> None:
        now = self.node.get_clock().now().to_msg()
        js = self.joint_msg
        js.header.stamp = now
        js.position = [float(v) for v in self.scene.q]
        js.velocity = [float(v) for v in self.scene.qd]
        self.joint_pub.publish(js)
        if wrench is not None:
            self.wrench_msg.header.stamp = now
            topics.fill_wrench(self.wrench_msg, wrench)
            self.wrench_pub.publish(self.wrench_msg)

    def close(self) -> None:
        self.scene.close()
        self.node.destroy_node()
