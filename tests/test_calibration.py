"""Tool calibration from Python: `asmc.Calibration` against the statics
written here from the tool's free body (NumPy), and `asmc-sim calibrate`
on the simulated arms against MuJoCo's model (the issue's goals: mass 2 %,
centre of mass 2 mm, force bias 0.05 N)."""

from __future__ import annotations

import numpy as np
import pytest

import asmc
from asmc.sim import arms
from asmc.sim.calibrate import calibrate
from asmc.sim.cli import main

G = np.array([0.0, 0.0, -9.80665])


def euler(a: float, b: float, c: float) -> np.ndarray:
    """Rx(a) Ry(b) Rz(c)."""
    ca, sa, cb, sb, cc, sc = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(c), np.sin(c)
    rx = np.array([[1, 0, 0], [0, ca, -sa], [0, sa, ca]])
    ry = np.array([[cb, 0, sb], [0, 1, 0], [-sb, 0, cb]])
    rz = np.array([[cc, -sc, 0], [sc, cc, 0], [0, 0, 1]])
    return rx @ ry @ rz


def random_rotations(n: int, seed: int) -> list[np.ndarray]:
    """Rotations from the QR decomposition of Gaussian matrices."""
    rng, out = np.random.default_rng(seed), []
    for _ in range(n):
        q, r = np.linalg.qr(rng.normal(size=(3, 3)))
        q = q @ np.diag(np.sign(np.diag(r)))
        out.append(q if np.linalg.det(q) > 0 else -q)
    return out


def reading(base_from_sensor: np.ndarray, mass: float, com: np.ndarray, bias: np.ndarray) -> np.ndarray:
    """The tool's weight as its sensor reads it (sensor axes), plus the bias."""
    w = base_from_sensor.T @ (mass * G)
    return np.concatenate([w, np.cross(com, w)]) + bias


def test_the_calibration_finds_a_tool_from_numpy_statics():
    rng = np.random.default_rng(4)
    mass, com, bias = 0.8, np.array([0.01, -0.02, 0.05]), rng.normal(0.0, 1.0, 6)
    cal = asmc.Calibration()
    for r in random_rotations(10, 1):
        cal.add(reading(r, mass, com, bias), r)
    est = cal.solve()
    assert est["mass"] == pytest.approx(mass, abs=1e-9)
    np.testing.assert_allclose(est["com"], com, atol=1e-9)
    np.testing.assert_allclose(est["bias"], bias, atol=1e-9)
    assert est["poses"] == 10 and 0.01 < est["excitation"] <= 1.0
    assert est["weakest"] in ("mass", "mass·com.x", "mass·com.y", "mass·com.z") or est["weakest"].startswith("bias")


def test_poses_about_the_vertical_are_refused_and_close_ones_warn():
    cal = asmc.Calibration()
    for yaw in np.linspace(0.0, 3.0, 6):
        r = euler(np.pi, 0.0, yaw)
        cal.add(reading(r, 0.3, np.zeros(3), np.zeros(6)), r)
    with pytest.raises(ValueError, match="cannot separate"):
        cal.solve()
    cal = asmc.Calibration()
    for k in range(6):
        r = euler(np.pi + 0.007 * k, 0.0035 * k, 1.6 * k)
        cal.add(reading(r, 0.3, np.zeros(3), np.zeros(6)), r)
    with pytest.warns(UserWarning, match="barely excite"):
        cal.solve()
    with pytest.raises(ValueError, match="1 pose"):
        one = asmc.Calibration()
        one.add(np.zeros(6), np.eye(3))
        one.solve()
    with pytest.raises(asmc.ControlFault, match="raw"):
        asmc.Calibration().add(np.full(6, np.nan), np.eye(3))
    with pytest.raises(ValueError, match="base_from_sensor: not a rotation"):
        asmc.Calibration().add(np.zeros(6), 2.0 * np.eye(3))


@pytest.mark.parametrize("robot", arms.names())
def test_the_simulated_arm_calibrates_within_the_goals(robot):
    exact = calibrate(robot)  # the shipped sensor noise: none
    err = exact.errors()
    assert err["mass"] < 1e-6 and err["com"] < 1e-6 and err["bias_force"] < 1e-6, err
    noisy = calibrate(robot, noise=0.01, seed=3)
    assert noisy.within_goals(), noisy.table()
    # The residual sees the noise (0.01 per step, averaged over 250 steps).
    assert 1e-4 < noisy.estimate["residual_force"] < 2e-3


def test_asmc_sim_calibrate_prints_the_table(capsys):
    assert main(["calibrate", "--robot", "ur5e"]) == 0
    out = capsys.readouterr().out
    assert "mass, kg" in out and "within the goals" in out
    assert main(["calibrate", "--robot", "nope"]) == 2
