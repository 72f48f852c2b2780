"""The Python bindings: arrays in and out, typed errors naming the argument,
configs as dicts, and agreement with MuJoCo's kinematics."""

from __future__ import annotations

import csv
import re
import subprocess
import sys

import numpy as np
import pytest

import asmc

import mujoco_reference as ref

BASE, TIP = "right_arm_base_link", "tool_tip"


@pytest.fixture(scope="module")
def chain() -> asmc.Chain:
    return asmc.Chain.from_urdf(str(ref.URDF), BASE, TIP)


def in_contact() -> asmc.AsmcConfig:
    c = asmc.AsmcConfig.sawyer()
    c["approach.enabled"] = False
    return c


def test_kinematics_match_mujoco(chain):
    with ref.KINEMATICS_CSV.open() as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:201], dtype=float)
    col = {h: i for i, h in enumerate(header)}
    for row in data:
        q = row[[col[f"q{i}"] for i in range(7)]]
        qd = row[[col[f"qd{i}"] for i in range(7)]]
        k = chain.kinematics(q, qd)
        np.testing.assert_allclose(k.position, row[[col[f"p{a}"] for a in "xyz"]], rtol=0, atol=1e-9)
        rot = row[[col[f"R{r}{c}"] for r in range(3) for c in range(3)]].reshape(3, 3)
        np.testing.assert_allclose(k.rotation, rot, rtol=0, atol=1e-9)
        jv = row[[col[f"Jv{r}_{c}"] for r in range(3) for c in range(7)]].reshape(3, 7)
        jw = row[[col[f"Jw{r}_{c}"] for r in range(3) for c in range(7)]].reshape(3, 7)
        np.testing.assert_allclose(k.jacobian_base, np.vstack([jv, jw]), rtol=0, atol=1e-9)
        np.testing.assert_allclose(k.jdot_qdot_base, row[[col[f"Jdqd{i}"] for i in range(6)]], rtol=0, atol=1e-9)
    assert chain.dof == 7 and chain.joint_names[0] == "right_j0"
    assert chain.lower_limits.shape == (7,) and chain.lower_limits.dtype == np.float64


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        (np.zeros(6), "q: expected a float64 array of shape (7,)"),
        (np.zeros(7, dtype=np.float32), "q: expected a float64 array"),
        (np.zeros((7, 1)), "q: expected a float64 array"),
        ([0.0] * 7, "q: expected a float64 array"),
        ("seven", "q: expected a float64 array"),
        (None, "q: expected a float64 array"),
    ],
)
def test_bad_arrays_raise_value_errors_naming_the_argument(chain, bad, message):
    ctl = asmc.Asmc(chain, in_contact())
    p = chain.kinematics(np.zeros(7)).pose_vector
    with pytest.raises(ValueError, match=re.escape(message)):
        ctl.step(bad, np.zeros(7), np.zeros(6), p)
    with pytest.raises(ValueError):
        chain.kinematics(bad)


@pytest.mark.parametrize(
    ("argument", "index", "value"),
    [("q", 3, np.nan), ("q", 5, np.inf), ("qd", 0, -np.inf), ("wrench", 2, np.nan), ("reference", 4, np.nan)],
)
def test_a_nan_input_reaches_the_core_check_and_is_its_control_fault(chain, argument, index, value):
    """One path for NaN: the bindings check shapes, the core's input check
    finds the value and names it (and the tick leaves no state behind)."""
    ctl = asmc.Asmc(chain, in_contact())
    q0 = np.array(in_contact()["posture.q0"])
    pose = chain.kinematics(q0).pose_vector
    args = {"q": q0, "qd": np.zeros(7), "wrench": np.array([0, 0, -10.0, 0, 0, 0]), "reference": pose}
    bad = args | {argument: args[argument].copy()}
    bad[argument][index] = value
    with pytest.raises(asmc.ControlFault, match=re.escape(f"`{argument}[{index}]` is NaN or infinite; stop the arm")):
        ctl.step(**bad)
    qdd, _ = ctl.step(**args)
    fresh, _ = asmc.Asmc(chain, in_contact()).step(**args)
    np.testing.assert_array_equal(qdd, fresh)


def test_hostile_inputs_never_panic(chain):
    ctl = asmc.Asmc(chain, in_contact())
    q0 = np.array(in_contact()["posture.q0"])
    p = chain.kinematics(q0).pose_vector
    hostile = [np.full(7, 1e300), np.full(7, -1e300), np.zeros(0), np.zeros((0, 7)), np.full(7, 5e-324)]
    for h in hostile:
        for args in [(h, np.zeros(7)), (q0, h)]:
            try:
                ctl.step(*args, np.array([0, 0, -10.0, 0, 0, 0]), p)
            except (ValueError, asmc.ControlFault):
                pass
    for w in [np.full(6, 1e300), np.array([0, 0, -1e-300, 0, 0, 0])]:
        try:
            ctl.step(q0, np.zeros(7), w, p)
        except (ValueError, asmc.ControlFault):
            pass
    with pytest.raises(asmc.ChainError, match="nope"):
        asmc.Chain.from_urdf(str(ref.URDF), BASE, "nope")
    with pytest.raises(asmc.ChainError):
        asmc.Chain.from_urdf_string("<robot", BASE, TIP)


