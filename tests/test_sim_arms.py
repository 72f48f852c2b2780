"""Any arm: the shipped arm files (asmc.sim.arms), their URDFs against the
manufacturers' DH tables and against MuJoCo, the bindings with 6 and 7
joints, and the paper's circle and an obstacle run on each arm."""

from __future__ import annotations

import math
import subprocess
import sys
import tomllib
from pathlib import Path

import mujoco
import numpy as np
import pytest

import asmc
from asmc.sim import arms
from asmc.sim.runner import run
from asmc.sim.scenario import Scenario, ScenarioError
from asmc.sim.scene import Scene, SceneConfig

import doc_numbers
import mujoco_reference as ref

ROOT = Path(__file__).resolve().parents[1]
OTHERS = ("panda", "ur5e", "gen3")


def test_the_shipped_arms():
    assert arms.names() == ["gen3", "panda", "sawyer", "ur5e"]
    dofs = {n: arms.load(n).dof for n in arms.names()}
    assert dofs == {"gen3": 7, "panda": 7, "sawyer": 7, "ur5e": 6}
    for name in arms.names():
        arm = arms.load(name)
        chain = arm.chain()
        assert tuple(chain.joint_names) == arm.joints and chain.tip_link == "tool_tip"
        assert arm.sources, name


@pytest.mark.parametrize("name", arms.names())
def test_every_home_puts_the_tool_face_down_with_its_sides_on_the_base_axes(name):
    """The same task geometry on every arm: at home the tool's z axis points
    straight down (into a level plate) and its sides face the base x and y
    axes, as on the Sawyer (the obstacles meet a side, not a corner), with
    every joint within its limits and the arm away from a singularity."""
    arm = arms.load(name)
    chain = arm.chain()
    q = np.array(arm.home)
    k = chain.kinematics(q)
    np.testing.assert_allclose(k.rotation[:, 2], [0, 0, -1], rtol=0, atol=6e-3)  # the Sawyer's paper home: 0.3°
    np.testing.assert_allclose(np.abs(k.rotation[:2, :2]), [[0, 1], [1, 0]], rtol=0, atol=6e-3)
    assert np.all(q > chain.lower_limits + 0.1) and np.all(q < chain.upper_limits - 0.1)
    assert np.linalg.svd(k.jacobian_tool, compute_uv=False).min() > 0.1


def test_the_generated_urdfs_are_current():
    done = subprocess.run(
        [sys.executable, str(ROOT / "urdf" / "generate.py"), "--check"], capture_output=True, text=True, check=False
    )
    assert done.returncode == 0, done.stderr


def dh_flange(table: dict, q: np.ndarray) -> np.ndarray:
    """The flange pose from the DH table, multiplied out literally (Craig's
    modified or the classic convention, as the file says)."""

    def rx(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])

    def rz(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])

    def tx(a):
        t = np.eye(4)
        t[0, 3] = a
        return t

    def tz(d):
        t = np.eye(4)
        t[2, 3] = d
        return t

    t = np.eye(4)
    if "base_dh" in table:
        a, d, alpha, theta = table["base_dh"]
        t = rz(theta) @ tz(d) @ tx(a) @ rx(alpha)
    for (a, d, alpha, offset), qi in zip(table["dh"], q, strict=True):
        if table["convention"] == "modified":
            t = t @ rx(alpha) @ tx(a) @ rz(qi + offset) @ tz(d)
        else:
            t = t @ rz(qi + offset) @ tz(d) @ tx(a) @ rx(alpha)
    if "flange_dh" in table:
        a, d, alpha, theta = table["flange_dh"]
        t = t @ rx(alpha) @ tx(a) @ rz(theta) @ tz(d)
    return t


