"""Franka Research 3's motion limits, as the FCI enforces them on a joint
velocity command: what :mod:`asmc.robots.franka` keeps to on an FR3 and a
Panda alike.

Every number is Franka's. libfranka 0.21 reads them from the FR3's URDF
(``<limit>`` and ``<position_based_velocity_limits>``,
``include/franka/joint_velocity_limits.h``); the deprecated
``computeUpperLimitsJointVelocity`` / ``computeLowerLimitsJointVelocity``
of ``include/franka/rate_limiting.h`` hard-code the same ones, and
franka-sim's ``limits/tables.py`` enforces them. The acceleration and jerk
limits are the FR3's "Robot and interface specifications" (10 rad/s²,
5000 rad/s³ on every joint).

**The velocity envelope.** An FR3's joint velocity limit shrinks near
each stop so that the joint can still stop at its deceleration limit::

    upper(q) = min(v_max, max(0, −v_offset + √(2 d_max (q_upper − q))))
    lower(q) = max(−v_max, min(0, v_offset − √(2 d_max (q − q_lower))))

A command outside it is ``joint_motion_generator_velocity_limits_violation``
(the motion aborts). :func:`envelope` gives it for a chain's joints, within
the chain's own (URDF) position and velocity limits as well.

Example::

    import numpy as np
    from asmc.robots import fr3

    lower, upper = fr3.envelope(np.zeros(7) + [0, 0, 0, -1.5, 0, 1.5, 2.9])
    assert upper[6] < 1.0 < fr3.MAX_VELOCITY[6]  # joint 7 near its stop
"""

from __future__ import annotations

import numpy as np

#: Joint position range, rad (``<limit lower= upper=>``, joints 1–7).
POSITION = np.array(
    [
        (-2.7501, 2.7501),
        (-1.7918, 1.7918),
        (-2.9065, 2.9065),
        (-3.0481, -0.1458),
        (-2.8101, 2.8101),
        (0.5409, 4.5205),
        (-3.0196, 3.0196),
    ]
)
#: ``<limit velocity=>``, rad/s.
MAX_VELOCITY = np.array([2.62, 2.62, 2.62, 2.62, 5.26, 4.18, 5.26])
#: ``<position_based_velocity_limits velocity_offset=>``, rad/s.
VELOCITY_OFFSET = np.array([0.30, 0.20, 0.20, 0.30, 0.35, 0.35, 0.35])
#: ``<position_based_velocity_limits deceleration_limit=>``, rad/s².
DECELERATION = np.array([6.0, 2.585, 3.5, 4.0, 17.0, 5.5, 17.0])
#: Joint acceleration (rad/s²) and jerk (rad/s³) limits.
ACCELERATION = np.full(7, 10.0)
JERK = np.full(7, 5000.0)


def envelope(
    q: np.ndarray,
    position: np.ndarray | None = None,
    velocity: np.ndarray | None = None,
    margin: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """The lower and upper joint velocity limits at `q` (rad/s): the FR3's
    envelope (module docstring), on the intersection of its position range
    and `position` (rows ``(lower, upper)``, e.g. a Panda URDF's), capped
    by `velocity`, and scaled by `margin` (≤ 1)."""
    q = np.asarray(q, dtype=float)
    lo, hi = POSITION[:, 0], POSITION[:, 1]
    vmax = MAX_VELOCITY
    if position is not None:
        lo, hi = np.maximum(lo, position[:, 0]), np.minimum(hi, position[:, 1])
    if velocity is not None:
        vmax = np.minimum(vmax, velocity)
    ramp_up = np.sqrt(np.maximum(0.0, 2.0 * DECELERATION * (hi - q)))
    ramp_down = np.sqrt(np.maximum(0.0, 2.0 * DECELERATION * (q - lo)))
    upper = np.minimum(vmax, np.maximum(0.0, ramp_up - VELOCITY_OFFSET))
    lower = np.maximum(-vmax, np.minimum(0.0, VELOCITY_OFFSET - ramp_down))
    return margin * lower, margin * upper
