"""A virtual plate where the robot has no sensor (a test fixture): from the
measured joint state, the wrench a horizontal plate would put on the tool —
a spring and a damper along the plate's normal, viscous-regularised Coulomb
friction across it, a restoring torque on the tool's tilt — given as a robot
reports its estimated external wrench (a Franka's ``O_F_ext_hat_K``): in the
base frame, about a point (here the tool tip), for the driver's base-frame
input (:class:`asmc.Driver`'s ``wrench_at``).

``franka-sim`` estimates no external wrench (it reports zeros), so its tests
press on this plate instead. It is not physics: the arm does not feel it;
the controller only reads it.

Example::

    plate = VirtualPlate(chain, q_home, gap=0.005)        # 5 mm below the tool tip
    wrench, at = plate.wrench(q, qd)                       # base frame, about `at`
    qd_command, diagnostics = driver.tick(q, qd, wrench, reference, wrench_at=at)
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import asmc


@dataclass
class VirtualPlate:
    """A horizontal plate `gap` m below the tool tip at `q0` (base frame),
    SI units."""

    chain: asmc.Chain
    q0: np.ndarray
    gap: float = 0.005
    #: Normal spring, N/m, and damper, N·s/m (the scene's plate: 8.6 kN/m).
    stiffness: float = 8600.0
    damping: float = 50.0
    #: Coulomb friction and the sliding speed below which it is viscous, m/s.
    friction: float = 0.3
    slip: float = 0.005
    #: Torque per radian of the tool's tilt from the plate's normal, N·m/rad.
    tilt_stiffness: float = 27.0
    #: An obstacle: a wall across base x at this offset from the tool tip at
    #: `q0` (m; None: none) that pushes the tool back along −x (+x for a
    #: negative offset) with `wall_stiffness` N/m once it passes.
    wall: float | None = None
    wall_stiffness: float = 2000.0
    height: float = field(init=False)
    x0: float = field(init=False)

    def __post_init__(self) -> None:
        p = self.chain.kinematics(np.asarray(self.q0, dtype=float)).position
        self.height = float(p[2]) - self.gap
        self.x0 = float(p[0])

    def depth(self, q: np.ndarray) -> float:
        """How far the tool tip is below the plate's top, m (≤ 0: above)."""
        return self.height - float(self.chain.kinematics(q).position[2])

    def wrench(self, q: np.ndarray, qd: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(wrench, at)``: the plate's wrench on the tool, ``[f; τ]`` in base
        axes (N, N·m), and the point it is given about (the tool tip, base
        frame, m)."""
        k = self.chain.kinematics(q, qd)
        p = k.position
        depth = self.height - p[2]
        if depth <= 0.0:
            return np.zeros(6), p
        v = (k.jacobian_base @ qd)[:3]
        normal = max(self.stiffness * depth - self.damping * v[2], 0.0)
        slide = v[:2]
        speed = float(np.hypot(*slide))
        lateral = -self.friction * normal * slide / max(speed, self.slip)
        tool_z = k.rotation[:, 2]
        torque = self.tilt_stiffness * np.cross(tool_z, np.array([0.0, 0.0, -1.0]))
        if self.wall is not None:
            into = (p[0] - (self.x0 + self.wall)) * np.sign(self.wall)
            if into > 0.0:
                lateral = lateral - np.sign(self.wall) * np.array([self.wall_stiffness * into, 0.0])
        return np.array([lateral[0], lateral[1], normal, *torque]), p
