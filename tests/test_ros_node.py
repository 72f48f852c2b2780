"""asmc's ROS 2 node in this process, its callbacks called directly (no
robot, no timing): the lifecycle transitions, a parameter change refused
while active, each refusal (a missing joint, a NaN, a message out of
order, a stale stream) with its log line and zero velocities, and the
parameters: every scenario key, a bad one named (also from a params file,
in a process of its own)."""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest
import rclpy
from rclpy.parameter import Parameter
from ros_helpers import isolate, ros_env

from asmc.ros import params, topics
from asmc.ros.node import make_node
from asmc.sim import Scenario, arms

SAWYER = arms.load("sawyer")


@pytest.fixture
def node():
    isolate()
    context = rclpy.Context()
    rclpy.init(context=context)
    n = make_node(context=context, parameter_overrides=[Parameter("tare_ticks", value=0)])
    n.published = []
    publish = n._publish
    n._publish = lambda command: (n.published.append(np.array(command)), publish(command))
    yield n
    if n._active:
        n.trigger_deactivate()
    n.destroy_node()
    context.try_shutdown()


def joint_state(n, names=None, q=None, stamp=None):
    msg = topics.message_type(topics.JOINT_STATES)()
    msg.header.stamp = stamp or n.get_clock().now().to_msg()
    msg.name = list(names if names is not None else SAWYER.joints)
    q = list(q if q is not None else SAWYER.home)
    msg.position, msg.velocity = q, [0.0] * len(q)
    return msg


def wrench(n, fz=-1.0, stamp=None):
    msg = topics.message_type(topics.WRENCH)()
    msg.header.stamp = stamp or n.get_clock().now().to_msg()
    msg.wrench.force.z = fz + 1e-3 * np.random.default_rng().standard_normal()
    return msg


def feed(n, js=None, w=None):
    n._on_joints(js or joint_state(n))
    n._on_wrench(w or wrench(n))
    n._tick()


def active(n) -> None:
    n.trigger_configure()
    assert n.configure_error is None
    n.trigger_activate()
    assert n._active


def state(n) -> str:
    return n._state_machine.current_state[1]


def test_the_lifecycle_and_a_parameter_change_refused_while_active(node):
    assert state(node) == "unconfigured"
    node.trigger_configure()
    assert state(node) == "inactive" and node.configure_error is None
    node.trigger_activate()
    assert state(node) == "active"
    for _ in range(5):
        feed(node)
    assert node.driver.status == "running" and len(node.published) == 5
    (result,) = node.set_parameters([Parameter("config.targets.fz_ref", value=-10.0)])
    assert not result.successful
    assert "refused while active" in result.reason and "config.targets.fz_ref" in result.reason
    assert node.get_parameter("config.targets.fz_ref").value == -15.0
    node.trigger_deactivate()
    assert state(node) == "inactive" and not node.published[-1].any()  # ramped to rest
    (result,) = node.set_parameters([Parameter("config.targets.fz_ref", value=-10.0)])
    assert result.successful
    node.trigger_cleanup()
    assert state(node) == "unconfigured"
    node.trigger_configure()
    node.trigger_activate()
    assert node.controller.force_targets["fz_ref"] == -10.0  # the new value, from a controller made new


