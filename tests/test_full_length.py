"""The shipped paper and obstacle scenarios at full length, in one pool of
two processes, for two kinds of evidence:

- **The lateral force bound at the bound**: every shipped ASMC obstacle
  scenario as shipped (the Sawyer's loop, the reaching floor): the
  controller's reading of |Fx|, |Fy| within Fmax + 0.5 N and the true
  contact force within Fmax + 1 N (docs/lateral-force-bound.md, "The band":
  the derivation, and what was measured). A known-worse loop (the command
  built from a 10 ms-old state) breaks it, so the assertion can fail.
- **Each verdict of the results page** (docs/results.md), from the same
  claim definitions that write the page (`asmc.sim.claims`), in the
  direction the page states, the "not reproduced" ones as not reproduced.
  §6.3's ensemble of 2400 s runs is tested in tests/test_sim_scenarios.py.

Scenarios that differ only in their duration (or their name, description
and paper section) are one run, the longest: the others are its first
seconds, their metrics taken from its prefix (a run is deterministic,
tests/test_sim_scenarios.py)."""

from __future__ import annotations

import json
import re
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from asmc.sim import Scenario, claims, measures, run
from asmc.sim.figures import Run
from asmc.sim.metrics import metrics
from asmc.sim.reproduce import paper_law_scenarios
from asmc.sim.results import Results

import doc_numbers
from obstacles import obstacle_scenarios

#: The slow tier: `scripts/test --all` (the README's test command, CI) runs it.
pytestmark = pytest.mark.full_length

#: The reading may pass Fmax by this much (N); measured 0.4.0: +0.25 N
#: (`obstacle-mid` for 2400 s, at 2394.7 s).
READING_BAND = 0.5
#: The true contact force may pass Fmax by this much (N); measured 0.4.0:
#: +0.45 N (`obstacle-mid-panda`; `obstacle-mid` at 2394.7 s).
TRUE_BAND = 1.0
#: The claims judged here, by section (§6.3: tests/test_sim_scenarios.py).
SECTIONS = ("6.2", "6.4", "6.5", "7.2", "7.3", "7.4", "7.5")
#: docs/arms.md's names of the arms → their §6.2 A obstacle scenario.
ARMS = {"Sawyer": "obstacle-mid"} | {a: f"obstacle-mid-{a.lower()}" for a in ("Panda", "UR5e", "Gen3")}
#: The laws the runs here use: the reproduction's (shipped, paper), the
#: shipped law without its cap on W̄z (`max_weights`), and the paper's law
#: from the strong initial gain W̄ = 1.15 (the other reading of `u⁺x`).
LAWS = claims.LAWS | {
    # Law (21) as printed (no leak), with the preset's cap and without it.
    "uncapped-paper": {"config.gain_modes[0,1,2].leak": 0.0, "config.max_weights": [None] * 5},
    # The shipped law with a noisy sensor (issue 31's goal).
    "noisy": {"sensor.noise": 0.05},
    "strong": {"config.reaching_floor": "none", "config.weights": [0.33, 0.3, 0.3, 1.15, 1.15]},
}
#: The runs docs/lateral-force-bound.md's figures on the cap and on W̄ = 1.15 come from.
STRONG = ("obstacle-mid", "obstacle-three-quarters", "dynamic", "compare-asmc")
#: Runs whose traces the judges read; longer ones keep their metrics only.
TRACES_UP_TO = 300.0


def _key(s: Scenario) -> str:
    """What a run depends on, but for its length."""
    d = s.to_dict()
    for k in ("duration", "description", "paper"):
        d.pop(k, None)
    return json.dumps(d, sort_keys=True, default=str)


