"""Each arm's data against numbers its maker published elsewhere than in
the document our data file was written from, so a transcription error in
`python/asmc/data/arms/*.toml` or `urdf/sawyer.urdf` fails here (the other
arm tests compare the files with themselves and with MuJoCo's reading of
the same file).

- **Panda** (data from Franka's DH table in the FCI documentation): the
  joint origins of Franka's own URDF, `franka_description/robots/
  panda_arm.xacro` (frankaemika/franka_ros, commit 034e284), multiplied out
  here; its joint limits.
- **Gen3** (data from the DH table of Kinova's user guide, rounded to
  0.1 mm): the joint origins of Kinova's URDF, `kortex_description/arms/
  gen3/7dof/urdf/gen3_macro.xacro` (Kinovarobotics/ros_kortex, commit
  5fce8b7); the reach of the 7-DoF arm in Kinova's specifications, 902 mm.
- **UR5e** (data from UR's DH table): the reach in UR's UR5e technical
  specifications, 850 mm, the fully stretched arm (all joints at 0).
- **Sawyer**: its URDF was written by hand from Rethink's
  `sawyer_description/urdf/sawyer_base.urdf.xacro` (RethinkRobotics/
  sawyer_robot, commit 2fe61d9), and no second Rethink document with
  kinematics was found; the test multiplies Rethink's origins out
  independently of our file (a transcription check only). Rethink's
  datasheet reach (1260 mm) matches no definition we could find (our chain's
  largest horizontal distance of the flange from joint 0's axis is
  1131 mm), so it is not tested.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import asmc
from asmc.sim import arms

PI = math.pi
#: (xyz, rpy) of each moving joint's origin, then of the flange, as the
#: maker's URDF gives them (rpy: fixed axes x, y, z).
PANDA = [
    ((0, 0, 0.333), (0, 0, 0)),
    ((0, 0, 0), (-PI / 2, 0, 0)),
    ((0, -0.316, 0), (PI / 2, 0, 0)),
    ((0.0825, 0, 0), (PI / 2, 0, 0)),
    ((-0.0825, 0.384, 0), (-PI / 2, 0, 0)),
    ((0, 0, 0), (PI / 2, 0, 0)),
    ((0.088, 0, 0), (PI / 2, 0, 0)),
    ((0, 0, 0.107), (0, 0, 0)),  # panda_joint8: the flange, panda_link8
]
PANDA_LIMITS = (
    [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973],
    [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973],
)
GEN3 = [
    ((0, 0, 0.15643), (3.1416, 2.7629e-18, -4.9305e-36)),
    ((0, 0.005375, -0.12838), (1.5708, 2.1343e-17, -1.1102e-16)),
    ((0, -0.21038, -0.006375), (-1.5708, 1.2326e-32, -2.9122e-16)),
    ((0, 0.006375, -0.21038), (1.5708, -6.6954e-17, -1.6653e-16)),
    ((0, -0.20843, -0.006375), (-1.5708, 2.2204e-16, -6.373e-17)),
    ((0, 0.00017505, -0.10593), (1.5708, 9.2076e-28, -8.2157e-15)),
    ((0, -0.10593, -0.00017505), (-1.5708, -5.5511e-17, 9.6396e-17)),
    ((0, 0, -0.0615250000000001), (3.14159265358979, 1.09937075168372e-32, 0)),  # end_effector
]
SAWYER = [
    ((0, 0, 0.08), (0, 0, 0)),
    ((0.081, 0.05, 0.237), (-1.57079632679, 1.57079632679, 0)),
    ((0, -0.14, 0.1425), (1.57079632679, 0, 0)),
    ((0, -0.042, 0.26), (-1.57079632679, 0, 0)),
    ((0, -0.125, -0.1265), (1.57079632679, 0, 0)),
    ((0, 0.031, 0.275), (-1.57079632679, 0, 0)),
    ((0, -0.11, 0.1053), (-1.57079632679, -0.17453, 3.1416)),
    ((0, 0, 0.0245), (0, 0, 1.570796)),  # right_hand
]
SAWYER_LIMITS = (
    [-3.0503, -3.8095, -3.0426, -3.0439, -2.9761, -2.9761, -4.7124],
    [3.0503, 2.2736, 3.0426, 3.0439, 2.9761, 2.9761, 4.7124],
)


def origin(xyz: tuple[float, ...], rpy: tuple[float, ...]) -> np.ndarray:
    """A URDF origin as a 4 × 4 transform: Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    t = np.eye(4)
    t[:3, :3] = (
        np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        @ np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    )
    t[:3, 3] = xyz
    return t


