"""The lateral force bound asserted at the bound: every shipped ASMC
obstacle scenario at full length, as shipped (the Sawyer's loop, the
reaching floor), the controller's reading of |Fx|, |Fy| within Fmax + 0.5 N
and the true contact force within Fmax + 1 N (docs/lateral-force-bound.md,
"The band": the derivation, and what was measured). A known-worse loop (the
command built from a 10 ms-old state) breaks it, so the assertion can fail.

Scenarios that differ only in their duration (or their name, description
and paper section) are one run, the longest: the others are its first
seconds, their metrics taken from its prefix (a run is deterministic,
tests/test_sim_scenarios.py). The runs go to a pool of two processes."""

from __future__ import annotations

import json
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from typing import Any

import pytest

from asmc.sim import Scenario, run
from asmc.sim.metrics import metrics
from asmc.sim.scenario import names

#: The reading may pass Fmax by this much (N); measured 0.4.0: +0.25 N
#: (`obstacle-mid` and its 2400 s twin at 2394.7 s).
READING_BAND = 0.5
#: The true contact force may pass Fmax by this much (N); measured 0.4.0:
#: +0.45 N (`obstacle-mid-panda`, `obstacle-mid` at 2394.7 s).
TRUE_BAND = 1.0


def obstacle_scenarios() -> list[str]:
    """Every shipped ASMC scenario with an obstacle (the fault scenarios are
    tested for their own reaction, tests/test_sim_faults.py)."""
    return [
        n for n in names() if (s := Scenario.load(n)).obstacle and s.controller == "asmc" and not n.startswith("fault-")
    ]


def _key(s: Scenario) -> str:
    """What a run depends on, but for its length."""
    d = s.to_dict()
    for k in ("duration", "description", "paper"):
        d.pop(k, None)
    return json.dumps(d, sort_keys=True, default=str)


def groups() -> dict[str, list[str]]:
    """The longest scenario of each group of prefixes → every member."""
    by_key: dict[str, list[str]] = {}
    for n in obstacle_scenarios():
        by_key.setdefault(_key(Scenario.load(n)), []).append(n)
    return {max(ns, key=lambda n: Scenario.load(n).duration): ns for ns in by_key.values()}


def _members(longest: str, members: list[str]) -> dict[str, dict[str, Any]]:
    """Each member's metrics, from the longest member's run."""
    result = run(Scenario.load(longest))
    out = {}
    for n in members:
        ticks = round(Scenario.load(n).duration / 0.02)
        out[n] = metrics(result.traces.first(ticks), result.limits)
    return out


@pytest.fixture(scope="module")
def full_length() -> dict[str, dict[str, Any]]:
    g = groups()
    with ProcessPoolExecutor(max_workers=2, mp_context=get_context("spawn")) as pool:
        parts = pool.map(_members, list(g), list(g.values()))
        return {n: m for part in parts for n, m in part.items()}


def test_the_groups_cover_every_obstacle_scenario():
    assert sorted(n for ns in groups().values() for n in ns) == sorted(obstacle_scenarios())
    assert len(groups()) < len(obstacle_scenarios())  # at least asg = obstacle-mid


@pytest.mark.parametrize("name", obstacle_scenarios())
def test_every_obstacle_scenario_keeps_the_bound_at_full_length(full_length, name):
    m = full_length[name]
    fmax = min(m["fx_max"], m["fy_max"])
    assert m["faults"] == [] and m["duration"] == pytest.approx(Scenario.load(name).duration), m["faults"]
    assert m["active_phases"]["x"] + m["active_phases"]["y"] >= 1, "no inequality row switched on"
    assert m["max_abs_lateral"] > fmax - 2.0, "the obstacle never pushed: the test tests nothing"
    assert m["max_abs_lateral"] <= fmax + READING_BAND, m["max_abs_lateral"]
    assert m["true_max_abs_lateral"] <= fmax + TRUE_BAND, m["true_max_abs_lateral"]


def test_a_command_from_a_stale_state_breaks_the_bound():
    """The loop that builds the velocity command from the joint state read
    (10 ms old on the Sawyer) instead of integrating q̈c: known worse
    (docs/lateral-force-bound.md); the assertion above catches it."""
    m = run(Scenario.load("dynamic", {"loop.velocity_command": "from-state"})).metrics()
    assert m["max_abs_lateral"] > 20.0 + READING_BAND, m["max_abs_lateral"]
