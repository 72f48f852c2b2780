"""Tool calibration on the simulated arm (``asmc-sim calibrate``): move the
wrist through static poses out of contact, read the sensor raw (its own
frame, the tool's weight, a bias and noise in it), estimate the tool's mass,
centre of mass and the bias with :class:`asmc.Calibration`, and set the
estimate against the scene's truth (MuJoCo's model).

What it reads is what a real driver reads: the raw reading, and the
sensor's orientation from the library's kinematics (``Chain.kinematics``
times the sensor's mount in the tool, which a real arm takes from its URDF).
Each pose is held still for :data:`SETTLE` s, then :data:`AVERAGE` s of
readings (one per physics step) are averaged.

The goals (issue 27): mass within 2 %, centre of mass within 2 mm, force
bias within 0.05 N, with the shipped sensor noise (``sensor.noise`` = 0 in
every shipped scenario); the bias is a scenario sensor's default,
:data:`asmc.sim.sensor.NANO25_BIAS`.

Example::

    from asmc.sim.calibrate import calibrate

    result = calibrate("sawyer", noise=0.05)
    print(result.table())
    assert result.within_goals()
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import asmc
from asmc.sim.scene import Scene, SceneConfig
from asmc.sim.sensor import NANO25_BIAS, load_on_sensor

#: Stillness before a pose's readings, s.
SETTLE = 0.6
#: Readings averaged per pose, s.
AVERAGE = 0.5
#: Offsets of the last three joints from home, rad: the tool pointing down,
#: tilted both ways about two axes, turned about its own axis, and beyond.
WRIST_POSES = (
    (0.0, 0.0, 0.0),
    (0.9, 0.0, 0.0),
    (-0.9, 0.0, 0.0),
    (0.0, 0.9, 0.0),
    (0.0, -0.9, 0.0),
    (0.0, 0.0, 1.6),
    (0.9, 0.9, 1.6),
    (-0.9, 0.9, -1.6),
    (0.9, -0.9, 0.8),
    (-0.9, -0.9, -0.8),
    (1.3, 0.4, 3.0),
    (-1.3, -0.4, -3.0),
)
#: The goals: relative mass error, centre of mass error (m), force bias
#: error (N).
GOALS = {"mass": 0.02, "com": 0.002, "bias_force": 0.05}


@dataclass
class CalibrationResult:
    """An estimate against the truth."""

    robot: str
    noise: float
    estimate: dict
    mass: float
    com: np.ndarray
    bias: np.ndarray

    def errors(self) -> dict[str, float]:
        """Relative mass error, centre of mass error (m), largest force and
        torque bias errors (N, N·m)."""
        e = self.estimate
        return {
            "mass": abs(e["mass"] / self.mass - 1.0),
            "com": float(np.linalg.norm(e["com"] - self.com)),
            "bias_force": float(np.abs(e["bias"][:3] - self.bias[:3]).max()),
            "bias_torque": float(np.abs(e["bias"][3:] - self.bias[3:]).max()),
        }

    def within_goals(self) -> bool:
        """Whether every error is within :data:`GOALS`."""
        err = self.errors()
        return all(err[k] <= v for k, v in GOALS.items())

    def table(self) -> str:
        """Estimate, truth and error, one row per parameter."""
        e, err = self.estimate, self.errors()
        rows = [("parameter", "estimate", "truth", "error", "goal")]
        rows.append(("mass, kg", f"{e['mass']:.5f}", f"{self.mass:.5f}", f"{100 * err['mass']:.2f} %", "2 %"))
        for i, axis in enumerate("xyz"):
            rows.append((f"com {axis}, mm", f"{1e3 * e['com'][i]:.2f}", f"{1e3 * self.com[i]:.2f}", "", ""))
        rows.append(("com, |error|", "", "", f"{1e3 * err['com']:.2f} mm", "2 mm"))
        for i, name in enumerate(("fx", "fy", "fz", "tx", "ty", "tz")):
            unit = "N" if i < 3 else "N·m"
            error = f"{e['bias'][i] - self.bias[i]:+.4f} {unit}"
            rows.append((f"bias {name}, {unit}", f"{e['bias'][i]:.4f}", f"{self.bias[i]:.4f}", error, ""))
        rows.append(("bias force, max |error|", "", "", f"{err['bias_force']:.4f} N", "0.05 N"))
        width = [max(len(r[i]) for r in rows) for i in range(5)]
        lines = ["  ".join(c.ljust(w) for c, w in zip(r, width, strict=True)).rstrip() for r in rows]
        lines.append(
            f"{e['poses']} poses, residual {e['residual_force']:.4f} N / {e['residual_torque']:.5f} N·m, "
            f"excitation {e['excitation']:.3f} (weakest: {e['weakest']}); sensor noise {self.noise:g} N, N·m per step"
        )
        return "\n".join(lines)


def _move(scene: Scene, target: np.ndarray, timeout: float = 12.0) -> None:
    """Servo the joints to `target` (a proportional velocity command, at
    most 0.8 rad/s) until within 1e-4 rad and still, then hold
    :data:`SETTLE` s."""
    dt = scene.config.timestep
    for _ in range(round(timeout / dt)):
        scene.step(np.clip(3.0 * (target - scene.q), -0.8, 0.8))
        if np.abs(target - scene.q).max() < 1e-4 and np.abs(scene.qd).max() < 1e-4:
            break
    else:
        raise RuntimeError(f"the arm did not reach the pose {np.round(target, 3)} in {timeout:g} s")
    for _ in range(round(SETTLE / dt)):
        scene.step(np.clip(3.0 * (target - scene.q), -0.8, 0.8))


def calibrate(
    robot: str = "sawyer",
    *,
    noise: float = 0.0,
    bias: tuple[float, ...] = NANO25_BIAS,
    seed: int = 0,
    poses: tuple[tuple[float, float, float], ...] = WRIST_POSES,
    average: float = AVERAGE,
) -> CalibrationResult:
    """Calibrate the tool of `robot`'s scene from `poses` (offsets of the
    last three joints from home, rad; clipped 0.1 rad inside the joint
    limits), the sensor reading its raw wrench plus `bias` and Gaussian
    `noise` (N and N·m, standard deviation per physics step, seeded),
    each pose's reading the mean over `average` s."""
    scene = Scene.build(SceneConfig(robot=robot, preload=-0.2))  # the plate 20 cm below the tool
    try:
        m, d, ids = scene.model, scene.data, scene.ids
        chain = scene.arm.chain()
        rng = np.random.default_rng(seed)
        bias_v = np.asarray(bias, dtype=float)
        site, tip = ids["ft"], ids["tool_tip"]
        # The sensor's mount in the tool frame (fixed: what the URDF gives).
        mount = d.site_xmat[tip].reshape(3, 3).T @ d.site_xmat[site].reshape(3, 3)
        home = np.array(scene.config.home, dtype=float)
        lower, upper = chain.lower_limits + 0.1, chain.upper_limits - 0.1
        cal = asmc.Calibration(m.opt.gravity.copy())
        dt = scene.config.timestep
        for offsets in poses:
            target = home.copy()
            target[-3:] += offsets
            target = np.clip(target, lower, upper)
            _move(scene, target)
            n = max(round(average / dt), 1)
            readings = np.empty((n, 6))
            for k in range(n):
                scene.step(np.clip(3.0 * (target - scene.q), -0.8, 0.8))
                readings[k] = load_on_sensor(d.sensordata)
            readings += bias_v + rng.normal(0.0, noise, readings.shape) if noise > 0 else bias_v
            cal.add(readings.mean(axis=0), chain.kinematics(scene.q).rotation @ mount)
        estimate = cal.solve()
        rs, ps = d.site_xmat[site].reshape(3, 3), d.site_xpos[site]
        return CalibrationResult(
            robot=robot,
            noise=noise,
            estimate=estimate,
            mass=float(m.body_subtreemass[ids["tool"]]),
            com=rs.T @ (d.subtree_com[ids["tool"]] - ps),
            bias=bias_v,
        )
    finally:
        scene.close()
