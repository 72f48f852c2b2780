"""Independent kinematic reference for asmc-core: ``urdf/sawyer.urdf`` loaded by MuJoCo.

MuJoCo reads the project's URDF with its own parser; a site on the ``tool_tip``
body is the tool frame. For random joint states it gives the site pose,
``mj_jacSite`` (base-frame geometric Jacobian) and ``mj_jacDot`` times the joint
velocities (``J̇₀ q̇``). The Rust tests match asmc-core against the committed
fixture this writes; ``test_mujoco_reference.py`` checks that the fixture is
current and that MuJoCo's ``J̇`` agrees with finite differences.

Regenerate after changing the URDF::

    python tests/mujoco_reference.py
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

import mujoco
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
URDF = ROOT / "urdf" / "sawyer.urdf"
FIXTURES = ROOT / "tests" / "fixtures"
KINEMATICS_CSV = FIXTURES / "sawyer_mujoco_kinematics.csv"
JOINTS_CSV = FIXTURES / "sawyer_mujoco_joints.csv"
SEED = 20261214
COUNT = 1000
QD_SCALE = 2.0  # rad/s, joint velocities drawn from [-QD_SCALE, QD_SCALE]
TIP_BODY = "tool_tip"

KINEMATICS_COLUMNS = (
    [f"q{i}" for i in range(7)]
    + [f"qd{i}" for i in range(7)]
    + [f"p{a}" for a in "xyz"]
    + [f"R{r}{c}" for r in range(3) for c in range(3)]
    + [f"Jv{r}_{c}" for r in range(3) for c in range(7)]
    + [f"Jw{r}_{c}" for r in range(3) for c in range(7)]
    + [f"Jdqd{i}" for i in range(6)]
)


def load_model(urdf: Path = URDF) -> tuple[mujoco.MjModel, int]:
    """An arm (the Sawyer by default) as MuJoCo compiles its URDF, with a
    site at ``tool_tip``."""
    spec = mujoco.MjSpec.from_file(str(urdf))
    spec.body(TIP_BODY).add_site(name=TIP_BODY)
    model = spec.compile()
    return model, model.site(TIP_BODY).id


def site_kinematics(
    model: mujoco.MjModel, data: mujoco.MjData, site: int, q: np.ndarray, qd: np.ndarray
) -> dict[str, np.ndarray]:
    """Pose, Jacobian and J̇·q̇ of the tool site at (q, qd), base frame."""
    data.qpos[:] = q
    data.qvel[:] = qd
    mujoco.mj_kinematics(model, data)
    mujoco.mj_comPos(model, data)
    mujoco.mj_comVel(model, data)
    jacp = np.zeros((3, model.nv))
    jacr = np.zeros((3, model.nv))
    mujoco.mj_jacSite(model, data, jacp, jacr, site)
    jdp = np.zeros((3, model.nv))
    jdr = np.zeros((3, model.nv))
    body = model.site_bodyid[site]
    mujoco.mj_jacDot(model, data, jdp, jdr, data.site_xpos[site], body)
    return {
        "p": data.site_xpos[site].copy(),
        "R": data.site_xmat[site].reshape(3, 3).copy(),
        "Jv": jacp,
        "Jw": jacr,
        "Jdqd": np.concatenate([jdp @ qd, jdr @ qd]),
    }


def random_states(model: mujoco.MjModel, count: int = COUNT, seed: int = SEED):
    """``count`` joint states: q uniform within the joint limits, qd uniform."""
    rng = np.random.default_rng(seed)
    lo, hi = model.jnt_range[:, 0], model.jnt_range[:, 1]
    for _ in range(count):
        q = rng.uniform(lo, hi)
        qd = rng.uniform(-QD_SCALE, QD_SCALE, size=model.nv)
        yield q, qd


def kinematics_rows(count: int = COUNT, seed: int = SEED) -> list[list[float]]:
    """Rows of the kinematics fixture, in ``KINEMATICS_COLUMNS`` order."""
    model, site = load_model()
    data = mujoco.MjData(model)
    rows = []
    for q, qd in random_states(model, count, seed):
        k = site_kinematics(model, data, site, q, qd)
        row = np.concatenate([q, qd, k["p"], k["R"].ravel(), k["Jv"].ravel(), k["Jw"].ravel(), k["Jdqd"]])
        rows.append([float(x) for x in row])
    return rows


def joint_rows() -> list[list[object]]:
    """Per joint: name, limits and, at q = 0, anchor and axis in the base frame."""
    model, _ = load_model()
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    return [
        [model.joint(j).name, *map(float, model.jnt_range[j]), *map(float, data.xanchor[j]), *map(float, data.xaxis[j])]
        for j in range(model.njnt)
    ]


def write_csv(path: Path, header: list[str], rows: list[list[object]]) -> None:
    # repr() of a float round-trips exactly, so the fixture holds MuJoCo's doubles.
    with path.open("w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(header)
        w.writerows([[repr(x) if isinstance(x, float) else x for x in r] for r in rows])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=COUNT)
    args = parser.parse_args()
    FIXTURES.mkdir(parents=True, exist_ok=True)
    write_csv(KINEMATICS_CSV, KINEMATICS_COLUMNS, kinematics_rows(args.count))
    header = ["joint", "lower", "upper", "anchor_x", "anchor_y", "anchor_z", "axis_x", "axis_y", "axis_z"]
    write_csv(JOINTS_CSV, header, joint_rows())
    print(f"wrote {KINEMATICS_CSV.relative_to(ROOT)} ({args.count} states), {JOINTS_CSV.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