@pytest.mark.parametrize("name", OTHERS)
def test_the_urdf_chain_is_the_manufacturers_dh_table(name):
    """Tool tip = DH flange + 31.6 mm along the flange's z (sensor 21.6 mm,
    tool 10 mm), at 200 random joint positions (the URDF keeps 12
    significant digits)."""
    table = tomllib.loads((arms.ARMS / f"{name}.toml").read_text())["kinematics"]
    chain = arms.load(name).chain()
    rng = np.random.default_rng(3)
    lo = np.where(np.isfinite(chain.lower_limits), chain.lower_limits, -np.pi)
    hi = np.where(np.isfinite(chain.upper_limits), chain.upper_limits, np.pi)
    for _ in range(200):
        q = rng.uniform(lo, hi)
        flange = dh_flange(table, q)
        tip = flange[:3, 3] + 0.0316 * flange[:3, 2]
        position, rotation = chain.pose(q)
        np.testing.assert_allclose(position, tip, rtol=0, atol=1e-10)
        np.testing.assert_allclose(rotation, flange[:3, :3], rtol=0, atol=1e-10)


@pytest.mark.parametrize("name", OTHERS)
def test_kinematics_match_mujoco(name):
    """Pose, both Jacobians and J̇q̇ of asmc's chain against MuJoCo's reading
    of the same URDF, at 100 random states within the limits."""
    arm = arms.load(name)
    model, site = ref.load_model(arm.urdf)
    data = mujoco.MjData(model)
    assert model.nq == arm.dof
    chain = arm.chain()
    rng = np.random.default_rng(4)
    lo = np.where(np.isfinite(chain.lower_limits), chain.lower_limits, -np.pi)
    hi = np.where(np.isfinite(chain.upper_limits), chain.upper_limits, np.pi)
    for _ in range(100):
        q, qd = rng.uniform(lo, hi), rng.uniform(-1.0, 1.0, arm.dof)
        mj = ref.site_kinematics(model, data, site, q, qd)
        k = chain.kinematics(q, qd)
        np.testing.assert_allclose(k.position, mj["p"], rtol=0, atol=1e-12)
        np.testing.assert_allclose(k.rotation, mj["R"], rtol=0, atol=1e-12)
        j0 = np.vstack([mj["Jv"], mj["Jw"]])
        np.testing.assert_allclose(k.jacobian_base, j0, rtol=0, atol=1e-12)
        blk = np.kron(np.eye(2), mj["R"].T)
        np.testing.assert_allclose(k.jacobian_tool, blk @ j0, rtol=0, atol=1e-12)
        np.testing.assert_allclose(k.jdot_qdot_base, mj["Jdqd"], rtol=0, atol=1e-10)


@pytest.mark.parametrize("name", OTHERS)
def test_the_scene_builds_the_arm_with_its_servos_and_limits(name):
    arm = arms.load(name)
    scene = Scene.build(SceneConfig(robot=name))
    m, chain = scene.model, arm.chain()
    assert scene.dof == arm.dof and m.nu == arm.dof
    assert [m.actuator(i).name for i in range(m.nu)] == [f"servo_{j}" for j in arm.joints]
    assert scene.q == pytest.approx(np.array(arm.home), abs=1e-12)
    # Servo torques: the URDF's efforts; joint ranges: the URDF's (none on a continuous joint).
    np.testing.assert_allclose(m.jnt_actfrcrange[: arm.dof, 1], chain.effort_limits, rtol=0, atol=1e-12)
    limited = np.isfinite(chain.lower_limits)
    assert list(m.jnt_limited[: arm.dof].astype(bool)) == list(limited)
    np.testing.assert_allclose(m.jnt_range[: arm.dof][limited, 0], chain.lower_limits[limited], rtol=0, atol=1e-12)
    # The same sensor, tool and plate: the plate right under the tool face at home.
    tip = scene.data.site_xpos[scene.ids["tool_tip"]]
    plate = scene.data.geom_xpos[m.geom("plate").id]
    assert plate[:2] == pytest.approx(tip[:2] + np.array(arm.plate_offset), abs=1e-9)
    assert plate[2] + m.geom_size[m.geom("plate").id][2] == pytest.approx(tip[2] + scene.config.preload, abs=1e-9)
    scene.close()


