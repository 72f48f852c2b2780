"""Processes and an observer for the ROS 2 tests: each test's own DDS
domain, localhost only; every process started here is stopped here, also
on failure."""

from __future__ import annotations

import contextlib
import os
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
