"""The results page (asmc.sim.reproduce, asmc.sim.results_page), the claims
(asmc.sim.claims) and what they measure (asmc.sim.measures)."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from asmc.sim import Scenario, claims, measures
from asmc.sim.metrics import ROWS, Limits, Traces, metrics, path_oscillation
from asmc.sim.reproduce import paper_law_scenarios, paper_scenarios, reproduce
from asmc.sim.sweep import Sweep


def traces(n: int = 500, dt: float = 0.02) -> Traces:
    t = dt * np.arange(n)
    z6, z5 = np.zeros((n, 6)), np.zeros((n, len(ROWS)))
    return Traces(t, z6.copy(), z6.copy(), z6.copy(), z5.copy(), z5.copy(), z5.copy(), z5.astype(bool))


def test_tilt_steps_are_the_keyframes_that_change_roll_or_pitch():
    s = Scenario.load("tilt-asmc")
    assert measures.tilt_steps(s.plate) == [(35.0, 40.0), (55.0, 65.0), (70.0, 75.0)]
    assert measures.tilt_steps([]) == []


def test_settling_time_is_when_the_moving_mean_stays_in_the_band():
    tr = traces(1000)
    decay = 1.0 * np.exp(-(tr.t - 4.0) / 0.5) * (tr.t >= 4.0)  # a 1 N·m jolt at 4 s, τ = 0.5 s
    tr.wrench[:, 4] = decay
    (settle,) = measures.settling_times(tr, [(4.0, 20.0)])
    # The 0.5 s mean is within 0.1 N·m from about τ ln(1/0.1·…) ≈ 1.4 s after the step.
    assert 1.0 < settle < 2.0, settle
    tr.wrench[:, 3] = 0.5 * (tr.t > 4.0)  # a torque that never settles
    assert measures.settling_times(tr, [(4.0, 20.0)]) == [math.inf]


def test_path_width_is_the_spread_of_the_radius_while_a_row_is_active():
    tr = traces(400)
    angle = 2 * np.pi * tr.t / 8.0
    tr.reference[:, :2] = 0.08 * np.stack([np.cos(angle), np.sin(angle)], axis=1)
    radius = 0.08 + 0.004 * np.sin(7 * angle)  # ±4 mm around the circle
    tr.pose[:, :2] = radius[:, None] * np.stack([np.cos(angle), np.sin(angle)], axis=1)
    assert measures.path_width(tr) == 0.0  # no row active
    tr.active[:, 4] = True
    assert measures.path_width(tr) == pytest.approx(0.008, rel=0.05)


def test_equality_peaks_are_the_largest_in_contact_after_the_settle():
    tr = traces(500)
    tr.contact = np.ones(500, dtype=bool)
    tr.wrench[:, 2] = -15.0 + 3.0 * np.sin(tr.t)  # σeq,z within ±3 N
    tr.wrench[100, 2] = -40.0  # a spike at 2 s: counted
    tr.wrench[10, 2] = 0.0  # the approach, before the settle: not counted
    tr.wrench[:, 3], tr.wrench[:, 4] = 0.2 * np.cos(tr.t), -0.3
    tr.contact[200] = False
    tr.wrench[200, 4] = 5.0  # out of contact: not counted
    z, a, b = measures.equality_peaks(tr, -15.0, settle=1.0)
    assert z == pytest.approx(25.0) and a == pytest.approx(0.2, abs=1e-3) and b == pytest.approx(0.3)
    tr.contact[:] = False
    assert all(math.isnan(x) for x in measures.equality_peaks(tr, -15.0, settle=1.0))


def test_a_run_is_stable_without_a_stop_and_with_at_most_twice_the_force_error():
    ref = {"fz_error_rms": 1.0, "tracking_rms": 0.001}
    assert measures.stable({"faults": [], "fz_error_rms": 1.9, "tracking_rms": 0.02}, ref)  # a distorted path is stable
    assert not measures.stable({"faults": [], "fz_error_rms": 2.1, "tracking_rms": 0.001}, ref)
    assert not measures.stable({"faults": ["t = 3 s: stop"], "fz_error_rms": 1.0, "tracking_rms": 0.001}, ref)
    # Judged on the path as well (Fig. 13): an oscillating path is unstable, a missing measure is not.
    calm = {"faults": [], "fz_error_rms": 1.0, "tracking_rms": 0.02}
    assert measures.stable(calm | {"path_oscillation": 0.9 * measures.PATH_BAND}, ref)
    assert not measures.stable(calm | {"path_oscillation": 1.1 * measures.PATH_BAND}, ref)
    assert measures.stable(calm | {"path_oscillation": None}, ref)
    assert measures.stable(calm | {"path_oscillation": float("nan")}, ref)


def test_the_path_oscillation_ignores_a_smooth_distortion_and_measures_an_oscillation():
    """§7.4 on the path: a distortion that varies around the 10 s circle
    (a wrong Jacobian's, 11 mm as at 15 %) measures about 0; a 4 Hz wobble
    of 1 mm amplitude on top of it measures its RMS, 0.71 mm (the smoother's
    gain is within 10 % at 4–20 Hz, metrics.PATH_WINDOW)."""
    t = np.arange(0.0, 30.0, 0.02)
    w = 2 * np.pi * t / 10.0
    distortion = np.stack([0.011 * np.sin(w) + 0.005 * np.cos(2 * w), 0.011 * np.cos(w + 0.3)], axis=1)
    assert path_oscillation(t, distortion) < 0.01e-3
    wobble = distortion + np.stack([0.001 * np.sin(2 * np.pi * 4.0 * t), np.zeros_like(t)], axis=1)
    assert path_oscillation(t, wobble) == pytest.approx(0.001 / np.sqrt(2), rel=0.1)
    # A run shorter than the window has no measure; the metric carries it.
    assert path_oscillation(t[:40], distortion[:40]) is None
    tr = traces(1500)
    tr.pose[:, :2] = tr.reference[:, :2] - wobble
    m = metrics(tr, Limits())
    assert m["path_oscillation"] == pytest.approx(0.001 / np.sqrt(2), rel=0.1)


def test_a_gain_mean_between_times():
    tr = traces(100)
    tr.gains[:, 0] = tr.t
    assert measures.mean_gain_between(tr, "z", [(0.0, 1.0)]) == pytest.approx(0.49)
    assert math.isnan(measures.mean_gain_between(tr, "z", [(10.0, 20.0)]))


def test_every_scenario_and_study_the_page_uses_exists():
    shipped, paper_law = paper_scenarios(), paper_law_scenarios()
    assert set(paper_law) <= set(shipped) and "dynamic" in paper_law and "compare-cac" not in paper_law
    for c in claims.CLAIMS:
        assert set(c.runs) <= set(shipped), (c.section, set(c.runs) - set(shipped))
        assert c.figures, c.section
    for name in claims.studies():
        assert Sweep.load(name).runs()


def test_a_scenario_with_a_paper_key_is_run_by_the_reproduction(tmp_path, monkeypatch):
    """The `paper` key is all it takes: a new paper scenario beside the
    shipped ones is picked up, and one with obstacles gets the paper's law too."""
    from asmc.sim import scenario

    shipped = scenario.SCENARIOS
    new = tmp_path / "scenarios"
    new.mkdir()
    for f in shipped.glob("*.toml"):
        (new / f.name).write_text(f.read_text())
    (new / "my-claim.toml").write_text('extends = "obstacle-mid"\npaper = "6.9"\n')
    monkeypatch.setattr(scenario, "SCENARIOS", new)
    assert "my-claim" in paper_scenarios() and "my-claim" in paper_law_scenarios()


def test_the_results_page_comes_from_one_call(tmp_path):
    """The whole chain, shortened: every paper run (2 s each), every figure
    drawn from the logs, the page with each claim and its figures."""
    res = reproduce(tmp_path / "out", tmp_path / "docs", studies=False, overrides={"duration": 2.0}, progress=False)
    assert res.raised == [] and set(res.times) == {"paper", "figures and page"}
    assert len(res.logs) == len(paper_scenarios()) + len(paper_law_scenarios())
    assert all(p.is_file() for p in res.logs.values())
    page = (tmp_path / "docs" / "results.md").read_text()
    sections = re.findall(r"^\| (\d\.\d) \|", page, flags=re.M)
    assert sections == ["6.2", "6.3", "6.4", "6.5", "7.2", "7.3", "7.4", "7.5"]
    assert "quick check" in page
    for name in (f.name for f in claims.figures()):
        assert (tmp_path / "docs" / "figures" / "results" / f"{name}.png").stat().st_size > 5_000
        assert f"(figures/results/{name}.png)" in page
    written = {p: p.stat().st_mtime_ns for p in res.logs.values()}
    again = reproduce(tmp_path / "out", tmp_path / "docs", studies=False, overrides={"duration": 2.0}, progress=False)
    assert {p: p.stat().st_mtime_ns for p in again.logs.values()} == written  # resumed: nothing ran again
    assert again.times["paper"] == res.times["paper"]  # the time of the call that ran them