def jobs() -> dict[tuple[str, str], list[str]]:
    """(scenario, law) → the scenarios whose metrics come from its run:
    every obstacle scenario as shipped, grouped by prefix, and every run the
    judged claims read, with each law the reproduction runs it with."""
    wanted = {(n, "shipped") for n in obstacle_scenarios()}
    wanted |= {(n, "paper") for n in ARMS.values()}  # docs/arms.md's paper-law figures
    wanted |= {("initial-gain-0.069", law) for law in ("uncapped-paper", "noisy")}
    wanted |= {(n, "strong") for n in STRONG}
    for c in claims.CLAIMS:
        if c.section in SECTIONS:
            wanted |= {(n, "shipped") for n in c.runs}
            wanted |= {(n, "paper") for n in c.runs if n in paper_law_scenarios()}
    groups: dict[tuple[str, str], list[str]] = {}
    for n, law in sorted(wanted):
        groups.setdefault((_key(Scenario.load(n, LAWS[law])), law), []).append(n)
    return {(max(ns, key=lambda n: Scenario.load(n).duration), law): ns for (_, law), ns in groups.items()}


def _run(name: str, law: str, members: list[str]) -> dict[str, tuple[dict[str, Any], Run | None]]:
    """Each member's metrics, and its traces where the judges need them."""
    s = Scenario.load(name, LAWS[law])
    result = run(s)
    meta = {"scenario": name, "controller": s.controller, "scenario_json": json.dumps(s.to_dict())}
    out = {}
    for n in members:
        d = Scenario.load(n).duration
        tr = result.traces.first(round(d / s.resolve().ts))
        keep = Run(tr, result.limits, n, meta | {"scenario": n}) if d <= TRACES_UP_TO else None
        out[n] = (metrics(tr, result.limits), keep)
    return out


@pytest.fixture(scope="module")
def runs() -> dict[tuple[str, str], tuple[dict[str, Any], Run | None]]:
    j = jobs()
    with ProcessPoolExecutor(max_workers=2, mp_context=get_context("spawn")) as pool:
        hour = pool.submit(_noisy_hour)  # the longest run first, beside the others
        parts = pool.map(_run, [n for n, _ in j], [law for _, law in j], list(j.values()))
        out = {(n, law): v for (_, law), part in zip(j, parts, strict=True) for n, v in part.items()}
        return out | {NOISY_HOUR: (hour.result(), None)}


#: The key of the noisy hour's metrics in `runs`.
NOISY_HOUR = ("dynamic for an hour", "noisy")


def _noisy_hour() -> dict[str, Any]:
    """An hour of `dynamic`'s script (scripts/soak.py's soak) with 0.05 N of
    sensor noise, as shipped: its metrics."""
    from asmc.sim.scenario import repeated

    result = run(repeated("dynamic", 250.0, 3600.0, {"sensor.noise": 0.05}))
    return metrics(result.traces, result.limits)


@pytest.fixture(scope="module")
def results(runs, tmp_path_factory) -> Results:
    """The runs as the claims read them (the reproduction reads the same
    from the runs' logs)."""
    res = Results(tmp_path_factory.mktemp("results"))
    for (n, law), (m, r) in runs.items():
        res.metrics[(n, law)] = m
        if r is not None:
            res.logs[(n, law)] = Path(f"{n}.{law}")
            res._loaded[res.logs[(n, law)]] = r
    return res


# ------------------------------------------------------------------ the bound


def test_the_runs_cover_every_obstacle_scenario():
    covered = {n for (_, law), ns in jobs().items() if law == "shipped" for n in ns}
    assert set(obstacle_scenarios()) <= covered
    assert len(jobs()) < sum(len(ns) for ns in jobs().values())  # asg is obstacle-mid's run


@pytest.mark.parametrize("name", obstacle_scenarios())
def test_every_obstacle_scenario_keeps_the_bound_at_full_length(runs, name):
    m = runs[(name, "shipped")][0]
    fmax = min(m["fx_max"], m["fy_max"])
    assert m["faults"] == [] and m["duration"] == pytest.approx(Scenario.load(name).duration), m["faults"]
    assert m["active_phases"]["x"] + m["active_phases"]["y"] >= 1, "no inequality row switched on"
    # The obstacle pushed the tool to the bound (the least of them:
    # obstacle-three-quarters, 18.6 N with MuJoCo 3.14–4.0, 17.9 N with 4.1–4.2).
    assert m["max_abs_lateral"] > fmax - 2.5, "the obstacle never pushed: the test tests nothing"
    assert m["max_abs_lateral"] <= fmax + READING_BAND, m["max_abs_lateral"]
    assert m["true_max_abs_lateral"] <= fmax + TRUE_BAND, m["true_max_abs_lateral"]


