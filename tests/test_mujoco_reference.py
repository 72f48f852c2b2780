"""The MuJoCo reference behind the Rust kinematics tests is sound and current.

- MuJoCo reads ``urdf/sawyer.urdf`` as we wrote it (bodies, masses, joints,
  the q = 0 positions published with the Sawyer description);
- the committed fixtures are what ``mujoco_reference.py`` writes today (so a
  URDF edit without regenerating them fails here);
- ``mj_jacDot`` agrees with central differences of ``mj_jacSite``, so the
  J̇q̇ the Rust code is held to is itself right.
"""

from __future__ import annotations

import csv
import xml.etree.ElementTree as ET

import mujoco
import numpy as np
import pytest

import mujoco_reference as ref


@pytest.fixture(scope="module")
def model_site():
    return ref.load_model()


def read_csv(path):
    with path.open() as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_mujoco_reads_every_link_and_mass_of_the_urdf(model_site):
    model, _ = model_site
    urdf = ET.parse(ref.URDF).getroot()
    masses = {
        link.get("name"): float(link.find("inertial/mass").get("value")) if link.find("inertial") is not None else 0.0
        for link in urdf.iter("link")
    }
    bodies = {model.body(i).name: model.body_mass[i] for i in range(1, model.nbody)}
    # fusestatic="false": the fixed frames (head, right_hand, ft_sensor, tool, tool_tip) stay bodies.
    assert set(bodies) == set(masses)
    for name, mass in masses.items():
        assert bodies[name] == pytest.approx(mass, rel=1e-12), name
    assert [model.joint(j).name for j in range(model.njnt)] == [f"right_j{i}" for i in range(7)]
    assert model.nq == model.nv == 7


def test_joint_anchors_at_zero_match_the_published_positions(model_site):
    model, site = model_site
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    published = {
        "right_j1": [0.081, 0.05, 0.317],
        "right_j2": [0.221, 0.1925, 0.317],
        "right_j3": [0.481, 0.1505, 0.317],
        "right_j4": [0.606, 0.024, 0.317],
        "right_j5": [0.881, 0.055, 0.317],
        "right_j6": [0.991, 0.1603, 0.317],
    }
    for name, pos in published.items():
        np.testing.assert_allclose(data.xanchor[model.joint(name).id], pos, rtol=0, atol=1e-6, err_msg=name)
    np.testing.assert_allclose(data.xpos[model.body("right_hand").id], [1.0155, 0.1603, 0.317], rtol=0, atol=1e-6)
    # tool_tip: 21.6 mm sensor + 10 mm tool beyond the flange, along its z axis (+x at q = 0).
    np.testing.assert_allclose(data.site_xpos[site], [1.0155 + 0.0316, 0.1603, 0.317], rtol=0, atol=1e-6)


def test_tool_geometry(model_site):
    model, _ = model_site
    tool = model.body("tool").id
    boxes = [
        g
        for g in range(model.ngeom)
        if model.geom_bodyid[g] == tool and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX
    ]
    assert boxes, "the tool body has no box geom"
    np.testing.assert_allclose(model.geom_size[boxes[0]] * 2, [0.043, 0.043, 0.010], rtol=0, atol=1e-12)


def test_kinematics_fixture_is_current():
    header, rows = read_csv(ref.KINEMATICS_CSV)
    assert header == ref.KINEMATICS_COLUMNS
    assert len(rows) >= 1000
    fresh = np.array(ref.kinematics_rows(count=50))
    committed = np.array(rows[:50], dtype=float)
    np.testing.assert_allclose(committed, fresh, rtol=0, atol=1e-12)


def test_joints_fixture_is_current():
    _, rows = read_csv(ref.JOINTS_CSV)
    fresh = ref.joint_rows()
    assert [r[0] for r in rows] == [r[0] for r in fresh]
    np.testing.assert_allclose(
        np.array([r[1:] for r in rows], dtype=float), np.array([r[1:] for r in fresh]), rtol=0, atol=1e-12
    )


def test_mj_jacdot_matches_central_differences(model_site):
    model, site = model_site
    data = mujoco.MjData(model)
    h = 1e-6
    for q, qd in ref.random_states(model, count=100, seed=7):
        k = ref.site_kinematics(model, data, site, q, qd)
        plus = ref.site_kinematics(model, data, site, q + h * qd, qd)
        minus = ref.site_kinematics(model, data, site, q - h * qd, qd)
        fd = np.concatenate([(plus["Jv"] - minus["Jv"]) @ qd, (plus["Jw"] - minus["Jw"]) @ qd]) / (2 * h)
        np.testing.assert_allclose(k["Jdqd"], fd, rtol=0, atol=1e-6 * (1 + np.abs(fd).max()))
