"""Level 1 in the authors' units (issue 32, docs/authors-units.md): the
`authors` preset, the printed weights with A₁'s rows scaled as the authors'
robot code scales them, holds the force where the printed weights in
eq. (34)'s units (`paper`) do not; on an obstacle the printed law (22) lets
the lateral force through to the 50 N stop, and the reaching floor, scaled
with the rows, keeps the bound. Shortened runs of the shipped scenarios;
the full-length numbers are the sweep `authors-units`."""

from __future__ import annotations

import pytest

import asmc
from asmc.sim import Scenario, run


def test_the_preset_is_the_printed_weights_in_the_authors_units():
    c, p = asmc.AsmcConfig.authors().to_dict(), asmc.AsmcConfig.paper().to_dict()
    assert c["weights"] == p["weights"] == [0.33, 16.0, 16.0, 0.069, 0.069]
    assert c["level1_scale"] == [2.0, 15.0, 15.0, 4.0, 4.0]
    assert {k: v for k, v in c.items() if k != "level1_scale"} == {k: v for k, v in p.items() if k != "level1_scale"}
    assert asmc.AsmcConfig.PRESETS[0] == "sawyer" and "authors" in asmc.AsmcConfig.PRESETS
    assert asmc.AsmcConfig.preset("authors").to_dict() == c
    with pytest.raises(ValueError, match="preset: the ASMC has sawyer, paper, authors"):
        asmc.AsmcConfig.preset("author")
    cfg = asmc.AsmcConfig.sawyer()
    with pytest.raises(ValueError, match="level1_scale"):
        cfg["level1_scale"] = [1.0, 1.0, 0.0, 1.0, 1.0]


def _run(name: str, seconds: float, **overrides):
    return run(Scenario.load(name, {"duration": seconds, **overrides}))


def test_the_printed_weights_hold_the_circle_in_the_authors_units_and_not_in_eq_34s():
    authors = _run("circle", 12.0, **{"config.preset": "authors"})
    paper = _run("circle", 12.0, **{"config.preset": "paper"})
    m = authors.metrics()
    assert authors.faults == []
    assert m["fz_error_rms"] < 2.6, m["fz_error_rms"]  # 2.10 N over the full 30 s; sawyer 1.87 N
    assert m["tracking_rms"] < 0.001, m["tracking_rms"]  # 0.40 mm
    # In eq. (34)'s units the same weights rock the arm into a joint limit (2.9 s).
    assert len(paper.faults) == 1 and "at its limit" in paper.faults[0], paper.faults
    assert paper.traces.t[-1] < 5.0, paper.traces.t[-1]


def test_on_an_obstacle_the_printed_law_reaches_the_stop_and_the_scaled_floor_keeps_the_bound():
    printed = _run("obstacle-mid", 12.0, **{"config.preset": "authors"})
    floored = _run("obstacle-mid", 12.0, **{"config.preset": "authors", "config.reaching_floor": 1.5})
    assert len(printed.faults) == 1 and "beyond the safety limit 50 N" in printed.faults[0], printed.faults
    assert floored.faults == []
    m = floored.metrics()
    assert m["max_abs_lateral"] > 15.0, "the obstacle never pressed: the test tests nothing"
    assert m["max_abs_lateral"] <= 20.5, m["max_abs_lateral"]  # 18.8 N over the full 250 s