def maker_flange(joints: list[tuple[tuple[float, ...], tuple[float, ...]]], q: np.ndarray) -> np.ndarray:
    """The flange's pose at `q` from a maker's URDF origins (every joint
    turns about its own z)."""
    t = np.eye(4)
    for (xyz, rpy), qi in zip(joints[:-1], q, strict=True):
        c, s = math.cos(qi), math.sin(qi)
        t = t @ origin(xyz, rpy) @ np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    return t @ origin(*joints[-1])


def chain_to_flange(name: str) -> asmc.Chain:
    arm = arms.load(name)
    flange = {"sawyer": "right_hand", "panda": "panda_link8", "gen3": "end_effector_link", "ur5e": "flange"}[name]
    return asmc.Chain.from_urdf(str(arm.urdf), arm.base, flange)


@pytest.mark.parametrize(
    ("name", "joints", "tolerance"),
    [
        ("panda", PANDA, 1e-9),
        # Kinova's DH table is rounded to 0.1 mm and its URDF's angles to
        # 1e-4 rad: they differ by up to 0.4 mm at the flange; a wrong digit
        # of a link length is 1 mm or more.
        ("gen3", GEN3, 5e-4),
        # π written as 1.57079632679 and 3.1416: 1e-5 rad.
        ("sawyer", SAWYER, 2e-5),
    ],
)
def test_the_flange_is_where_the_makers_urdf_puts_it(name, joints, tolerance):
    chain = chain_to_flange(name)
    rng = np.random.default_rng(3)
    for q in [np.zeros(7), *rng.uniform(-2.5, 2.5, (30, 7))]:
        k, t = chain.kinematics(q), maker_flange(joints, q)
        np.testing.assert_allclose(k.position, t[:3, 3], atol=tolerance, rtol=0, err_msg=f"{name} at {q}")
        np.testing.assert_allclose(k.rotation, t[:3, :3], atol=max(tolerance, 2e-5), rtol=0, err_msg=f"{name} at {q}")


def test_the_panda_at_zero_has_its_flange_at_frankas_documented_point():
    """Franka's zero posture: the flange 88 mm in front of joint 1's axis,
    926 mm up, pointing down."""
    k = chain_to_flange("panda").kinematics(np.zeros(7))
    np.testing.assert_allclose(k.position, [0.088, 0.0, 0.926], atol=1e-9)
    np.testing.assert_allclose(k.rotation @ [0, 0, 1], [0, 0, -1], atol=1e-9)


@pytest.mark.parametrize(("name", "limits"), [("panda", PANDA_LIMITS), ("sawyer", SAWYER_LIMITS)])
def test_joint_limits_are_the_makers(name, limits):
    chain = chain_to_flange(name)
    lower, upper = np.array(chain.lower_limits), np.array(chain.upper_limits)
    np.testing.assert_allclose(lower, limits[0], atol=1e-9)
    np.testing.assert_allclose(upper, limits[1], atol=1e-9)


def test_the_ur5e_reaches_850_mm_stretched():
    """UR's technical specifications: reach 850 mm. At zero every link is
    stretched out level: the flange's distance from the base joint's axis."""
    k = chain_to_flange("ur5e").kinematics(np.zeros(6))
    assert math.hypot(k.position[0], k.position[1]) == pytest.approx(0.850, abs=0.001)


def test_the_gen3_reaches_902_mm():
    """Kinova's specifications (7 DoF): reach 902 mm, the flange's distance
    from the shoulder (joint 2's axis) with the arm stretched straight."""
    chain = chain_to_flange("gen3")
    shoulder = chain.kinematics(np.zeros(7))  # straight up at zero
    q2 = np.array([0, PI / 2, 0, 0, 0, 0, 0.0])  # the stretched arm laid level
    level = chain.kinematics(q2)
    up = np.array([0, 0, 0.2848])  # joint 2's axis: the DH table's d₁ above the base
    assert np.linalg.norm(shoulder.position - up) == pytest.approx(0.902, abs=0.002)
    assert np.linalg.norm(level.position - up) == pytest.approx(0.902, abs=0.002)
