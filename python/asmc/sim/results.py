"""What one reproduction gave (:class:`Results`): per scenario and law the
run's metrics and its log, the studies' tables, how long each part took.
Filled by :mod:`asmc.sim.reproduce`, read by the claims
(:mod:`asmc.sim.claims`) and the page (:mod:`asmc.sim.results_page`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from asmc.sim.figures import Run


@dataclass
class Results:
    """What one reproduction gave: per (scenario, law) the run's metrics
    and its log; the studies' tables; how long each part took (s)."""

    out: Path
    metrics: dict[tuple[str, str], dict[str, Any]] = field(default_factory=dict)
    logs: dict[tuple[str, str], Path] = field(default_factory=dict)
    studies: dict[str, Any] = field(default_factory=dict)
    times: dict[str, float] = field(default_factory=dict)
    #: Runs that raised ("scenario (law): error"); the page needs none.
    raised: list[str] = field(default_factory=list)
    _loaded: dict[Path, Run] = field(default_factory=dict, repr=False)

    def run(self, scenario: str, law: str = "shipped", label: str | None = None) -> Run:
        """A run's traces from its log (each log is read once), for figures
        and claims."""
        log = self.logs[(scenario, law if (scenario, law) in self.logs else "shipped")]
        if log not in self._loaded:
            self._loaded[log] = Run.load(log)
        loaded = self._loaded[log]
        return Run(loaded.traces, loaded.limits, label or scenario, loaded.metadata)

    def preload(self, jobs: int) -> None:
        """Read the logs the page draws from, `jobs` at a time (a 2400 s log
        takes ~20 s to read: the MCAP reader is pure Python)."""
        from concurrent.futures import ProcessPoolExecutor
        from multiprocessing import get_context

        # The shipped §6.3 runs' numbers come from their metrics; no figure reads them.
        logs = [p for (name, law), p in self.logs.items() if not (law == "shipped" and name.startswith("initial-gain"))]
        logs = [p for p in logs if p not in self._loaded]
        if jobs <= 1 or len(logs) <= 1:
            return
        with ProcessPoolExecutor(max_workers=jobs, mp_context=get_context("spawn")) as pool:
            for log, loaded in zip(logs, pool.map(Run.load, logs), strict=True):
                self._loaded[log] = loaded

    def m(self, scenario: str, law: str = "shipped") -> dict[str, Any]:
        return self.metrics[(scenario, law if (scenario, law) in self.metrics else "shipped")]
