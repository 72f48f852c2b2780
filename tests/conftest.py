"""Test-wide set-up: MuJoCo's offscreen backend (`asmc.sim` points MuJoCo at
EGL when there is no display, but only if it imports MuJoCo first; some test
modules import `mujoco` themselves at collection, so it is set here), and
the summary of the real-time runs repeated and the fine checks not judged
(tests/host_timing.py)."""

import os
import sys

if sys.platform.startswith("linux") and "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"


def pytest_terminal_summary(terminalreporter):
    """The real-time runs repeated because the host lost time in them
    (tests/host_timing.py), each with its evidence."""
    import host_timing

    repeated = host_timing.repeated()
    if repeated:
        terminalreporter.section(f"{len(repeated)} real-time runs repeated: the host lost time in them")
        for line in repeated:
            terminalreporter.line(line)
    not_judged = host_timing.not_judged()
    if not_judged:
        terminalreporter.section(f"{len(not_judged)} fine checks not judged: the host lost time in every run")
        for line in not_judged:
            terminalreporter.line(line)
