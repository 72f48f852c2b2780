"""MuJoCo simulation of the surface-contact task, on the paper's Sawyer or
another arm (:mod:`asmc.sim.arms`: Franka Panda, UR5e, Kinova Gen3).

Built at run time from the project's URDFs (``urdf/``): no model is
downloaded. The arms (:mod:`asmc.sim.arms`), the scene (:mod:`asmc.sim.scene`), its events
(:mod:`asmc.sim.events`), experiments as TOML files
(:mod:`asmc.sim.scenario`), the controllers they name (:mod:`asmc.sim.controllers`),
the wrist sensor (:mod:`asmc.sim.sensor`), closed-loop runs (:mod:`asmc.sim.runner`), their
metrics (:mod:`asmc.sim.metrics`), sweeps over many runs
(:mod:`asmc.sim.sweep`, run by :mod:`asmc.sim.backends`, drawn by
:mod:`asmc.sim.plots`), the loop between controller and arm
(:mod:`asmc.sim.loop`), one run's figures from its log
(:mod:`asmc.sim.figures`, from logs read by :mod:`asmc.sim.logs`), the paper's
claims (:mod:`asmc.sim.claims`, with what they measure in
:mod:`asmc.sim.measures`, run by :mod:`asmc.sim.reproduce`, written up by
:mod:`asmc.sim.results_page`),
sensor faults (:mod:`asmc.sim.faults`), the Foxglove layout
(:mod:`asmc.sim.layout`), videos of logs (:mod:`asmc.sim.render`) and the
``asmc-sim`` command line (:mod:`asmc.sim.cli`).

Example::

    from asmc.sim import Scenario, run

    result = run(Scenario.load("circle", {"duration": 5.0}))
    print(result.metrics()["fz_error_rms"])
"""

import sys

if sys.version_info < (3, 11):  # noqa: UP036 (the wheel installs from 3.10, this package needs 3.11)
    raise ImportError(
        f"asmc.sim needs Python 3.11 or newer (this is {sys.version.split()[0]}); "
        "the controllers, kinematics and recorder (`import asmc`) work from 3.10"
    )

import os

# Offscreen rendering (asmc.sim.render) without a display: MuJoCo's EGL
# backend, which renders on the CPU where there is no GPU. MuJoCo reads this
# when it is first imported, so it is set here, before the scene imports it.
if sys.platform.startswith("linux") and "MUJOCO_GL" not in os.environ and not os.environ.get("DISPLAY"):
    os.environ["MUJOCO_GL"] = "egl"


from asmc.sim.events import EventError, Timeline
from asmc.sim.loop import LoopConfig
from asmc.sim.metrics import Limits, Traces
from asmc.sim.runner import Result, circle, run
from asmc.sim.scenario import Scenario, ScenarioError
from asmc.sim.scene import Scene, SceneConfig
from asmc.sim.sensor import ForceTorqueSensor, SensorConfig
from asmc.sim.sweep import Sweep, sweep

__all__ = [
    "EventError",
    "ForceTorqueSensor",
    "Limits",
    "LoopConfig",
    "Result",
    "Scenario",
    "ScenarioError",
    "Scene",
    "SceneConfig",
    "SensorConfig",
    "Sweep",
    "Timeline",
    "Traces",
    "circle",
    "run",
    "sweep",
]
