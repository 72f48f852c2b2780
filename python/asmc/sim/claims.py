"""The paper's claims of §6–7, each one registered definition: its section,
what the paper says and its number, the runs and studies it reads, how it
measures and judges them (:func:`claim` registers the function that does),
and the paper-style figures that show it, drawn from the runs' logs.

:mod:`asmc.sim.reproduce` runs every paper scenario (a scenario with a
``paper`` key) and every study a claim names; :mod:`asmc.sim.results_page`
writes the claims up. What the claims measure in a run is
:mod:`asmc.sim.measures`.

A new claim is one function here::

    @claim("6.9", "what the paper says", "its number", runs=("a-scenario",))
    def _my_claim(r: Results) -> tuple[str, str]:
        m = r.m("a-scenario")
        return f"{m['fz_error_rms']:.2f} N", verdict(m["fz_error_rms"] < 2.0, "holds", "does not hold")
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from asmc.sim import measures
from asmc.sim.figures import chatter, constraints, forces, gains, joints, path, pitch
from asmc.sim.results import Results

#: The laws a paper run is run with: what the shipped `sawyer` preset runs,
#: and the paper's laws (22) and (21) as printed: no reaching floor, no leak
#: (run only where it differs most: ASMC scenarios with obstacles).
LAWS = {"shipped": {}, "paper": {"config.reaching_floor": "none", "config.gain_modes[0,1,2].leak": 0.0}}
#: §6.5: when the plate is lifted off the table in `dynamic` (s): 80–85 s
#: it rises, 165–170 s it is put back.
LIFTED, ON_TABLE = ((85.0, 165.0),), ((0.0, 80.0), (170.0, 250.0))
#: How far past Fmax the loop alone may carry the lateral force, N: the tool
#: coming in for a tick and the loop's delay, k ḋ (Ts + L) ≈ 2000 · 0.05 ·
#: 0.033 (docs/lateral-force-bound.md, "The band"; measured as shipped:
#: 0.25 N).
BAND = 3.3
#: How the page names the laws.
_LAW = {"paper": "paper's law", "shipped": "shipped"}


@dataclass(frozen=True)
class Figure:
    """A paper-style figure of a claim: its file name, caption and how it
    is drawn from the runs."""

    name: str
    caption: str
    draw: Callable[[Results], Any]


@dataclass(frozen=True)
class Claim:
    """One claim of the paper and how it is measured."""

    section: str
    says: str
    #: The paper's number, as it gives it.
    paper: str
    #: The scenarios it reads (each a paper scenario) and the studies
    #: (shipped sweeps).
    runs: tuple[str, ...]
    studies: tuple[str, ...]
    #: Our number and the verdict, from the runs.
    judge: Callable[[Results], tuple[str, str]]
    figures: tuple[Figure, ...] = ()


@dataclass
class Finding:
    """A claim beside our number: a row of the results page."""

    section: str
    says: str
    paper: str
    ours: str
    verdict: str
    figures: tuple[str, ...] = ()


#: A claim's judge: our number and the verdict from the runs.
Judge = TypeVar("Judge", bound=Callable[[Results], tuple[str, str]])

#: Every claim, in the paper's order.
CLAIMS: list[Claim] = []


def claim(
    section: str,
    says: str,
    paper: str,
    *,
    runs: tuple[str, ...],
    studies: tuple[str, ...] = (),
    figures: tuple[Figure, ...] = (),
) -> Callable[[Judge], Judge]:
    """Register the decorated function as the judge of a claim."""

    def register(judge: Judge) -> Judge:
        CLAIMS.append(Claim(section, says, paper, runs, studies, judge, figures))
        return judge

    return register


def evaluate(res: Results) -> list[Finding]:
    """Each claim as numbers from the runs (and the studies where they ran)."""
    out = []
    for c in CLAIMS:
        ours, verdict_ = c.judge(res)
        out.append(Finding(c.section, c.says, c.paper, ours, verdict_, tuple(f.name for f in c.figures)))
    return out


def figures() -> list[Figure]:
    """Every claim's figures, in the paper's order."""
    return [f for c in CLAIMS for f in c.figures]


def studies() -> tuple[str, ...]:
    """The studies the claims read, each once."""
    return tuple(dict.fromkeys(s for c in CLAIMS for s in c.studies))


# ------------------------------------------------------------------ the claims


def _versus(draw: Callable[..., Any], cac: str, asmc: str) -> Callable[[Results], Any]:
    """A figure of two shipped runs side by side, CAC then ASMC."""
    return lambda r: draw(r.run(cac, label="CAC"), r.run(asmc, label="ASMC"))


@claim(
    "6.2",
    "the switching gain for case A (obstacle at the mid-point) converges to a larger value than for case B (at 3/4)",
    "A > B (Fig. 2a)",
    runs=("obstacle-mid", "obstacle-three-quarters"),
    studies=("claim-gain-order",),
    figures=(
        Figure(
            "fig2-gain-order",
            "§6.2 (Fig. 2a): the inequality weights W̄, obstacle at the mid-point (A) and at 3/4 (B), paper's law",
            lambda r: gains(r.run("obstacle-mid", "paper", "A (paper's law)"),
                            r.run("obstacle-three-quarters", "paper", "B (paper's law)"), rows=("x", "y"),
                            weights=True),
        ),
        Figure(
            "fig2-paths",
            "§6.2 (Fig. 2b): top views of the path, A and B, paper's law",
            lambda r: path(r.run("obstacle-mid", "paper", "A"), r.run("obstacle-three-quarters", "paper", "B"),
                           three_d=False),
        ),
    ),
)  # fmt: skip
def _gain_order_claim(res: Results) -> tuple[str, str]:
    # Case A's inequality row is y, case B's x (in the tool frame).
    a = {k: res.m("obstacle-mid", k)["settled_weights"]["y"] for k in _LAW}
    b = {k: res.m("obstacle-three-quarters", k)["settled_weights"]["x"] for k in _LAW}
    order = res.studies.get("claim-gain-order")
    study = ""
    if order is not None:
        wins, total = _gain_order(order)
        study = f"; over servo bandwidth 0.5–2 and four loops (`claim-gain-order`): A above B in {wins} of {total}"
    ours = (
        f"settled W̄ (mean of the 2nd half): A {a['paper']:.3f}, B {b['paper']:.3f} with the paper's law; "
        f"A {a['shipped']:.3f}, B {b['shipped']:.3f} as shipped{study}"
    )
    judged = (
        verdict(a["paper"] > b["paper"], "holds with the paper's law", "does not hold")
        + f" (A {a['paper'] / b['paper'] - 1:+.0%}: one 2400 s run's settled gain moves by up to 10 % by chaos "
        "alone, so the order is weak); as shipped the reaching floor yields and both gains shrink"
    )
    return ours, judged


_STARTS = ("0.069", "0.165", "0.225")


@claim(
    "6.3",
    "from 0.165, 0.225 and 0.069 the switching gain converges around 0.138",
    "≈ 0.138 from all three (Fig. 3)",
    runs=tuple(f"initial-gain-{w}" for w in _STARTS),
    studies=("claim-convergence",),
    figures=(
        Figure(
            "fig3-convergence",
            "§6.3 (Fig. 3): the inequality weight W̄y from three initial values, paper's law",
            lambda r: gains(*(r.run(f"initial-gain-{w}", "paper", f"from {w}") for w in _STARTS), rows=("y",),
                            weights=True),
        ),
    ),
)  # fmt: skip
def _convergence_claim(res: Results) -> tuple[str, str]:
    settled = {k: [res.m(f"initial-gain-{w}", k)["settled_weights"]["y"] for w in _STARTS] for k in _LAW}
    spread = {k: _spread(v) for k, v in settled.items()}
    conv = res.studies.get("claim-convergence")
    study = f"; `claim-convergence` (3 seeds, 1200 s): {_convergence(conv)}" if conv is not None else ""
    ours = (
        "settled W̄ from 0.069 / 0.165 / 0.225: "
        + " / ".join(f"{v:.3f}" for v in settled["paper"])
        + f" (spread {100 * spread['paper']:.0f} % of the mean) with the paper's law; "
        + " / ".join(f"{v:.3f}" for v in settled["shipped"])
        + " as shipped"
        + study
    )
    return ours, verdict(spread["paper"] < 0.05, "converges to one value (higher than the paper's)", "no common value")


@claim(
    "6.4",
    "ASG is smoother than FSG: a thinner path where the tool is in contact with the obstacle and smaller deviations "
    "of the pitch β",
    "ASG thinner, |β| smaller (Fig. 4)",
    runs=("fsg", "asg"),
    figures=(
        Figure(
            "fig4-fsg-asg",
            "§6.4 (Fig. 4a): the inequality weight W̄y, FSG against ASG, paper's law",
            lambda r: gains(r.run("fsg", "paper", "FSG"), r.run("asg", "paper", "ASG"), rows=("y",), weights=True),
        ),
        Figure(
            "fig4-pitch",
            "§6.4 (Fig. 4a): |β| of the tool, FSG against ASG, paper's law",
            lambda r: pitch(r.run("fsg", "paper", "FSG"), r.run("asg", "paper", "ASG")),
        ),
        Figure(
            "fig4-paths",
            "§6.4 (Fig. 4b): top views of the path, FSG and ASG, paper's law",
            lambda r: path(r.run("fsg", "paper", "FSG"), r.run("asg", "paper", "ASG"), three_d=False),
        ),
    ),
)
def _smoothness_claim(res: Results) -> tuple[str, str]:
    fsg, asg = res.run("fsg", "paper"), res.run("asg", "paper")
    beta = {k: measures.pitch_rms(r.traces) for k, r in (("fsg", fsg), ("asg", asg))}
    width = {k: measures.path_width(r.traces) for k, r in (("fsg", fsg), ("asg", asg))}
    ours = (
        f"|β| RMS: FSG {1e3 * beta['fsg']:.2f} mrad, ASG {1e3 * beta['asg']:.2f} mrad; path width along the "
        f"obstacle (5–95 % of the radius while a row is active): FSG {1e3 * width['fsg']:.1f} mm, "
        f"ASG {1e3 * width['asg']:.1f} mm (paper's law)"
    )
    if (beta["asg"] < beta["fsg"]) == (width["asg"] < width["fsg"]):
        judged = verdict(beta["asg"] < beta["fsg"] and width["asg"] < width["fsg"], "holds", "does not hold (both)")
    else:
        judged = "half: " + ("|β| smaller" if beta["asg"] < beta["fsg"] else "thinner path") + " only"
    return ours, judged


@claim(
    "6.5",
    "the inequality constraints are fulfilled, max(σin,i) ≤ 0; x active in seven phases, y in nine; u⁺z rises while "
    "the plate is lifted",
    "max σin ≤ 0; 7 / 9 phases; u⁺z higher lifted (Fig. 5)",
    runs=("dynamic",),
    figures=(
        Figure(
            "fig5-constraints",
            "§6.5 (Fig. 5): σ and φ of every level-1 row in the dynamic experiment, as shipped and with the paper's "
            "law",
            lambda r: constraints(r.run("dynamic", "shipped", "dynamic (shipped)"),
                                  r.run("dynamic", "paper", "dynamic (paper's law)")),
        ),
        Figure(
            "fig5-forces",
            "§6.5: the forces in the dynamic experiment, as shipped and with the paper's law",
            lambda r: forces(r.run("dynamic", "shipped", "shipped"), r.run("dynamic", "paper", "paper's law")),
        ),
        Figure(
            "fig5-gains",
            "§6.5: every switching gain in the dynamic experiment, as shipped",
            lambda r: gains(r.run("dynamic", "shipped", "shipped"), r.run("dynamic", "paper", "paper's law")),
        ),
        Figure(
            "fig5-joints",
            "§6.5: the joint velocity commands in the dynamic experiment, as shipped",
            lambda r: joints(r.run("dynamic", "shipped", "dynamic (shipped)")),
        ),
    ),
)  # fmt: skip
def _bound_claim(res: Results) -> tuple[str, str]:
    d = {k: res.m("dynamic", k) for k in _LAW}
    dyn = res.run("dynamic", "shipped")
    lifted = measures.mean_gain_between(dyn.traces, "z", LIFTED)
    table = measures.mean_gain_between(dyn.traces, "z", ON_TABLE)
    sig = {k: (d[k]["max_sigma_inequality"]["x"], d[k]["max_sigma_inequality"]["y"]) for k in _LAW}
    ours = (
        f"max σin x / y: {sig['shipped'][0]:+.1f} / {sig['shipped'][1]:+.1f} N as shipped, "
        f"{sig['paper'][0]:+.1f} / {sig['paper'][1]:+.1f} N with the paper's law; active phases x / y: "
        f"{d['shipped']['active_phases']['x']} / {d['shipped']['active_phases']['y']} as shipped, "
        f"{d['paper']['active_phases']['x']} / {d['paper']['active_phases']['y']} with the paper's law; "
        f"mean u⁺z lifted {lifted:.4f}, on the table {table:.4f} (shipped)"
    )
    return ours, _sigma_verdict(sig) + "; u⁺z " + _compare(lifted, table, "lifted", "on the table")


@claim(
    "7.2",
    "with obstacles, the reference tracking is significantly worse for the CAC: it reads the friction forces as soft "
    "obstacles",
    "CAC tracks worse (Fig. 10c–d)",
    runs=("compare-cac", "compare-asmc"),
    figures=(
        Figure(
            "fig10-forces",
            "§7.2 (Fig. 10a–b): forces with obstacles, CAC against ASMC (shipped)",
            _versus(forces, "compare-cac", "compare-asmc"),
        ),
        Figure(
            "fig10-paths",
            "§7.2 (Fig. 10c–d): the path with obstacles, CAC against ASMC (shipped)",
            _versus(path, "compare-cac", "compare-asmc"),
        ),
    ),
)
def _tracking_claim(res: Results) -> tuple[str, str]:
    cac, asmc_, paper_asmc = res.m("compare-cac"), res.m("compare-asmc"), res.m("compare-asmc", "paper")
    ours = (
        f"XY tracking RMS: CAC {1e3 * cac['tracking_rms']:.1f} mm, ASMC {1e3 * asmc_['tracking_rms']:.1f} mm "
        f"(paper's law {1e3 * paper_asmc['tracking_rms']:.1f} mm); max lateral force: CAC "
        f"{cac['max_abs_lateral']:.1f} N, ASMC {asmc_['max_abs_lateral']:.1f} N (paper's law "
        f"{paper_asmc['max_abs_lateral']:.1f} N)"
    )
    return ours, verdict(cac["tracking_rms"] > 2 * asmc_["tracking_rms"], "holds", "does not hold")


_TILTS = ("tilt-cac", "tilt-asmc", "fast-tilt-cac", "fast-tilt-asmc")
#: §7.3 as the paper ran it (issue 32): 15° tilts in 3 s and in 1 s, the
#: tool's tilt against the plate.
_STEEP = ("steep-tilt-cac", "steep-tilt-asmc", "steep-fast-tilt-cac", "steep-fast-tilt-asmc")


@claim(
    "7.3",
    "the CAC's forces do not switch around their references while the plate is tilted; its adaptation to a fast "
    "change of orientation is significantly slower than the ASMC's",
    "CAC slower to settle (Figs. 11–12)",
    runs=_TILTS + _STEEP,
    figures=(
        Figure(
            "fig11-forces",
            "§7.3 (Fig. 11a–b): forces while the plate is moved, tilted and lifted, CAC against ASMC",
            _versus(forces, "tilt-cac", "tilt-asmc"),
        ),
        Figure(
            "fig11-paths",
            "§7.3 (Fig. 11c–f): 3-D and top views of the path, CAC against ASMC",
            _versus(path, "tilt-cac", "tilt-asmc"),
        ),
        Figure(
            "fig12-fast-tilt",
            "§7.3 (Fig. 12): forces with the tilts ramped in 1 s, CAC against ASMC",
            _versus(forces, "fast-tilt-cac", "fast-tilt-asmc"),
        ),
    ),
)
def _orientation_claim(res: Results) -> tuple[str, str]:
    settle: dict[str, list[float]] = {}
    tilt: dict[str, list[float]] = {}
    peak: dict[str, float] = {}
    for name in _TILTS + _STEEP:
        r = res.run(name)
        steps = measures.tilt_steps(json.loads(r.metadata.get("scenario_json", "{}")).get("plate", []))
        if name in _TILTS:
            settle[name] = measures.settling_times(r.traces, steps)
        elif r.traces.tilt is None:  # a run stopped at its first tick: no scene in its log
            tilt[name], peak[name] = [], math.nan
        else:
            tilt[name] = measures.tilt_settling_times(r.traces, steps)
            peak[name] = float(np.degrees(np.max(r.traces.tilt, initial=0.0)))
    ours = (
        "settling of Fα, Fβ after each 3° tilt (0.5 s mean within ±0.1 N·m), s: "
        + "; ".join(f"{n} {_times(v)}" for n, v in settle.items())
        + "; Fz error RMS: "
        + ", ".join(f"{n} {res.m(n)['fz_error_rms']:.2f} N" for n in settle)
        + " (the ASMC with the `sawyer` preset's orientation weights W̄α = W̄β = 0.3; the printed 16 in eq. (34)'s "
        "units rock the arm into a joint limit here, and in the authors' units settle no faster: authors-units.md). "
        "As the paper ran it (15° tilts, the measure the tool's tilt against the plate, 0.5 s mean within 1°; "
        "the ASMC with W̄α = W̄β = 1; tilts.md), settling, s, and peak tilt: "
        + "; ".join(f"{n} {_times(tilt[n])}, {peak[n]:.1f}°" for n in _STEEP)
    )
    (cac, asmc), (fast_cac, fast_asmc) = _STEEP[:2], _STEEP[2:]
    cac_slower = _worst(tilt[cac]) > _worst(tilt[asmc]) and peak[cac] > peak[asmc]
    falls = math.isinf(_worst(tilt[fast_asmc])) and not math.isinf(_worst(tilt[fast_cac]))
    judged = verdict(
        cac_slower,
        "holds as the paper ran it (15° in 3 s: the CAC lags the plate, the ASMC follows it)"
        + ("; not at 15° in 1 s (the ASMC loses the plate)" if falls else "")
        + "; not with the torques of 3° tilts",
        "does not hold (CAC not slower)",
    )
    return ours, judged


_ERRORS = (("cac", (0, 4, 5)), ("asmc", (0, 4, 15)))


@claim(
    "7.4",
    "the CAC becomes unstable at 5 % Jacobian error; the ASMC allows up to 15 % without significantly degrading the "
    "task",
    "CAC fails at 5 %, ASMC fine at 15 %",
    runs=tuple(f"jacobian-error-{c}-{e}" for c, es in _ERRORS for e in es),
    studies=("claim-jacobian-survival",),
    figures=(
        Figure(
            "fig13-jacobian",
            "§7.4 (Fig. 13): top views of the path with Jacobian error, CAC 0 / 4 / 5 % and ASMC 0 / 4 / 15 %",
            lambda r: path(*(r.run(f"jacobian-error-{c}-{e}", label=f"{c.upper()} {e} %")
                             for c, es in _ERRORS for e in es), three_d=False),
        ),
    ),
)  # fmt: skip
def _jacobian_claim(res: Results) -> tuple[str, str]:
    surv = res.studies.get("claim-jacobian-survival")
    largest = _survival(surv) if surv is not None else None

    def one(m: Mapping[str, Any], e: int) -> str:
        stop = " (stopped)" if m.get("faults") else ""
        wobble = m.get("path_oscillation")
        path = "" if wobble is None else f", path oscillation {1e3 * wobble:.2f} mm"
        return f"{e} %: Fz RMS {m['fz_error_rms']:.2f} N, tracking {1e3 * m['tracking_rms']:.1f} mm{path}{stop}"

    runs_text = "; ".join(
        f"{c.upper()} " + ", ".join(one(res.m(f"jacobian-error-{c}-{e}"), e) for e in es) for c, es in _ERRORS
    )
    ours = runs_text + (
        f"; the largest error either survives (`claim-jacobian-survival`, je up to 50 %): CAC "
        f"{100 * largest['cac']:.0f} %, ASMC {100 * largest['asmc']:.0f} %; the tracking error grows in proportion "
        "to je for both (a wrong Jacobian distorts the path)"
        if largest
        else ""
    )
    judged = "the CAC did not become unstable at 5 %"
    if largest:
        judged = verdict(
            largest["cac"] < 0.05 <= 0.15 <= largest["asmc"], "holds", "does not hold: the CAC survives 5 %"
        ) + ("" if largest["cac"] < 0.05 else f" (up to {100 * largest['cac']:.0f} %)")
    return ours, judged


#: §7.5: the paper's largest peaks of σeq,z (N), σeq,α and σeq,β (N·m) over
#: its experiments, from the runs of its Figs. 5 (§6.5), 10b (§7.2) and 11b
#: (§7.3); "around" them: within PEAK_FACTOR of each.
PEAKS = (10.0, 0.4, 0.4)
PEAK_RUNS = ("dynamic", "compare-asmc", "tilt-asmc")
PEAK_FACTOR = 1.5


@claim(
    "7.5",
    "the chattering, the method's main limitation, is mitigated by the filter (18)–(19): the largest force peaks of "
    "σeq,z, σeq,α and σeq,β in the experiments are around 10 N, 400 N·mm and 400 N·mm",
    "about 10 N, 400 N·mm, 400 N·mm (Figs. 5, 10b, 11b)",
    runs=PEAK_RUNS,
    figures=(
        Figure(
            "fig5-10-11-chatter",
            "§7.5: σeq,z, σeq,α, σeq,β in the runs of Figs. 5, 10b and 11b (shipped), the paper's peaks dashed",
            lambda r: chatter(*(r.run(n) for n in PEAK_RUNS), peaks=PEAKS),
        ),
    ),
)
def _chattering_claim(res: Results) -> tuple[str, str]:
    peaks = {}
    for n in PEAK_RUNS:
        r = res.run(n)
        peaks[n] = measures.equality_peaks(r.traces, r.limits.fz_ref, r.limits.settle)
    ours = "largest |σeq,z|, |σeq,α|, |σeq,β| after the settle, in contact: " + "; ".join(
        f"{n} {z:.1f} N, {1e3 * a:.0f} / {1e3 * b:.0f} N·mm" for n, (z, a, b) in peaks.items()
    )
    around = all(
        paper / PEAK_FACTOR <= ours_ <= paper * PEAK_FACTOR
        for p in peaks.values()
        for ours_, paper in zip(p, PEAKS, strict=True)
    )
    return ours, verdict(around, "holds", f"does not hold (not within {PEAK_FACTOR:g}× of the paper's)")


# ------------------------------------------------------------------ helpers


def verdict(ok: bool, yes: str, no: str) -> str:
    """`yes` if `ok`, else `no`."""
    return yes if ok else no


def _sigma_verdict(sig: Mapping[str, tuple[float, float]]) -> str:
    """§6.5's max σin ≤ 0 for each law; σin is the lateral force beyond its
    limit, N, so a positive value within the chattering band (20), ≈ 3 N
    here, is the band, not a breach."""
    parts = []
    for law, name in (("shipped", "as shipped"), ("paper", "paper's law")):
        worst = max(sig[law])
        if worst <= 0.0:
            parts.append(f"{name}: holds")
        elif worst <= BAND:
            parts.append(f"{name}: within the chattering band (+{worst:.1f} N ≤ {BAND:g} N)")
        else:
            parts.append(f"{name}: does not hold (+{worst:.1f} N beyond Fmax)")
    return "; ".join(parts)


def _compare(a: float, b: float, when_a: str, when_b: str) -> str:
    """`a` against `b`: higher, lower or about the same (within 10 %)."""
    if not (math.isfinite(a) and math.isfinite(b)) or b == 0.0:
        return f"not measured {when_a}"
    if abs(a - b) <= 0.1 * abs(b):
        return f"about the same {when_a} as {when_b} ({a / b - 1:+.0%})"
    return f"{'higher' if a > b else 'lower'} {when_a} than {when_b} ({a / b - 1:+.0%})"


def _spread(values: list[float]) -> float:
    mean = sum(values) / len(values)
    return (max(values) - min(values)) / mean if mean > 0 else math.inf


def _times(values: list[float]) -> str:
    return " / ".join("> 10" if math.isinf(v) else f"{v:.1f}" for v in values) or "—"


def _worst(values: list[float]) -> float:
    return max(values) if values else 0.0


def _grid_keys(table: Any) -> list[str]:
    """A study's grid columns (scene and loop keys)."""
    return [k for k in table.columns if k.startswith(("scene.", "loop."))]


