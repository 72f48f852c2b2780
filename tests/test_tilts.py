"""§7.3 as the paper ran it (docs/tilts.md): the tool's tilt against the
plate (`asmc.sim.measures.tool_tilt`, `Traces.tilt`) — its geometry, the
same from a run log as in memory, and the settling rule. The claim's
verdict on the shipped `steep-tilt-*` runs is asserted at full length in
tests/test_full_length.py."""

from __future__ import annotations

import numpy as np
import pytest

from asmc.sim import Scenario, logs, measures, run
from asmc.sim.metrics import Traces


def _rx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(b: float) -> np.ndarray:
    c, s = np.cos(b), np.sin(b)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _down(roll: float = 0.0, pitch: float = 0.0) -> np.ndarray:
    """A pose with the tool's z axis pointing down (α = π), turned by
    `roll` and `pitch` from there, some yaw."""
    return np.array([0.1, 0.2, 0.3, np.pi + roll, pitch, 0.3])


def test_the_tilt_is_the_angle_between_the_tool_axis_and_the_plates_inward_normal():
    up = np.array([0.0, 0.0, 1.0])
    down = _down()
    assert measures.tool_tilt(down, up) == pytest.approx(0.0, abs=1e-12)
    # The tool rolled 0.1 rad off vertical, pitched 0.2: tilts of 0.1 and 0.2 on a flat plate.
    assert measures.tool_tilt(_down(roll=0.1), up) == pytest.approx(0.1, abs=1e-12)
    assert measures.tool_tilt(_down(pitch=0.2), up) == pytest.approx(0.2, abs=1e-12)
    # A plate rolled by 0.25 rad with the tool rolled the same way: no tilt;
    # against a flat tool, 0.25 rad. The normal from a rotation matrix, as
    # MuJoCo's xmat gives it.
    rolled = _rx(0.25)[:, 2]
    assert measures.tool_tilt(_down(roll=0.25), rolled) == pytest.approx(0.0, abs=1e-12)
    assert measures.tool_tilt(down, rolled) == pytest.approx(0.25, abs=1e-12)
    # Many poses at once, one normal each; against a pitched plate as well.
    pitched = _ry(-0.15)[:, 2]
    poses = np.array([down, _down(pitch=0.15)])
    # 0Rn = Rx(π) Ry(β): pitching the tool by +β turns its z axis as Ry(−β) turns the plate's.
    np.testing.assert_allclose(measures.tool_tilt(poses, np.array([pitched, pitched])), [0.15, 0.0], atol=1e-12)


def test_a_tilt_settles_once_its_moving_mean_stays_within_a_degree():
    t = np.arange(0.0, 20.0, 0.02)
    # 10° until 5 s, then an exponential decay with a 1 s time constant:
    # the 0.5 s mean is within 1° from about 5 + ln(10) + 0.25 s.
    tilt = np.radians(np.where(t < 5.0, 10.0, 10.0 * np.exp(-(t - 5.0))))
    tr = Traces.empty()
    tr.t, tr.tilt = t, tilt
    (settle,) = measures.tilt_settling_times(tr, [(5.0, 20.0)])
    assert settle == pytest.approx(np.log(10.0) + 0.25, abs=0.05)
    # Not settled before the next keyframe: inf; a tilt that never leaves the band: 0.
    assert measures.tilt_settling_times(tr, [(5.0, 6.0)]) == [np.inf]
    tr.tilt = np.radians(np.full_like(t, 0.5))
    assert measures.tilt_settling_times(tr, [(5.0, 20.0)]) == [0.0]
    tr.tilt = None
    with pytest.raises(ValueError, match="tilt"):
        measures.tilt_settling_times(tr, [(5.0, 20.0)])


def test_the_tilt_read_back_from_a_log_is_the_one_measured_in_memory(tmp_path):
    """The log has no tilt of its own: it is rebuilt from `/pose` and the
    plate's pose on `/scene` (every few ticks, interpolated between)."""
    s = Scenario.load("steep-fast-tilt-asmc", {"duration": 13.0})
    result = run(s, record=tmp_path / "run.mcap")
    read, _, _ = logs.read(tmp_path / "run.mcap")
    memory, log = np.degrees(result.traces.tilt), np.degrees(read.tilt)
    assert memory.shape == log.shape
    assert np.abs(memory - log).max() < 0.05, np.abs(memory - log).max()  # 0.024° measured
    # The plate's 15° roll at 10–11 s shows: the tool lags it by degrees, then follows.
    t = result.traces.t
    assert memory[t < 10.0].max() < 1.0
    assert memory[(t >= 10.0) & (t < 11.5)].max() > 3.0
