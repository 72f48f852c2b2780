"""Run by franka-sim's own Python (MuJoCo 3.2, not asmc's): the MJCF of an
arm for franka-sim, written by MuJoCo from a URDF, with no collisions
between the arm's simplified link shapes (they fold the arm during the
server's settle) and a joint armature like a real arm's (0.1 kg·m²: without
it the server's velocity servo is unstable at 1 ms).

    python mjcf.py URDF OUT.xml
"""

import sys

import mujoco

ARMATURE = 0.1


def main() -> None:
    urdf, out = sys.argv[1], sys.argv[2]
    spec = mujoco.MjSpec.from_file(urdf)
    for geom in spec.geoms:
        geom.contype = 0
        geom.conaffinity = 0
    for joint in spec.joints:
        joint.armature = ARMATURE
    spec.compile()
    with open(out, "w") as f:
        f.write(spec.to_xml())


if __name__ == "__main__":
    main()
