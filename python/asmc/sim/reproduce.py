"""``asmc-sim reproduce``: the paper's §6 and §7 as numbers and figures.

One call runs every paper scenario (as shipped, and the ASMC obstacle
scenarios again with the paper's inequality law, ``config.reaching_floor =
"none"``), recording each run's MCAP log; then the studies (the shipped
``claim-*`` sweeps); then draws the paper-style figures from the logs
(:mod:`asmc.sim.figures`) and writes the results page
(:mod:`asmc.sim.results_page`), each claim of the paper beside our number
(:mod:`asmc.sim.claims` defines them, with their runs, studies and
figures).

Runs go through :func:`asmc.sim.sweep`, so a second call resumes: the runs
that finished are not run again (and a new version of asmc runs them all
anew). ``out`` holds the logs and tables; ``docs`` the page
(``results.md``) and its figures (``figures/results/``).
"""

from __future__ import annotations

import json
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from asmc.sim import claims
from asmc.sim.claims import LAWS
from asmc.sim.results import Results
from asmc.sim.results_page import write_page, write_times
from asmc.sim.scenario import Scenario, names


def paper_scenarios() -> tuple[str, ...]:
    """The paper's scenarios, run as shipped: every shipped scenario with a
    ``paper`` key."""
    return tuple(n for n in names() if Scenario.load(n).paper)


def paper_law_scenarios() -> tuple[str, ...]:
    """The paper scenarios where the paper's inequality law differs from the
    shipped one (an ASMC scenario with obstacles switches the inequality
    rows on): run again with it."""
    return tuple(n for n in paper_scenarios() if (s := Scenario.load(n)).controller == "asmc" and s.obstacle)


def reproduce(
    out: str | Path = "reproduce",
    docs: str | Path = "docs",
    *,
    jobs: int | None = None,
    ray: bool | str = False,
    studies: bool = True,
    overrides: Mapping[str, Any] | None = None,
    progress: bool = True,
) -> Results:
    """Run the paper's scenarios (and, with `studies`, the studies), draw
    the figures and write ``docs/results.md``. `overrides` go to every
    paper run (``{"duration": 2.0}`` makes a quick check of the whole
    chain; the page then says so)."""
    from asmc.sim.sweep import default_jobs, sweep

    out, docs = Path(out), Path(docs)
    res = Results(out)
    res.times = json.loads((out / "times.json").read_text()) if (out / "times.json").is_file() else {}
    if not studies:
        res.times.pop("studies", None)
    with _timed(res, "paper", out / "paper"):
        _paper_runs(res, out, overrides, jobs=jobs, ray=ray, progress=progress)
    if studies:
        with _timed(res, "studies", out / "studies"):
            for name in claims.studies():
                res.studies[name] = sweep(name, out=out / "studies" / name, jobs=jobs, ray=ray, progress=progress)
    if res.raised:
        return res  # no page from an incomplete set of runs
    start = time.perf_counter()
    res.preload(jobs or default_jobs())
    page = write_page(res, docs, quick=bool(overrides))
    res.times["figures and page"] = time.perf_counter() - start
    write_times(page, res.times)
    return res


def _paper_runs(
    res: Results, out: Path, overrides: Mapping[str, Any] | None, *, jobs: int | None, ray: bool | str, progress: bool
) -> None:
    """Every paper scenario as shipped, and the ASMC obstacle ones with the
    paper's law, recorded: their logs and metrics into `res`."""
    from asmc.sim.sweep import sweep

    runs = {"shipped": paper_scenarios(), "paper": paper_law_scenarios()}
    for law, setting in LAWS.items():
        table = sweep(
            "circle",
            grid={"scenario": list(runs[law])},
            overrides={**setting, **(overrides or {})},
            record="all",
            out=out / "paper" / law,
            jobs=jobs,
            ray=ray,
            progress=progress,
        )
        for row in table.to_dict("records"):
            key = (row["scenario"], law)
            if row["error"]:
                res.raised.append(f"{row['scenario']} ({law}): {row['error']}")
                continue
            res.logs[key] = out / "paper" / law / "runs" / f"{row['id']}.mcap"
            res.metrics[key] = json.loads((out / "paper" / law / "runs" / f"{row['id']}.json").read_text())["metrics"]


# ------------------------------------------------------------------ helpers


@contextmanager
def _timed(res: Results, part: str, directory: Path) -> Iterator[None]:
    """Time a part whose runs go to `directory`, kept in ``times.json``
    from the call that ran them: a call that only resumed (ran nothing)
    keeps the earlier time."""

    def finished() -> int:
        return len(list(directory.glob("**/runs/*.json")))

    before, start = finished(), time.perf_counter()
    yield
    if finished() > before or part not in res.times:
        res.times[part] = time.perf_counter() - start
    (res.out / "times.json").write_text(json.dumps({k: v for k, v in res.times.items() if k in ("paper", "studies")}))
