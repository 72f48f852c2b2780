"""Faults, each a shipped `fault-*` scenario run in full and recorded: the
documented reaction (held, re-approached, or stopped with a named fault at
the right time), a clear status, finite joint commands, and a complete log
that reads back the same ticks and the same fault. Also the sensor-fault
injection itself (asmc.sim.faults) and its errors."""

from __future__ import annotations

import numpy as np
import pytest

from asmc.sim import Scenario, run
from asmc.sim.faults import AXES, FaultError, Sensor, parse
from asmc.sim.logs import read
from asmc.sim.metrics import summary
from asmc.sim.scenario import ScenarioError, names

#: scenario → (status, the fault's text (naming the axis or joint where
#: there is one), when it stops: (from, to) s). The windows are about ±1 s
#: around the times measured (0.4.0) where the stop time depends on the
#: run, the injection tick itself where the check trips on the faulted tick.
EXPECTED = {
    "fault-freeze": ("stopped", "has not changed for 10 ticks", (10.19, 10.23)),  # measured 10.20
    "fault-spike": ("completed", None, None),
    "fault-nan": ("stopped", "`wrench[2]` is NaN or infinite", (10.0, 10.01)),
    "fault-flip-fz": ("stopped", "pulls the tool", (10.0, 10.01)),
    "fault-flip-fx": (
        "stopped",
        "along tool x (limit 1 J): a passive surface cannot; check the sign of Fx",
        (23.3, 25.3),  # measured 24.26 (the raw stream's flip, 0.4.0)
    ),
    # The raw τx's flip couples 0.02 m · Fy into Fα: the tool tips off and
    # the joint-limit check stops it (docs/safety.md: a gap of the
    # active-work check).
    "fault-flip-tx": ("stopped", "joint 3 at", (17.2, 19.2)),  # measured 18.16 (19.52 before the leak)
    "fault-obstacle-slam": ("stopped", "Fz = -", (10.0, 10.6)),  # measured 10.38, −267 N beyond 100 N
    "fault-joint-limit": ("stopped", "joint 6 at", (0.64, 2.64)),  # measured 1.64
    "fault-out-of-reach": ("stopped", "joint 6 at", (14.2, 16.2)),  # measured 15.18 (joint 5 at 15.50 before the leak)
    "fault-drift": ("completed", None, None),
    "fault-soft": ("completed", None, None),
    # The force jumps with the stiffness at the step, at the same
    # penetration: past the 100 N stop (−117.9 N read at 10.02 s). Held
    # before the leak of 0.4.0 (true |Fz| 84 N) by the chatter's phase: with
    # 0.01 N of sensor noise the law as printed stopped in 3 of 3 seeds too.
    "fault-stiff": ("stopped", "Fz = -", (10.0, 10.1)),
    "fault-contact-lost": ("completed", None, None),
}