def test_a_command_from_a_stale_state_breaks_the_bound():
    """The loop that builds the velocity command from the joint state read
    (10 ms old on the Sawyer) instead of integrating q̈c: known worse
    (docs/lateral-force-bound.md); the assertion above catches it."""
    m = run(Scenario.load("dynamic", {"loop.velocity_command": "from-state"})).metrics()
    assert m["max_abs_lateral"] > 20.0 + READING_BAND, m["max_abs_lateral"]


# ------------------------------------------------------------------ the verdicts

#: Each section's verdict as docs/results.md states it (its start).
VERDICTS = {
    "6.2": "holds with the paper's law",
    "6.4": "holds",
    "6.5": "as shipped: holds; paper's law: does not hold",
    "7.2": "holds",
    "7.3": "holds as the paper ran it (15° in 3 s: the CAC lags the plate, the ASMC follows it); not at 15° in 1 s",
    "7.5": "holds",
}


@pytest.mark.parametrize("section", sorted(VERDICTS))
def test_each_verdict_of_the_results_page(results, section):
    (c,) = [c for c in claims.CLAIMS if c.section == section]
    ours, verdict = c.judge(results)
    assert verdict.startswith(VERDICTS[section]), (verdict, ours)


def test_the_verdicts_directions_in_numbers(results):
    """The same verdicts from the numbers themselves, so a change of a
    judge's wording cannot hide a change of direction."""
    m = results.m
    # §6.2: A's settled gain above B's with the paper's law.
    a, b = m("obstacle-mid", "paper"), m("obstacle-three-quarters", "paper")
    assert a["settled_weights"]["y"] > b["settled_weights"]["x"]
    # §6.4: ASG below FSG in |β| RMS and in path width (paper's law).
    fsg, asg = results.run("fsg", "paper").traces, results.run("asg", "paper").traces
    assert measures.pitch_rms(asg) < measures.pitch_rms(fsg)
    assert measures.path_width(asg) < measures.path_width(fsg)
    # §6.5: max σin ≤ 0 as shipped, well beyond the band with the paper's law;
    # u⁺z not higher lifted than on the table (the paper's rise not
    # reproduced: −15 % with the leak, +1 % without it).
    assert max(m("dynamic")["max_sigma_inequality"].values()) <= 0.0
    assert max(m("dynamic", "paper")["max_sigma_inequality"].values()) > claims.BAND
    dyn = results.run("dynamic").traces
    lifted = measures.mean_gain_between(dyn, "z", claims.LIFTED)
    table = measures.mean_gain_between(dyn, "z", claims.ON_TABLE)
    assert lifted / table - 1.0 <= 0.1
    # §7.2: the CAC's tracking more than twice the ASMC's error.
    assert m("compare-cac")["tracking_rms"] > 2 * m("compare-asmc")["tracking_rms"]
    # §7.3 as the paper ran it (docs/tilts.md): 15° in 3 s, the CAC lags the
    # plate (peak 5.9°, settling 1.0–1.6 s) where the ASMC keeps the tool
    # within 1.1° of it; at 15° in 1 s the ASMC loses the plate (28°), the
    # CAC settles (3.0–3.5 s). On the 3° tilts' torques the CAC is faster.
    tilt = {
        n: results.run(n).traces.tilt
        for n in ("steep-tilt-cac", "steep-tilt-asmc", "steep-fast-tilt-cac", "steep-fast-tilt-asmc")
    }
    peak = {n: np.degrees(t.max()) for n, t in tilt.items()}
    assert peak["steep-tilt-cac"] > 3 * peak["steep-tilt-asmc"] and peak["steep-tilt-asmc"] < 2.0, peak
    assert peak["steep-fast-tilt-asmc"] > 15.0 > peak["steep-fast-tilt-cac"], peak
    # §7.5: the largest |σeq,z|, |Fα|, |Fβ| of the runs of the paper's Figs.
    # 5, 10b and 11b within 1.5× of its 10 N, 0.4, 0.4 N·m (measured, MuJoCo
    # 4.2: 10.4–11.0 N, 0.32–0.36 N·m; docs/friction-cone.md maps them over
    # the contact's time constant: 14.7–21.2 N on the stiffest).
    for n in ("dynamic", "compare-asmc", "tilt-asmc"):
        r = results.run(n)
        z, a, b = measures.equality_peaks(r.traces, r.limits.fz_ref, r.limits.settle)
        assert 10.0 / 1.5 <= z <= 15.0 and 0.4 / 1.5 <= min(a, b) and max(a, b) <= 0.6, (n, z, a, b)