@pytest.mark.parametrize(
    ("bad", "why"),
    [
        ("missing joint", "joint_states: no joint 'right_j6'"),
        ("nan", "joint_states: a non-finite value"),
        ("nan wrench", "wrench: a non-finite value"),
        ("out of order", "joint_states: out of order"),
        ("stale", "joint_states: stale"),
    ],
)
def test_each_refusal_stops_with_zero_velocities_and_says_why(node, bad, why, caplog):
    active(node)
    for _ in range(3):
        feed(node)
    node.published.clear()
    if bad == "missing joint":
        node._on_joints(joint_state(node, names=SAWYER.joints[:6], q=SAWYER.home[:6]))
    elif bad == "nan":
        node._on_joints(joint_state(node, q=[float("nan"), *SAWYER.home[1:]]))
    elif bad == "nan wrench":
        node._on_wrench(wrench(node, fz=float("nan")))
    elif bad == "out of order":
        old = node.get_clock().now().to_msg()
        node._on_joints(joint_state(node))
        node._on_joints(joint_state(node, stamp=old))
    else:  # no joint state for 50 ms (the limit: one tick, 20 ms), a fresh wrench
        time.sleep(0.05)
        node._on_wrench(wrench(node))
        node._tick()
    assert node.refusal is not None and node.refusal.startswith(why), node.refusal
    assert node.published and not node.published[-1].any()  # zero velocities at once
    feed(node)  # and after: zero, until activated again
    assert not node.published[-1].any() and node.driver.status in ("stopping", "stopped")
    node.trigger_deactivate()
    node.trigger_activate()
    assert node.refusal is None


def test_a_late_tick_takes_the_messages_waiting_for_it(node):
    """rclpy runs a due timer before the subscriptions that woke with it: a
    tick that comes late must first take what waits, or it acts on a state
    a tick old (or calls a live stream stale)."""
    active(node)
    pubs = [node.create_publisher(topics.message_type(t), t.name, 10) for t in (topics.JOINT_STATES, topics.WRENCH)]
    deadline = time.monotonic() + 5.0
    while min(p.get_subscription_count() for p in pubs) < 1 and time.monotonic() < deadline:
        time.sleep(0.01)
    from rclpy.duration import Duration

    for i in range(3):  # stamped as fresh when the tick comes, 0.2 s from now
        stamp = (node.get_clock().now() + Duration(seconds=0.2 + 1e-3 * i)).to_msg()
        js = joint_state(node, stamp=stamp)
        pubs[0].publish(js)
        pubs[1].publish(wrench(node, stamp=stamp))
    time.sleep(0.2)  # delivered, not yet taken (nothing spins this node)
    assert node.state is None
    node._tick()
    assert node.refusal is None, node.refusal
    assert node.state[0] == topics.stamp_seconds(js.header.stamp)  # the newest
    assert node.published and node.published[-1].shape == (SAWYER.dof,)


def test_every_scenario_key_is_a_parameter_and_a_bad_one_is_named():
    s = Scenario.load("obstacle-mid")
    d = params.declared(s)
    assert d.defaults["config.targets.fz_ref"] == -15.0 and d.defaults["reference.radius"] == 0.08
    assert "config.gain_modes" in d.json  # a list of tables: JSON in a string
    values = dict(d.defaults) | {"scenario": "obstacle-mid", "config.targets.fz_ref": -12.0}
    assert params.scenario_from(values).controller_config().to_dict()["targets"]["fz_ref"] == -12.0
    with pytest.raises(params.ParameterError, match=r"config\.targets\.fz_reff: no such parameter"):
        params.scenario_from(values | {"config.targets.fz_reff": 1.0})
    with pytest.raises(params.ParameterError, match=r"config\.gain_modes: expected JSON"):
        params.scenario_from(values | {"config.gain_modes": "[{"})
    with pytest.raises(params.ParameterError, match=r"config\.targets\.fz_ref"):
        params.scenario_from(values | {"config.targets.fz_ref": "soft"})
    with pytest.raises(params.ParameterError, match="scenario: "):
        params.scenario_from({"scenario": "no-such-scenario"})


def test_a_params_file_with_a_bad_key_fails_with_the_key_named(tmp_path):
    yaml = tmp_path / "asmc.yaml"
    yaml.write_text(
        "asmc:\n  ros__parameters:\n    scenario: circle\n    config:\n      targets:\n        fz_reff: -10.0\n"
    )
    r = subprocess.run(
        [sys.executable, "-m", "asmc.ros", "--autostart", "--ros-args", "--params-file", str(yaml)],
        capture_output=True,
        text=True,
        env=ros_env(),
        timeout=60,
    )
    assert r.returncode == 1, r.stdout + r.stderr
    assert "config.targets.fz_reff: no such parameter" in r.stderr
