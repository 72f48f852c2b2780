"""The results page, ``docs/results.md``: each claim of the paper's §6–7
(:mod:`asmc.sim.claims`) beside our number, where and why the simulation
disagrees, the paper-style figures drawn from the logs, and how long the
reproduction took. Written by :mod:`asmc.sim.reproduce`."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import mujoco
import numpy as np

from asmc.sim.claims import evaluate
from asmc.sim.claims import figures as claim_figures
from asmc.sim.figures import save
from asmc.sim.numerics import blas_core
from asmc.sim.results import Results


def draw_figures(res: Results, directory: Path) -> dict[str, Path]:
    """Every claim's figure as ``directory/NAME.png``."""
    return {f.name: save(f.draw(res), directory / f"{f.name}.png", dpi=90) for f in claim_figures()}


#: Where the simulation disagrees with the paper, and why as far as we can
#: tell (the numbers are in the table above and in the studies).
DISAGREEMENTS = [
    "## Where the simulation disagrees, and why",
    "",
    "- **The lateral bound with the paper's law** (§6.5 max σin ≤ 0, §7.2): from the paper's W̄in = 0.069 the "
    "inequality row yields at W̄ u⁺ = 4 mm/s while the tool meets the obstacle at the path's 50 mm/s, and law "
    "(22) raises W̄ by 0.0004 a tick, so the force passes its limit by 14–24 N before the gain catches up. The "
    "library's reaching floor (condition (15) in weight units) fixes it; see lateral-force-bound.md for the map "
    "over servo speed, latency, obstacle stiffness and the reading of u⁺x.",
    "- **The settled gain of §6.3** is higher than the paper's 0.138 (0.21): the gain settles where the row's "
    "yield balances the tracking's pull on the obstacle, which depends on the obstacle's stiffness and the "
    "tracking gains of a scene we could only build from the paper's numbers. The convergence itself, the claim, "
    "holds.",
    "- **§7.3, the CAC's slower orientation response**, on the 3° tilts: there the admittance controller, with "
    "the paper's Md, Cd, Kd, brings Fα, Fβ back within ±0.1 N·m within 0.6 s of each tilt, while the ASMC with "
    "the `sawyer` preset's orientation weights (0.3) takes seconds. The printed 16 are weights in the units of "
    "the authors' robot code, which scales level 1 by per-axis factors inside A₁: in eq. (34)'s units they rock "
    "the arm into a joint limit, in the authors' units (the `authors` preset) they hold the force, but the "
    "torques settle no faster (authors-units.md). As the paper ran it — 15° tilts, the tool's tilt against the "
    "plate as the measure, the ASMC's weights of 1 — the claim holds at 5°/s, faster than the CAC's rotation "
    "damping lets it turn on this contact; at 15°/s the ASMC's bang-bang orientation rows cannot keep up with "
    "weights of 1 (they can with 3). The map over the tilt's speed and the weights is in tilts.md.",
    "- **§7.4, the CAC's instability at 5 % Jacobian error**: not reproduced up to 50 %, with the ideal loop or "
    "the Sawyer's, at any servo speed tried, judged by the force or, as the paper judged it, by the path "
    "(`path_oscillation`). A wrong Jacobian here only distorts the path (in proportion to the error, for both "
    "controllers), and the result does not hang on S's illegible rows 4–6 (9 readings, `jacobian_error_signs`). "
    "A CAC tuned to its edge, as §7.1 says the paper's was, is pushed further by a few per cent of error — its "
    "force error grows and its path starts to oscillate — but never flips from stable at 4 % to unstable at 5 % "
    "while it holds the force at 0 % (cac-edge.md). Whatever made the paper's CAC unstable — the real arm's "
    "joint dynamics, its velocity controller, the sensor's mounting, a stiffer contact — is not in this model.",
    "",
]


def write_page(res: Results, docs: Path, quick: bool = False) -> Path:
    """Draw the figures and write ``docs/results.md``."""
    figures = draw_figures(res, docs / "figures" / "results")
    found = evaluate(res)
    captions = {f.name: f.caption for f in claim_figures()}
    lines = [
        "# Results: the paper's claims, measured",
        "",
        "Written by `asmc-sim reproduce` (`asmc.sim.reproduce`); every number and figure below comes from that one "
        "command, in this simulation (`asmc.sim`: the MuJoCo Sawyer with the Sawyer's loop), measured as it came "
        "out. Each claim of the paper's §6–7 beside our number, for the paper's laws (21)–(22) as printed and, where "
        "it differs, for the library as shipped (the `sawyer` preset, whose reaching floor keeps the lateral force "
        "bound, [lateral-force-bound.md](lateral-force-bound.md), and whose leak settles the equality rows' gains, "
        "[gain-drift.md](gain-drift.md)). Measured with MuJoCo "
        f"{mujoco.__version__}, NumPy {np.__version__} and OpenBLAS's {blas_core() or 'unknown'} kernel: the "
        "sliding-mode chatter is chaotic, so another version, or another CPU's kernel (`asmc.sim.numerics`), moves "
        "the numbers within their spread (tests/test_full_length.py says by how much where it matters).",
        "",
    ]
    if quick:
        lines += ["**A quick check: the runs were shortened; these numbers are not results.**", ""]
    lines += ["| § | the paper | paper's number | ours | verdict |", "|---|---|---|---|---|"]
    for c in found:
        cells = (c.section, c.says, c.paper, c.ours, c.verdict)
        lines.append("| " + " | ".join(cell.replace("|", "\\|") for cell in cells) + " |")
    lines += [
        "",
        "Definitions (`asmc.sim.measures`): a settled gain is W̄'s mean over the second half of a run (the "
        "figures' u⁺x values are read as W̄, see `obstacle-mid.toml`); |β| RMS is the tool pitch's RMS after 1 s; "
        "the path width is the 5–95 % range of the tool's distance from the circle's centre while an inequality "
        "row is active; a torque has settled once its 0.5 s moving mean stays within ±0.1 N·m until the next "
        "keyframe (at most 10 s); a run is stable (§7.4) when it ends without a safety stop and its force error RMS "
        "is within 2× that of the same controller at 0 % error, and its path oscillates by at most 0.5 mm RMS "
        "about its own smooth course (`path_oscillation`, a 1 s local quadratic fit: the paper judged stability "
        "on Fig. 13's top views; the path's static distortion is reported beside it). "
        "In our scene case A "
        "loads the tool's y row and case B its x row (the tool's frame is turned 90° from the paper's).",
        "",
        *DISAGREEMENTS,
        "## Figures",
        "",
    ]
    for name, p in figures.items():
        lines += [f"**{captions[name]}**", "", f"![{name}]({p.relative_to(docs).as_posix()})", ""]
    lines += ["## Time", ""]
    page = docs / "results.md"
    page.parent.mkdir(parents=True, exist_ok=True)
    page.write_text("\n".join(lines) + "\n")
    return page


def write_times(page: Path, times: Mapping[str, float]) -> None:
    with page.open("a") as f:
        for part, seconds in times.items():
            f.write(f"- {part}: {seconds:.0f} s wall\n")
        f.write(
            "\non this machine (2 cores), measured by the call that ran the runs; a second call resumes (finished "
            "runs are not run again).\n"
        )