def test_the_jacobian_error_claim_is_not_reproduced(results):
    """§7.4, "not reproduced": the CAC at 5 % Jacobian error is stable
    (no stop, force error within 2× its own at 0 %, the path not
    oscillating: as Fig. 13 judged it), and so is the ASMC at 15 %. A
    change that makes the CAC unstable at 5 % fails here."""
    m = results.m
    assert measures.stable(m("jacobian-error-cac-5"), m("jacobian-error-cac-0"))
    assert measures.stable(m("jacobian-error-asmc-15"), m("jacobian-error-asmc-0"))
    # Judged on the path alone, with a wide margin (measured 0.4.0: about
    # 0.01 mm for both against the 0.5 mm band).
    for name in ("jacobian-error-cac-5", "jacobian-error-asmc-15"):
        assert m(name)["path_oscillation"] < 0.2 * measures.PATH_BAND, (name, m(name)["path_oscillation"])
    # The tracking error grows with the Jacobian error for both (the page's
    # "distorts the path").
    assert m("jacobian-error-cac-5")["tracking_rms"] > 3 * m("jacobian-error-cac-0")["tracking_rms"]
    assert m("jacobian-error-asmc-15")["tracking_rms"] > 3 * m("jacobian-error-asmc-0")["tracking_rms"]


# ------------------------------------------------------------------ safety


def test_no_check_trips_on_a_full_length_run_with_either_law(runs):
    tripped = {k: m["faults"] for k, (m, _) in runs.items() if m["faults"]}
    assert tripped == {}


def test_the_contact_work_sums_stay_far_below_their_limits(runs):
    """docs/safety.md's figures (0.4.0): the safety monitor's one-sided work
    sums (`Diagnostics.active_work`) reach 0.100 J along tool x, y as
    shipped (`dynamic`), 0.015 J about x, y (the plate tilted in 1 s), and
    0.42 J with the paper's law (`compare-asmc`), against limits of 1 J
    and 0.1 J. The `steep-*` runs turn the plate 15° under the tool, which
    is no surface at rest: their check about x, y is off (docs/tilts.md)."""

    def largest(law: str, axes: tuple[str, ...]) -> float:
        return max(
            m["max_active_work"][a]
            for (n, lw), (m, _) in runs.items()
            if lw == law and not n.startswith("steep-")
            for a in axes
        )

    assert 0.08 <= largest("shipped", ("x", "y")) <= 0.12
    assert 0.012 <= largest("shipped", ("alpha", "beta")) <= 0.018
    assert 0.35 <= largest("paper", ("x", "y")) <= 0.5


