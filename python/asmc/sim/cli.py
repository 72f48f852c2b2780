"""``asmc-sim``: the paper's experiments on the MuJoCo Sawyer.

    asmc-sim list
    asmc-sim show NAME                      # the scenario as resolved (JSON)
    asmc-sim run NAME [--out DIR] [--set KEY=VALUE ...] [--raw] [--no-record]
    asmc-sim report RUN.mcap [--json]

``run`` writes ``DIR/NAME.mcap`` (open it in Foxglove) and the metrics as
``DIR/NAME.json`` beside it, and prints a summary. Exit status: 0 on a run
without faults, 1 if the controller faulted (the arm was stopped), 2 on bad
input (unknown scenario, key or value; the message names it).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import Any

from asmc.sim.metrics import metrics, summary
from asmc.sim.scenario import Scenario, ScenarioError, names, parse_value


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="asmc-sim", description="The paper's experiments on the MuJoCo Sawyer.")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="the shipped scenarios")
    show = sub.add_parser("show", help="a scenario as resolved, with its overrides and the full configs (JSON)")
    show.add_argument("name", help="a scenario name or a .toml file")
    show.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a key")
    run = sub.add_parser("run", help="run a scenario")
    run.add_argument("name", help="a scenario name (asmc-sim list) or a .toml file")
    run.add_argument("--out", default="runs", help="directory for NAME.mcap and NAME.json (default: runs)")
    run.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a key: duration=10, scene.friction=0.5, config.tracking.kv=4, sensor.noise=0.05",
    )
    run.add_argument("--raw", action="store_true", help="also record every physics step's raw sensor reading")
    run.add_argument("--no-record", action="store_true", help="do not write an MCAP log (metrics JSON still written)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    report = sub.add_parser("report", help="metrics of a recorded run")
    report.add_argument("mcap", help="a run's MCAP log")
    report.add_argument("--json", action="store_true", help="print the metrics as JSON")
    args = parser.parse_args(argv)
    try:
        if args.command == "list":
            return _list()
        if args.command == "show":
            s = Scenario.load(args.name, _overrides(args.set))
            resolved = {
                "controller_config": s.controller_config().to_dict(),
                "scene_config": _jsonable(s.scene_config()),
            }
            print(json.dumps({"name": s.name, **s.to_dict(), "resolved": resolved}, indent=2))
            return 0
        if args.command == "run":
            return _run(args)
        return _report(args.mcap, args.json)
    except ScenarioError as e:
        print(f"asmc-sim: {e}", file=sys.stderr)
        return 2


def _jsonable(config: Any) -> dict[str, Any]:
    """A dataclass as plain JSON values (tuples as lists)."""
    import dataclasses

    return json.loads(json.dumps(dataclasses.asdict(config), default=float))


def _overrides(pairs: list[str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise ScenarioError(f"--set {pair!r}: expected KEY=VALUE")
        out[key.strip()] = parse_value(value.strip())
    return out


def _list() -> int:
    rows = []
    for name in names():
        s = Scenario.load(name)
        rows.append((name, s.paper, s.controller, f"{s.duration:g} s", s.description))
    width = [max(len(r[i]) for r in rows) for i in range(4)]
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r[:4], width, strict=True)) + "  " + r[4])
    return 0


class _Progress:
    """A one-line progress bar on stderr (only on a terminal)."""

    def __init__(self, label: str, duration: float, enabled: bool):
        self.label, self.duration = label, duration
        self.enabled = enabled and sys.stderr.isatty()
        self.start = time.perf_counter()

    def __call__(self, fraction: float) -> None:
        if not self.enabled:
            return
        done = int(30 * fraction)
        wall = time.perf_counter() - self.start
        sys.stderr.write(
            f"\r{self.label} [{'#' * done}{'.' * (30 - done)}] {100 * fraction:3.0f} %"
            f"  {fraction * self.duration:6.1f} / {self.duration:g} s sim, {wall:5.1f} s wall"
        )
        sys.stderr.flush()

    def close(self) -> None:
        if self.enabled:
            sys.stderr.write("\n")


def _run(args: argparse.Namespace) -> int:
    from asmc.sim.runner import run

    s = Scenario.load(args.name, _overrides(args.set))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    mcap = None if args.no_record else out / f"{s.name}.mcap"
    bar = _Progress(s.name, s.duration, not args.quiet)
    try:
        result = run(s, record=mcap, record_raw=args.raw, progress=bar)
    finally:
        bar.close()
    m = result.metrics()
    metrics_path = result.metrics_path or out / f"{s.name}.json"
    if result.metrics_path is None:
        metrics_path.write_text(json.dumps(m, indent=2) + "\n")
    title = f"{s.name} ({s.paper}, {s.controller}): {s.description}" if s.paper else s.name
    print(summary(m, title))
    if mcap is not None:
        print(f"  log: {mcap}  (open in Foxglove)")
    print(f"  metrics: {metrics_path}")
    return 1 if result.faults else 0


def _report(path: str, as_json: bool) -> int:
    from asmc.sim.report import ReportError, read

    try:
        traces, limits, meta = read(path)
    except ReportError as e:
        print(f"asmc-sim: {e}", file=sys.stderr)
        return 2
    m = metrics(traces, limits) | {
        "scenario": meta.get("scenario", ""),
        "controller": meta.get("controller", ""),
        "friction": json.loads(meta.get("friction_json", "{}")),
    }
    if as_json:
        print(json.dumps(m, indent=2))
    else:
        name = meta.get("scenario") or Path(path).stem
        print(summary(m, f"{name} ({meta.get('controller', '?')}), from {path}"))
    return 1 if traces.faults else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
