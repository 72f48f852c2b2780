"""Processes and an observer for the ROS 2 tests: each test's own DDS
domain, localhost only; every process started here is stopped here, also
on failure."""

from __future__ import annotations

import contextlib
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

#: Domains the tests use (one per test process, from its pid): away from 0,
#: the default any other ROS 2 system on the machine talks on.
DOMAINS = range(120, 230)


def ros_env() -> dict[str, str]:
    """The environment of a test's ROS 2 processes: its own domain, DDS
    discovery on this machine only."""
    return os.environ | {
        "ROS_DOMAIN_ID": str(DOMAINS[os.getpid() % len(DOMAINS)]),
        "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
        "RMW_IMPLEMENTATION": "rmw_fastrtps_cpp",
        "PYTHONUNBUFFERED": "1",
    }


def isolate() -> None:
    """This process on the tests' domain (before rclpy.init)."""
    os.environ.update({k: v for k, v in ros_env().items() if k.startswith(("ROS_", "RMW_"))})


@contextlib.contextmanager
def process(args: list[str], log: Path):
    """`args` (a Python module's command line) running, its output to
    `log`; on leaving, SIGINT, then SIGKILL after 10 s."""
    out = open(log, "w")
    p = subprocess.Popen(
        [sys.executable, *args], stdout=out, stderr=subprocess.STDOUT, env=ros_env(), start_new_session=True
    )
    try:
        yield p
    finally:
        stop(p)
        out.close()


def stop(p: subprocess.Popen, sig: int = signal.SIGINT, wait: float = 10.0) -> int:
    if p.poll() is None:
        p.send_signal(sig)
        try:
            p.wait(wait)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(5.0)
    return p.returncode


def wait_for(log: Path, text: str, timeout: float, p: subprocess.Popen | None = None) -> None:
    deadline = time.monotonic() + timeout
    while text not in log.read_text(errors="replace"):
        if p is not None and p.poll() is not None:
            raise AssertionError(f"exited ({p.returncode}) before {text!r}:\n{log.read_text()[-3000:]}")
        if time.monotonic() > deadline:
            raise AssertionError(f"no {text!r} within {timeout} s:\n{log.read_text()[-3000:]}")
        time.sleep(0.05)


#: Evidence that the host lost time in a run (tests/host_timing.py): a
#: robot cycle late by more than a node tick (20 ms; up to 12 ms in quiet
#: runs here, 130 ms in noisy ones), the node's ticks further apart than
#: 1.5 ticks (30 ms), or the node stopped on a stale stream while the
#: robot was alive.
ROBOT_LATE = 0.020
NODE_GAP = 0.030


def lost_time(robot_log: Path | None = None, node_log: Path | None = None, ticks=None) -> str | None:
    """How the host lost time in a run, from its own records, or None:
    the robot's closing line (``… late (by up to X ms)``), the node's log
    (a stale-stream stop) and `ticks`, the node's tick times (s, its MCAP
    log's or the commands' arrivals)."""
    import numpy as np

    found = []
    if robot_log is not None and robot_log.exists():
        late = re.search(r"(\d+) late \(by up to ([\d.]+) ms\)", robot_log.read_text(errors="replace"))
        if late and float(late.group(2)) > 1e3 * ROBOT_LATE:
            found.append(f"the robot's cycles {late.group(0)}")
    if node_log is not None and node_log.exists():
        stale = re.search(r"stopped, zero velocities: \S+: stale .*", node_log.read_text(errors="replace"))
        if stale:
            found.append(f"the node {stale.group(0)}")
    if ticks is not None and len(ticks) > 1 and np.diff(ticks).max() > NODE_GAP:
        found.append(f"the node's ticks up to {1e3 * np.diff(ticks).max():.0f} ms apart")
    return "; ".join(found) or None


ROBOT = ["-c", "import sys; from asmc.sim.cli import main; sys.exit(main())", "serve"]
NODE = ["-m", "asmc.ros", "--autostart", "--ros-args"]


class Observer:
    """A ROS 2 node in the test process that keeps every message of the
    topics asked for, with its arrival time (time.monotonic), spun on a
    thread of its own."""

    def __init__(self, topics_: list):
        import threading

        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        from asmc.ros import topics

        isolate()
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("asmc_test_observer", context=self.context)
        self.got: dict[str, list] = {t.name: [] for t in topics_}
        for t in topics_:
            self.node.create_subscription(
                topics.message_type(t), t.name, lambda m, name=t.name: self.got[name].append((time.monotonic(), m)), 50
            )
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self.executor.spin, daemon=True)
        self.thread.start()

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        self.context.try_shutdown()
        self.thread.join(5.0)

    def __enter__(self) -> Observer:
        return self

    def __exit__(self, *_exc) -> None:
        self.close()