@pytest.mark.parametrize("name", ["obstacle-mid", "dynamic", "fast-tilt-asmc", "compare-cac"])
@pytest.mark.parametrize(
    "setting",
    [{"scene.servo_bandwidth": 0.5, "sensor.noise": 0.05}, {"loop.command_latency": 0.02}],
    ids=["slow-servos-noise", "latency-20ms"],
)
def test_no_check_trips_with_slow_servos_and_noise_or_20_ms_latency(name, setting):
    """docs/safety.md: no check trips with servo bandwidth 0.5 and 0.05 N of
    sensor noise, or with 20 ms of command latency; the first minute of an
    obstacle run, the dynamic run, a fast tilt and the CAC."""
    m = run(Scenario.load(name, setting | {"duration": 60.0})).metrics()
    assert m["faults"] == []


# ------------------------------------------------------------------ docs/arms.md


@pytest.mark.parametrize(
    "row", doc_numbers.table("arms.md", "`asmc-sim sweep arms-obstacle` (§6.2 A"), ids=lambda r: r[0]
)
def test_each_arms_obstacle_run_gives_the_docs_table(runs, row):
    """docs/arms.md's §6.2 A table (250 s as shipped), within what another
    machine's rounding moves a chaotic sliding-mode run by."""
    m = runs[(ARMS[row[0]], "shipped")][0]
    rms, fx, fy, tracking, peak = (doc_numbers.number(c) for c in row[1:6])
    assert m["fz_error_rms"] == pytest.approx(rms, rel=0.1)
    assert m["max_abs_fx"] == pytest.approx(fx, rel=0.15) and m["max_abs_fy"] == pytest.approx(fy, rel=0.05)
    assert 1e3 * m["tracking_rms"] == pytest.approx(tracking, rel=0.15)
    assert 1e3 * m["tracking_peak"] == pytest.approx(peak, rel=0.2)


def test_the_papers_law_breaks_the_bound_on_every_arm_as_the_docs_say(runs):
    """docs/arms.md: with the paper's law alone the bound breaks on every
    arm alike (its max |Fy| per arm)."""
    text = (doc_numbers.DOCS / "arms.md").read_text()
    found = re.search(
        r"max \|Fy\| ([\d.]+) \(Sawyer\), ([\d.]+) \(Panda\),\s+([\d.]+)\s+\(UR5e\), ([\d.]+) N \(Gen3\)", text
    )
    assert found, "docs/arms.md no longer states the paper-law figures"
    for arm, stated in zip(ARMS, map(float, found.groups()), strict=True):
        m = runs[(ARMS[arm], "paper")][0]
        assert m["max_abs_fy"] == pytest.approx(stated, rel=0.1), arm
        assert m["max_abs_fy"] > 25.0


# ------------------------------------------------------------------ docs/lateral-force-bound.md


def test_law_21_as_printed_drifts_the_normal_gain(runs):
    """docs/lateral-force-bound.md, "Found on the way": over 2400 s with the
    Sawyer's loop law (21) as printed (no leak, no cap) drifts W̄z up (0.33 →
    2.1–2.4). The sliding-mode chatter is chaotic, so the force error moves
    with every change of float rounding: 3.21 N RMS measured 0.4.0, and on
    one host 2.99 N with MuJoCo 3.14–3.17, 3.08 N with 4.0, 2.88 N with
    4.1–4.2; asserted within that spread, above the 1.96 N the leak gives
    (`test_the_leak_settles_...` below). (The cap that held it at 1.0 before the
    leak, 2.54 N RMS, is no longer run here: the leak keeps every shipped run
    below it.)"""
    uncapped = runs[("initial-gain-0.069", "uncapped-paper")][0]
    assert uncapped["final_weights"]["z"] > 2.0 and uncapped["weights_trend"]["z"] > SETTLED
    assert 2.7 <= uncapped["fz_error_rms"] <= 3.4, uncapped["fz_error_rms"]
    assert uncapped["faults"] == []


#: Issue 31's goal for the normal-force gain over 2400 s: its trend over the
#: second half within ±5 %.
SETTLED = 0.05
#: The `sawyer` preset's cap on W̄z, a safety net with the leak.
CAP = 1.0