def _gain_order(table: Any) -> tuple[int, int]:
    keys = _grid_keys(table)
    a = table[table.scenario == "obstacle-mid"].set_index(keys)["settled_weights.y"]
    b = table[table.scenario == "obstacle-three-quarters"].set_index(keys)["settled_weights.x"]
    both = a.index.intersection(b.index)
    return int((a.loc[both] > b.loc[both]).sum()), len(both)


def _convergence(table: Any) -> str:
    done = table[table["faulted"] == False]  # noqa: E712 (a pandas column)
    keys = _grid_keys(table)
    parts = []
    for point, group in done.groupby(keys):
        means = group.groupby("config.weights[3,4]")["settled_weights.y"].mean()
        if len(means) == 3:
            parts.append(f"{_point(keys, point)}: spread {100 * _spread(list(means)):.0f} %")
    stopped = int(table["faulted"].sum())
    return "; ".join(parts) + (f"; {stopped} of {len(table)} runs stopped at a safety limit" if stopped else "")


def _point(keys: list[str], point: Any) -> str:
    values = point if isinstance(point, tuple) else (point,)
    return ", ".join(f"{k.partition('.')[2]} {v:g}" for k, v in zip(keys, values, strict=True))


def _survival(table: Any) -> dict[str, float]:
    largest = {}
    for controller, group in table.groupby("controller"):
        rows = group.sort_values("config.jacobian_error").to_dict("records")
        reference = next(r for r in rows if r["config.jacobian_error"] == 0.0)
        ok = 0.0
        for r in rows:
            m = {"faults": [r["fault"]] if r["faulted"] else [], **r}
            if not measures.stable(m, reference):
                break
            ok = r["config.jacobian_error"]
        largest[controller] = ok
    return largest