def test_faults_are_control_faults(chain):
    ctl = asmc.Asmc(chain, in_contact())
    q0 = np.array(in_contact()["posture.q0"])
    p = chain.kinematics(q0).pose_vector
    with pytest.raises(asmc.ControlFault, match="Fz = -200 N is beyond the safety limit") as e:
        ctl.step(q0, np.zeros(7), np.array([0, 0, -200.0, 0, 0, 0]), p)
    assert isinstance(e.value, asmc.AsmcError)
    qdd, d = ctl.step(q0, np.zeros(7), np.array([0, 0, -10.0, 0, 0, 0]), p)
    assert qdd.shape == (7,) and qdd.dtype == np.float64 and np.all(np.isfinite(qdd))
    assert d.phase == "contact" and d.active == [True, True, True, False, False]
    assert d.contributions.shape == (3, 7)
    np.testing.assert_allclose(d.contributions.sum(axis=0), qdd, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match="give both or neither"):
        ctl.step(q0, np.zeros(7), np.zeros(6), p, reference_velocity=np.zeros(6))


def test_configs_are_dicts_validated_on_every_change():
    c = asmc.AsmcConfig.paper()
    d = c.to_dict()
    assert d["weights"] == [0.33, 16.0, 16.0, 0.069, 0.069]
    assert d["gain_modes"][0] == {"mode": "adaptive", "mu": 0.02, "window": 1, "leak": 0.0}
    again = asmc.AsmcConfig.from_dict(d)
    assert again.to_dict() == d
    c["tracking.kv"] = 4.0
    assert c["tracking.kv"] == 4.0
    with pytest.raises(ValueError, match=re.escape("tracking.kv")):
        c["tracking.kv"] = -1.0
    assert c["tracking.kv"] == 4.0  # unchanged by the rejected value
    with pytest.raises(ValueError, match=re.escape('unknown config key "tracking.kvv"')):
        c["tracking.kvv"] = 1.0
    with pytest.raises(ValueError, match='unknown config key "nope"'):
        asmc.AsmcConfig.from_dict({"nope": 1})
    with pytest.raises(ValueError, match=re.escape("targets.fz_ref")):
        asmc.AsmcConfig.from_dict({"targets": {"fz_ref": 3.0}})
    with pytest.raises(ValueError, match="weights: expected sequence of length 5, got 2"):
        asmc.AsmcConfig.from_dict({"weights": [1.0, 2.0]})
    with pytest.raises(KeyError):
        c["no.such"]


def test_every_config_key_comes_from_the_core_and_errors_name_it():
    """The dict is the core structs' serde form (a key is written once, in
    Rust); what serde would pass over is refused too, naming the key."""
    c = asmc.AsmcConfig.sawyer()
    cases = [
        ("tracking.normal_rows", "sideways", "tracking.normal_rows: unknown variant `sideways`"),
        ("approach.lost_ticks", True, "approach.lost_ticks: expected a number, not a bool"),
        ("rate_filter_hz", True, "rate_filter_hz: expected a number or None, not a bool"),
        ("gain_modes", [{"mode": "fixed", "mu": 1.0}] * 5, 'unknown config key "gain_modes[0].mu"'),
        ("gain_modes", [{"mode": "sometimes"}] * 5, "gain_modes[0].mode: unknown variant `sometimes`"),
        ("safety.frozen_ticks", -1, "safety.frozen_ticks: OverflowError: out of range"),
        ("tracking", 1.0, "tracking: is a table of keys"),
    ]
    for key, value, message in cases:
        with pytest.raises(ValueError, match=re.escape(message)):
            c[key] = value
    assert c.to_dict() == asmc.AsmcConfig.sawyer().to_dict()  # every refused change left it as it was
    c["gain_modes"] = [{"mode": "adaptive"}] + [{"mode": "fixed"}] * 4  # μ, the window and the leak: the paper's
    assert c["gain_modes"][:2] == [{"mode": "adaptive", "mu": 0.02, "window": 1, "leak": 0.0}, {"mode": "fixed"}]
    with pytest.raises(ValueError, match=re.escape("gain_modes.leak")):
        c["gain_modes"] = [{"mode": "adaptive", "leak": -1.0}] * 5
    c["rate_filter_hz"] = 10
    assert c["rate_filter_hz"] == 10.0
    # The joint count follows posture.q0; every other key carries over.
    c["posture.q0"] = [0.0] * 6
    assert c.dof == 6 and c["rate_filter_hz"] == 10.0
    assert sorted(asmc.AsmcConfig.from_dict(c.to_dict()).to_dict()) == sorted(c.to_dict())
    import pickle

    for config in (c, asmc.AdmittanceConfig.paper()):
        back = pickle.loads(pickle.dumps(config))
        assert type(back) is type(config) and back.to_dict() == config.to_dict() and back.dof == config.dof
    a = asmc.AdmittanceConfig.paper()
    assert a["md"] == [37.0, 37.0, 48.0, 1.0, 1.0, 1.0]
    with pytest.raises(ValueError, match="kd"):
        a["kd"] = [0.0, 0.0, 5.0, 0.0, 0.0, 0.0]


