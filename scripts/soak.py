"""Soak: one simulated hour of the dynamic experiment (§6.5), its 250 s of
plate moves and obstacles repeated back to back, recorded to MCAP, checking
what an hour-long run on a real arm needs: no NaN anywhere, adaptive gains
that stay bounded, memory that grows by no more than the run's in-memory
traces, and a log that is complete.

    python3 scripts/soak.py [--hours 1] [--out runs/soak]

A script for the record (its output goes in a closing note), not a test:
it takes about a minute per simulated hour. Exit status 1 if a check fails.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from asmc.sim import Scenario, run, scenario
from asmc.sim.logs import read
from asmc.sim.metrics import ROWS

PERIOD = 250.0  # s: the dynamic scenario's script


def repeated(hours: float) -> Scenario:
    """`dynamic` with its plate and obstacle keyframes repeated to fill
    `hours`."""
    return scenario.repeated("dynamic", PERIOD, hours * 3600.0)


def rss_mb() -> float:
    """Resident memory of this process, MB."""
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * 4096 / 1e6


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--hours", type=float, default=1.0)
    parser.add_argument("--out", default="runs/soak")
    args = parser.parse_args()
    scenario = repeated(args.hours)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    log = out / "soak.mcap"
    samples: list[tuple[float, float]] = []
    start = time.perf_counter()
    result = run(scenario, record=log, progress=lambda f: samples.append((f, rss_mb())))
    wall = time.perf_counter() - start
    tr = result.traces
    m = result.metrics()

    finite = all(
        np.isfinite(a).all() for a in (tr.wrench, tr.pose, tr.weights, tr.gains, tr.sigma, tr.command) if a is not None
    )
    weights_max = {r: float(tr.weights[:, i].max()) for i, r in enumerate(ROWS)}
    hour = tr.t >= tr.t[-1] - 600.0  # the last 10 minutes against the first 10
    first = tr.t < 600.0
    drift = {r: (float(tr.weights[first, i].mean()), float(tr.weights[hour, i].mean())) for i, r in enumerate(ROWS)}
    rss = np.array([s[1] for s in samples])
    later = rss[len(rss) // 10 :]  # after the first tenth (imports, buffers filling)
    # The traces are preallocated zeros, whose pages the system commits as
    # the run writes them: RSS grows by up to their size by design. Growth
    # beyond it would be a leak.
    traces_mb = sum(a.nbytes for a in vars(tr).values() if isinstance(a, np.ndarray)) / 1e6
    logged, _, _ = read(log)
    complete = len(logged.t) == len(tr.t)

    report = {
        "simulated_s": float(tr.t[-1] + 0.02) if len(tr.t) else 0.0,
        "wall_s": wall,
        "faults": result.faults,
        "no_nan": bool(finite),
        "max_weights": weights_max,
        "weights_first_vs_last_10_min": drift,
        "max_abs_lateral_N": m.get("max_abs_lateral"),
        "fz_error_rms_N": m.get("fz_error_rms"),
        "rss_mb": {
            "min": float(rss.min()),
            "max": float(rss.max()),
            "growth_after_first_tenth": float(np.ptp(later)),
            "in_memory_traces": traces_mb,
        },
        "log_ticks": len(logged.t),
        "run_ticks": len(tr.t),
        "log_complete": complete,
        "log_mb": log.stat().st_size / 1e6,
    }
    (out / "soak.json").write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))
    ok = finite and complete and not result.faults and np.ptp(later) <= traces_mb + 10.0
    print("soak:", "passed" if ok else "FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