def test_bad_robots_and_lengths_are_named():
    with pytest.raises(arms.ArmError, match="robot: no arm 'kuka'"):
        arms.load("kuka")
    with pytest.raises(ScenarioError, match="robot: expected one of"):
        Scenario.load("circle", {"robot": "kuka"})
    with pytest.raises(ScenarioError, match=r"scene\.home: expected 6 finite numbers"):
        Scenario.load("circle", {"robot": "ur5e", "scene.home": [0.0] * 7}).scene_config()
    with pytest.raises(ValueError, match=r"scene\.servo_kp: expected 6 values for the Universal Robots UR5e"):
        SceneConfig(robot="ur5e", servo_kp=(1.0,) * 7)
    # --set of one joint of the arm's own list.
    s = Scenario.load("circle-ur5e", {"scene.home[5]": 0.25})
    assert s.scene_config().home == (*arms.load("ur5e").home[:5], 0.25)


def test_six_joint_bindings():
    """A 6-joint chain through every binding: configs take their joint
    count from posture.q0, a mismatch is a ValueError naming it, arrays are
    checked against the chain's count, the recorder logs 6 joints."""
    arm = arms.load("ur5e")
    chain = arm.chain()
    assert chain.dof == 6 and len(chain.joint_names) == 6 and chain.lower_limits.shape == (6,)
    cfg = asmc.AsmcConfig.sawyer()
    assert cfg.dof == 7
    mismatch = r"posture\.q0: the config's home posture has 7 joint angles but the chain has 6"
    with pytest.raises(ValueError, match=mismatch):
        asmc.Asmc(chain, cfg)
    with pytest.raises(ValueError, match=r"posture\.q0: expected 6 or 7 numbers \(rad, one per joint\), got 5"):
        cfg["posture.q0"] = [0.0] * 5
    cfg["posture.q0"] = list(arm.home)
    assert cfg.dof == 6 and cfg["posture.q0"] == list(arm.home)
    assert cfg["u_plus"] == asmc.AsmcConfig.sawyer()["u_plus"]  # the rest carries over
    assert asmc.AsmcConfig.from_dict({"posture": {"q0": list(arm.home), "kv": 2.0}}).dof == 6
    ctl = asmc.Asmc(chain, cfg)
    assert ctl.dof == 6 and ctl.config.dof == 6
    q = np.array(arm.home)
    pose = chain.kinematics(q).pose_vector
    with pytest.raises(ValueError, match=r"q: expected a float64 array of shape \(6,\)"):
        ctl.step(np.zeros(7), np.zeros(6), np.zeros(6), pose)
    qdd, d = ctl.step(q, np.zeros(6), np.array([0.0, 0.0, -5.0, 0.0, 0.0, 0.0]), pose)
    assert qdd.shape == (6,) and np.isfinite(qdd).all()
    assert d.contributions.shape == (3, 6) and d.residual_level3.shape == (6,)
    np.testing.assert_allclose(d.contributions.sum(axis=0), qdd, rtol=0, atol=1e-12)
    cac_cfg = asmc.AdmittanceConfig.paper()
    cac_cfg["posture.q0"] = list(arm.home)
    cac = asmc.Admittance(chain, cac_cfg)
    assert cac.step(q, np.zeros(6), np.array([0.0, 0.0, -5.0, 0.0, 0.0, 0.0]), pose)[0].shape == (6,)
    with pytest.raises(ValueError, match=mismatch):
        asmc.Admittance(chain, asmc.AdmittanceConfig.paper())