def numpy_pinv(a: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    u, s, vt = np.linalg.svd(a, full_matrices=False)
    keep = s > tol
    return (vt[keep].T / s[keep]) @ u[:, keep].T


@pytest.mark.parametrize("n", [6, 7])
def test_pseudo_inverse_and_jacobian_error(n):
    rng = np.random.default_rng(5 + n)
    for shape in [(5, n), (6, n), (n, n), (8, n), (n, 4), (1, n)]:
        a = rng.standard_normal(shape)
        p, rank = asmc.pseudo_inverse(a)
        assert rank == min(shape) and p.shape == shape[::-1]
        np.testing.assert_allclose(p, numpy_pinv(a), rtol=0, atol=1e-10)
    low = rng.standard_normal((6, 2)) @ rng.standard_normal((2, n))
    p, rank = asmc.pseudo_inverse(low)
    assert rank == 2
    np.testing.assert_allclose(p, numpy_pinv(low), rtol=0, atol=1e-10)
    for bad in [(3, 3), (9, n), (3, 5), (3, 8)]:
        with pytest.raises(ValueError, match=r"a: expected shape \(m, n\) or \(n, m\) with n = 6 or 7 joints"):
            asmc.pseudo_inverse(np.zeros(bad))
    jn = rng.standard_normal((6, n))
    s1 = np.array([-1, -1, -1, 1, 1, -1, -1])[:n]  # eq. (45)'s first row; 6 joints take its first 6 columns
    e = asmc.with_jacobian_error(jn, 0.04)
    assert e.shape == (6, n)
    np.testing.assert_allclose(e[0], jn[0] + 0.04 * s1 * np.abs(jn[0]), rtol=0, atol=1e-15)
    with pytest.raises(ValueError, match=r"jn: expected shape \(6, n\) with n = 6 or 7 joints, got 5"):
        asmc.with_jacobian_error(np.zeros((6, 5)), 0.04)


def test_import_works_without_mujoco():
    code = "import sys; sys.modules['mujoco'] = None; import asmc; print(asmc.Chain.__name__)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "Chain"


@pytest.mark.parametrize("n", [6, 7])
def test_solve_hierarchy_matches_a_literal_numpy_hierarchy(n):
    rng = np.random.default_rng(9 + n)
    for _ in range(50):
        a1 = rng.standard_normal((5, n))
        active = [True, True, True, bool(rng.integers(2)), bool(rng.integers(2))]
        a2 = rng.standard_normal((6, 2)) @ rng.standard_normal((2, n)) + rng.standard_normal((6, n)) * rng.integers(2)
        b1, b2, b3 = rng.standard_normal(5), rng.standard_normal(6), rng.standard_normal(n)
        qdd, ranks = asmc.solve_hierarchy([(a1, b1, active), (a2, b2), (np.eye(n), b3)])
        masked = a1 * np.array(active)[:, None]
        expect, proj = np.zeros(n), np.eye(n)
        for a, b in [(masked, b1 * np.array(active)), (a2, b2), (np.eye(n), b3)]:
            an = a @ proj
            p = numpy_pinv(an)
            expect = expect + p @ (b - a @ expect)
            proj = proj @ (np.eye(n) - p @ an)
        assert qdd.shape == (n,)
        np.testing.assert_allclose(qdd, expect, rtol=0, atol=1e-9 * max(1.0, np.linalg.norm(expect)))
        assert ranks[0] == sum(active)
    with pytest.raises(ValueError, match=re.escape(f"tasks[1].A: expected shape (m, n), n = {n} joints")):
        asmc.solve_hierarchy([(np.eye(n), np.zeros(n)), (np.zeros((3, 4)), np.zeros(3))])
    other = 13 - n  # the other joint count: every task must have the first one's
    with pytest.raises(ValueError, match=re.escape(f"tasks[1].A: expected shape (m, n), n = {n} joints")):
        asmc.solve_hierarchy([(np.eye(n), np.zeros(n)), (np.zeros((3, other)), np.zeros(3))])
    with pytest.raises(ValueError, match=re.escape("tasks[0].A: expected shape (m, n), n = 6 or 7 joints")):
        asmc.solve_hierarchy([(np.zeros((3, 4)), np.zeros(3))])
    with pytest.raises(ValueError, match=re.escape(f"tasks[0].b: expected a float64 array of shape ({n},)")):
        asmc.solve_hierarchy([(np.eye(n), np.zeros(5))])
