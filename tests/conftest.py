"""Test-wide set-up: MuJoCo's offscreen backend. `asmc.sim` points MuJoCo at
EGL when there is no display, but only if it imports MuJoCo first; some test
modules import `mujoco` themselves at collection, so it is set here."""

import os
import sys

if sys.platform.startswith("linux") and "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"