def test_every_fault_scenario_is_tested_here():
    assert sorted(n for n in names() if n.startswith("fault-")) == sorted(EXPECTED)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Every fault scenario, recorded (module-wide: several tests look at each)."""
    out = tmp_path_factory.mktemp("faults")
    return {name: run(Scenario.load(name), record=out / f"{name}.mcap") for name in EXPECTED}


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_each_fault_ends_in_its_documented_reaction_with_a_complete_log(runs, name):
    status, text, when = EXPECTED[name]
    result = runs[name]
    m = result.metrics()
    assert m["status"] == status, m["faults"]
    tr = result.traces
    assert np.isfinite(tr.command).all(), "a non-finite joint command"
    if text is None:
        assert result.faults == [] and m["duration"] == pytest.approx(result.scenario.duration)
    else:
        assert len(result.faults) == 1 and text in result.faults[0], result.faults
        stopped = float(result.faults[0].split(" s:")[0].removeprefix("t = "))
        assert when[0] <= stopped <= when[1], result.faults[0]
        assert result.faults[0].endswith("stop the arm")
        if name == "fault-obstacle-slam":
            assert "is beyond the safety limit 100 N" in result.faults[0]
    # The log has every tick the run had, and says how it ended.
    logged, _, meta = read(result.mcap)
    assert len(logged.t) == len(tr.t) and meta["scenario"] == name
    np.testing.assert_array_equal(logged.wrench, tr.wrench)  # what the controller read, faults included
    assert [f.split(": ", 1)[1] for f in logged.faults] == [
        f"fault, arm stopped: {f.split(': ', 1)[1]}" for f in result.faults
    ]


def test_a_spike_within_the_limits_is_ridden_through(runs):
    tr = runs["fault-spike"].traces
    k = int(np.flatnonzero(np.isclose(tr.t, 10.0))[0])
    assert tr.wrench[k, 0] - tr.true_wrench[k, 0] == pytest.approx(40.0, abs=2.0)  # the spike, as read
    assert tr.active[k, 3], "the x inequality did not switch on for the spike"
    after = tr.t > 12.0
    assert np.abs(tr.wrench[after, 0]).max() < 10.0 and abs(tr.wrench[after, 2].mean() + 15.0) < 1.0


def test_a_drifting_bias_is_held_in_the_reading_and_moves_the_true_force(runs):
    """Not detectable from the wrench: the reading is held at −15 N while
    the true force follows the bias (+2 N of drift: −17 N)."""
    tr = runs["fault-drift"].traces
    late = tr.t > 26.0
    assert tr.wrench[late, 2].mean() == pytest.approx(-15.0, abs=1.0)
    assert (tr.true_wrench[late, 2] - tr.wrench[late, 2]).mean() == pytest.approx(-2.0, abs=0.3)


@pytest.mark.parametrize(("name", "lateral", "pressing"), [("fault-flip-fx", 6.5, 21.5), ("fault-flip-tx", 20.0, 20.0)])
def test_while_a_flipped_axis_goes_undetected_the_contact_forces_stay_bounded(runs, name, lateral, pressing):
    """From the flip (10 s) to the stop the controller pushes the wrong way
    on one axis; the true forces stay within what was measured (0.4.0,
    the flip on the raw stream): lateral 6.4 N for Fx, 19.3 N for τx — over
    Fmax (15 N): the gap docs/safety.md lists — the torques within
    0.4 N·m, the tool pressing at most 21.1 N (Fx) and 17.6 N (τx)."""
    tr = runs[name].traces
    w = tr.t >= 10.0
    assert w.sum() > 50, "stopped at once: nothing went undetected"
    assert np.abs(tr.true_wrench[w, :2]).max() <= lateral
    assert np.abs(tr.true_wrench[w, 3:5]).max() <= 0.4
    assert tr.true_wrench[w, 2].min() >= -pressing


def test_a_softer_plate_is_held_and_a_stiffer_one_stops_at_the_step(runs):
    soft = runs["fault-soft"].traces
    err = soft.wrench[soft.t > 12.0, 2] + 15.0
    assert abs(err.mean()) < 2.5 and np.sqrt(np.mean(err**2)) < 2.5, err.mean()
    # The true peak as measured (0.4.0): the soft plate's 21.1 N.
    assert 19.0 <= np.abs(soft.true_wrench[:, 2]).max() <= 23.0
    # The stiff plate: the tick after the step reads past the 100 N stop
    # (the force jumps tenfold at the same penetration) and the arm stops.
    stiff = runs["fault-stiff"]
    assert stiff.traces.t[-1] < 10.1 and abs(stiff.traces.wrench[:, 2]).max() < 100.0  # stopped before acting on it


def test_lost_contact_is_re_approached_and_found_again(runs):
    result = runs["fault-contact-lost"]
    tr, m = result.traces, result.metrics()
    assert m["reapproaches"] >= 1
    assert not tr.contact[(tr.t > 11.0) & (tr.t < 15.0)].any(), "pressed on while the plate was away"
    assert tr.contact[(tr.t > 19.0) & (tr.t < 20.0)].all(), "the approach did not find the lowered plate"
    # The true force's peak as measured (0.4.0, the leak): 25.6 N as the
    # approach meets the lowered plate at 20.1 s (before the leak: 23.4 N
    # when the plate came back at 29.9 s).
    k = int(np.abs(tr.true_wrench[:, 2]).argmax())
    assert 23.0 <= abs(tr.true_wrench[k, 2]) <= 28.0 and 19.0 <= tr.t[k] <= 21.0
    assert tr.contact[tr.t > 30.0].all(), "never back in contact"
    back = tr.t > 32.0
    assert abs(tr.wrench[back, 2].mean() + 15.0) < 1.0
    assert "re-approached" in summary(m, "x")


# ------------------------------------------------------------------ injection


def test_faults_change_the_reading_as_documented():
    faults = parse(
        [
            {"kind": "freeze", "t": 1.0, "duration": 0.5},
            {"kind": "spike", "t": 3.0, "axis": "fy", "value": 7.0},
            {"kind": "nan", "t": 4.0, "duration": 0.1, "axis": "tz"},
            {"kind": "flip", "t": 5.0, "axis": "fx"},
            {"kind": "drift", "t": 6.0, "duration": 2.0, "axis": "fz", "rate": 0.5},
        ],
        ts=0.02,
    )
    s = Sensor(faults)
    w = np.arange(1.0, 7.0)
    np.testing.assert_array_equal(s.read(0.98, w), w)
    held = s.read(1.0, w)
    np.testing.assert_array_equal(s.read(1.2, w + 5.0), held)  # frozen at its first value
    np.testing.assert_array_equal(s.read(1.5, w + 5.0), w + 5.0)  # over
    assert s.read(3.0, w)[1] == 9.0 and s.read(3.02, w)[1] == 2.0  # one tick
    assert np.isnan(s.read(4.0, w)[5]) and not np.isnan(s.read(4.1, w)).any()
    assert s.read(5.5, w)[0] == -1.0
    assert s.read(7.0, w)[2] == pytest.approx(3.0 + 0.5)
    assert s.read(9.0, w)[2] == pytest.approx(3.0 + 1.0)  # the drift is kept after it stops growing
    assert [f.describe() for f in faults][3] == "sensor fault: fx flips sign"
    assert AXES.index("tz") == 5


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ({"kind": "melt", "t": 1.0}, r"fault\[0\].kind: one of"),
        ({"kind": "flip", "t": 1.0}, r"fault\[0\].axis: one of"),
        ({"kind": "flip", "t": 1.0, "axis": "fw"}, r"fault\[0\].axis"),
        ({"kind": "spike", "t": 1.0, "axis": "fx"}, r"fault\[0\].value: required"),
        ({"kind": "freeze", "t": -1.0}, r"fault\[0\].t: must be ≥ 0"),
        ({"kind": "freeze", "t": 1.0, "axis": "fx"}, r"fault\[0\].axis: not a key of a freeze fault"),
        ({"kind": "drift", "t": 1.0, "axis": "fz", "rate": float("nan")}, r"fault\[0\].rate: expected a finite"),
    ],
)
def test_bad_fault_entries_name_the_key(entry, message):
    with pytest.raises(FaultError, match=message):
        parse([entry], ts=0.02)
    with pytest.raises(ScenarioError, match=message):
        Scenario.load("circle", {"fault": [entry]})
