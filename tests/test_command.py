"""asmc.VelocityCommand, the core's velocity command from Python: the pure
integrator of §4.6.1 within the URDF's velocity limits and the given
acceleration and jerk limits (against a NumPy version written from its
docs), the ramp to rest on a stop, 6- and 7-joint chains, and errors that
name the argument."""

from __future__ import annotations

import re

import numpy as np
import pytest

import asmc

from mujoco_reference import ROOT, URDF

TS = 0.02


@pytest.fixture(scope="module")
def chain() -> asmc.Chain:
    return asmc.Chain.from_urdf(str(URDF), "right_arm_base_link", "tool_tip")


def reference(qdds: np.ndarray, vmax: np.ndarray, amax: np.ndarray, jmax: float | None) -> np.ndarray:
    """The command by hand: a = clip(q̈c, ±amax), then clip(a, a_prev ± jmax Ts);
    q̇c = clip(q̇c + Ts a, ±vmax); a_prev the command's change over Ts."""
    v, a_prev, out = np.zeros(len(vmax)), np.zeros(len(vmax)), []
    for qdd in qdds:
        a = np.clip(qdd, -amax, amax)
        if jmax is not None:
            a = np.clip(a, a_prev - jmax * TS, a_prev + jmax * TS)
        nxt = np.clip(v + TS * a, -vmax, vmax)
        a_prev = np.where(nxt == v + TS * a, a, (nxt - v) / TS)
        v = nxt
        out.append(v)
    return np.array(out)


@pytest.mark.parametrize("jerk", [None, 300.0])
def test_the_command_is_the_limited_integrator(chain, jerk):
    rng = np.random.default_rng(5)
    amax = np.array([8.0, 8.0, 10.0, 10.0, 15.0, 15.0, 20.0])
    qdds = rng.normal(0.0, 30.0, (300, 7))
    c = asmc.VelocityCommand(chain, TS, amax, max_jerk=jerk)
    got = np.array([c.update(x) for x in qdds])
    np.testing.assert_allclose(got, reference(qdds, chain.velocity_limits, amax, jerk), rtol=0, atol=1e-12)
    assert np.all(np.abs(got) <= chain.velocity_limits)
    assert np.all(np.abs(np.diff(got, axis=0)) <= amax * TS * (1 + 1e-12))


def test_within_the_limits_it_is_the_pure_integrator_bit_for_bit(chain):
    c = asmc.VelocityCommand(chain, TS, 100.0)
    start = np.full(7, 0.05)
    c.hold(start)
    qdd = np.linspace(-3.0, 3.0, 7)
    np.testing.assert_array_equal(c.update(qdd), start + TS * qdd)
    np.testing.assert_array_equal(c.command, start + TS * qdd)


def test_a_stop_ramps_to_rest_within_the_limits(chain):
    c = asmc.VelocityCommand(chain, TS, 5.0)
    c.hold(np.array([0.5, -0.5, 0.2, 0.0, 1.0, -1.0, 0.1]))
    said = c.stopping_time
    assert said == pytest.approx(1.0 / 5.0)
    previous, ticks = c.command, 0
    while not c.at_rest:
        now = c.stop()
        ticks += 1
        assert np.all(np.abs(now - previous) <= 5.0 * TS * (1 + 1e-9))
        assert np.all(now * previous >= 0.0)  # no overshoot through zero
        previous = now
    assert ticks * TS == pytest.approx(said, abs=TS)
    np.testing.assert_array_equal(c.command, np.zeros(7))


def test_six_joint_chains_and_per_joint_limits():
    ur5e = asmc.Chain.from_urdf(str(ROOT / "urdf" / "ur5e.urdf"), "base", "tool_tip")
    c = asmc.VelocityCommand(ur5e, TS, np.arange(1.0, 7.0), max_velocity=0.01)
    assert c.dof == 6 and c.ts == TS
    np.testing.assert_allclose(c.update(np.full(6, 1e3)), np.full(6, 0.01))
    with pytest.raises(ValueError, match=re.escape("qdd: expected a float64 array of shape (6,)")):
        c.update(np.zeros(7))


def test_bad_limits_and_inputs_name_themselves(chain):
    with pytest.raises(ValueError, match=re.escape("command.acceleration")):
        asmc.VelocityCommand(chain, TS, 0.0)
    with pytest.raises(ValueError, match=re.escape("command.jerk")):
        asmc.VelocityCommand(chain, TS, 5.0, max_jerk=-1.0)
    with pytest.raises(ValueError, match="`ts`"):
        asmc.VelocityCommand(chain, float("nan"), 5.0)
    with pytest.raises(ValueError, match=re.escape("max_acceleration: expected a float64 array of shape (7,)")):
        asmc.VelocityCommand(chain, TS, np.ones(3))
    c = asmc.VelocityCommand(chain, TS, 5.0)
    c.update(np.ones(7))
    before = c.command
    bad = np.ones(7)
    bad[2] = np.nan
    with pytest.raises(asmc.ControlFault, match=re.escape("`qdd[2]` is NaN or infinite")):
        c.update(bad)
    np.testing.assert_array_equal(c.command, before)
