"""MuJoCo simulation of the Sawyer surface-contact task (needs ``mujoco``).

Built at run time from the project's ``urdf/sawyer.urdf``: no model is
downloaded. See :mod:`asmc.sim.scene`.
"""

from asmc.sim.run import Result, circle, run
from asmc.sim.scene import ForceTorqueSensor, Scene, SceneConfig

__all__ = ["ForceTorqueSensor", "Result", "Scene", "SceneConfig", "circle", "run"]