def test_the_leak_settles_the_normal_gain_where_law_21_drifts_to_the_cap(runs):
    """docs/gain-drift.md: over 2400 s with the Sawyer's loop law (21) as
    printed drifts W̄z to the cap (above: past 2 without it); with the
    preset's leak it settles (trend within ±5 %) and never reaches the cap,
    with an exact sensor and with 0.05 N of noise; with the
    noise the force error meets issue 31's goal (≤ 2.0 N RMS read) and the
    lateral bound holds."""
    # (Below the cap, the cap never acts: the run without it is this one.)
    for law in ("shipped", "noisy"):
        m = runs[("initial-gain-0.069", law)][0]
        assert m["faults"] == [], (law, m["faults"])
        assert m["peak_weights"]["z"] < CAP, (law, m["peak_weights"])
        for row in ("z", "alpha", "beta"):
            assert abs(m["weights_trend"][row]) <= SETTLED, (law, row, m["weights_trend"])
    noisy = runs[("initial-gain-0.069", "noisy")][0]
    assert noisy["fz_error_rms"] <= 2.0, noisy["fz_error_rms"]
    assert noisy["max_abs_lateral"] <= 20.0 + READING_BAND, noisy["max_abs_lateral"]


def test_no_shipped_full_length_run_reaches_the_cap(runs):
    """The cap a safety net only: no obstacle or paper scenario as shipped,
    at full length (up to 2400 s), brings W̄z to `max_weights`."""
    shipped = {n: m for (n, law), (m, _) in runs.items() if law == "shipped"}
    assert len(shipped) > 10
    reached = {n: m["peak_weights"]["z"] for n, m in shipped.items() if m["peak_weights"]["z"] >= CAP}
    assert not reached, reached


def test_over_a_noisy_hour_the_normal_gain_stays_settled_below_the_cap(runs):
    """An hour of `dynamic`'s script with 0.05 N of sensor noise: W̄z
    settles and never reaches the cap."""
    m = runs[NOISY_HOUR][0]
    assert m["faults"] == [] and m["peak_weights"]["z"] < CAP, (m["faults"], m["peak_weights"])
    assert abs(m["weights_trend"]["z"]) <= SETTLED, m["weights_trend"]


@pytest.mark.parametrize("name", STRONG)
def test_from_a_strong_initial_gain_the_papers_law_keeps_the_bound(runs, name):
    """docs/lateral-force-bound.md: from W̄ = 1.15 the paper's law holds the
    bound (17.1–17.3 N measured 0.4.0) but its gain barely moves (the
    inequality weights end at 1.08–1.15)."""
    m = runs[(name, "strong")][0]
    assert m["faults"] == [] and 15.0 < m["max_abs_lateral"] <= 18.0, m["max_abs_lateral"]
    assert 1.05 <= max(m["final_weights"]["x"], m["final_weights"]["y"]) <= 1.15


def test_after_a_lap_the_dynamic_script_passes_fmax_by_up_to_3_n():
    """The bound that holds over an hour (docs/lateral-force-bound.md, "Over
    an hour"): `dynamic`'s script repeated (scripts/soak.py) keeps the
    reading within Fmax + 0.5 N on its first lap only; by then the adaptive
    inequality gains have shrunk toward 0 under the reaching floor, and on every
    later lap the floor alone lets the obstacles push to 21.3–22.5 N read
    (22.7 N true over an hour, measured 0.4.0). Asserted as it is, so a fix
    (issue "adaptive gains that settle") shows here."""
    from asmc.sim.scenario import repeated

    tr = run(repeated("dynamic", 250.0, 500.0)).traces
    lateral = np.abs(tr.wrench[:, :2]).max(axis=1)
    first, second = lateral[tr.t < 250.0], lateral[tr.t >= 250.0]
    assert first.max() <= 20.0 + READING_BAND
    assert 20.0 + READING_BAND < second.max() <= 20.0 + 3.0, second.max()
    # The inequality gains have shrunk from 0.069 (one of them to 0 already).
    assert tr.weights[-1, 3:].min() < 0.005 and tr.weights[-1, 3:].max() < 0.035
