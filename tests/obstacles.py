"""The shipped scenarios the lateral-bound tests run (tests/test_full_length.py,
tests/test_sim_loop.py): one list, read from the shipped files."""

from __future__ import annotations

from asmc.sim import Scenario
from asmc.sim.scenario import names


def obstacle_scenarios() -> list[str]:
    """Every shipped ASMC scenario with an obstacle (the fault scenarios are
    tested for their own reaction, tests/test_sim_faults.py)."""
    return [
        n for n in names() if (s := Scenario.load(n)).obstacle and s.controller == "asmc" and not n.startswith("fault-")
    ]