def test_a_six_joint_recording_reads_back(tmp_path):
    from mcap.reader import make_reader

    arm = arms.load("ur5e")
    chain = arm.chain()
    cfg = asmc.AsmcConfig.sawyer()
    cfg["posture.q0"] = list(arm.home)
    ctl = asmc.Asmc(chain, cfg)
    q = np.array(arm.home)
    pose = chain.kinematics(q).pose_vector
    with pytest.raises(ValueError, match="dof: 7 joints, but the chain has 6"):
        asmc.Recorder(str(tmp_path / "bad.mcap"), chain=chain, dof=7)
    seven = asmc.Recorder(str(tmp_path / "seven.mcap"))
    _, d = ctl.step(q, np.zeros(6), np.array([0.0, 0.0, -5.0, 0.0, 0.0, 0.0]), pose)
    with pytest.raises(ValueError, match="diagnostics: of a 6-joint controller, but the recorder records 7 joints"):
        seven.record(0.0, d, np.zeros(7))
    seven.close()
    path = tmp_path / "ur5e.mcap"
    with asmc.Recorder(str(path), {"robot": "ur5e"}, chain=chain) as rec:
        assert rec.dof == 6
        for i in range(5):
            w = np.array([0.0, 0.0, -5.0 - i, 0.0, 0.0, 0.0])
            qdd, d = ctl.step(q, np.zeros(6), w, pose)
            rec.record(0.02 * i, d, 0.02 * qdd)
    import json

    with path.open("rb") as f:
        states = [json.loads(m.data) for _, c, m in make_reader(f).iter_messages(topics=["/joint_states"])]
    assert len(states) == 5 and all(len(s["position"]) == 6 and len(s["velocity_command"]) == 6 for s in states)
    np.testing.assert_allclose(states[0]["position"], q, rtol=0, atol=1e-12)


#: docs/arms.md's names of the arms → their circle scenario.
CIRCLES = {"Sawyer": "circle", "Panda": "circle-panda", "UR5e": "circle-ur5e", "Gen3": "circle-gen3"}


@pytest.mark.parametrize("row", doc_numbers.table("arms.md", "`asmc-sim sweep arms-circle` (30 s)"), ids=lambda r: r[0])
def test_the_circle_on_each_arm_gives_the_docs_table(row):
    """The paper's circle at full length (30 s) on each arm: docs/arms.md's
    table, within what another machine's rounding moves a chaotic
    sliding-mode run by (a few %)."""
    m = run(Scenario.load(CIRCLES[row[0]])).metrics()
    fz_mean, rms, peak = (doc_numbers.number(c) for c in row[1:4])
    fx, fy = (float(v) for v in row[4].split(","))
    tracking = doc_numbers.number(row[5])
    assert m["status"] == "completed" and m["faults"] == [], m
    assert m["fz_mean"] == pytest.approx(fz_mean, abs=0.15)
    assert m["fz_error_rms"] == pytest.approx(rms, rel=0.1)
    assert m["fz_error_peak"] == pytest.approx(peak, rel=0.15)
    assert m["max_abs_fx"] == pytest.approx(fx, rel=0.15) and m["max_abs_fy"] == pytest.approx(fy, rel=0.15)
    assert 1e3 * m["tracking_rms"] == pytest.approx(tracking, abs=0.15)


def test_a_ur5e_run_records_replays_and_renders(tmp_path):
    """A recorded UR5e run: its log holds 6 joints and names the arm, the
    Foxglove layout is written beside it, and the replay builds the UR5e
    scene again (a render of 0.5 s)."""
    import json

    from asmc.sim.render import read, render

    path = tmp_path / "circle-ur5e.mcap"
    run(Scenario.load("circle-ur5e", {"duration": 2.0}), record=path)
    assert path.with_suffix(".layout.json").is_file()
    rp = read(path)
    assert rp.scenario.robot == "ur5e" and rp.q.shape == (100, 6)
    assert json.loads(path.with_suffix(".json").read_text())["status"] == "completed"
    done = render(path, tmp_path / "clip.mp4", fps=10, size=(160, 120), start=1.0, end=1.5)
    assert done["frames"] == 6
