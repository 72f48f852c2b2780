"""``asmc-sim``: the paper's experiments on the MuJoCo Sawyer.

    asmc-sim list [sweeps]
    asmc-sim show NAME                      # the scenario as resolved (JSON)
    asmc-sim run NAME [--out DIR] [--set KEY=VALUE ...] [--raw] [--no-record] [--video]
    asmc-sim report RUN.mcap [--json] [--plot [--plot-dir DIR]]
    asmc-sim sweep NAME [--grid KEY=V1,V2 ...] [--random KEY=LO:HI --samples N] [--seeds N]
                        [--set KEY=VALUE ...] [--jobs N | --ray [ADDRESS]] [--out DIR]
                        [--record none|faulted|all] [--plot METRIC ...]
    asmc-sim reproduce [--jobs N | --ray [ADDRESS]] [--out DIR] [--docs DIR] [--no-studies]
    asmc-sim layout [-o FILE]               # the Foxglove layout for these logs
    asmc-sim render RUN.mcap [-o RUN.mp4] [--fps 30] [--size 640x480] [--from T] [--to T]

``run`` writes ``DIR/NAME.mcap`` (open it in Foxglove), the metrics as
``DIR/NAME.json`` and the Foxglove layout as ``DIR/NAME.layout.json``
(:mod:`asmc.sim.layout`) beside it, and prints a summary. Exit status: 0 on a run
without faults, 1 if the controller faulted (the arm was stopped), 2 on bad
input (unknown scenario, key or value; the message names it).

``sweep`` runs a scenario (or a sweep file, see :mod:`asmc.sim.sweep`) over
a grid, random draws and seeds into ``DIR/results.csv`` and a figure
``DIR/sweep.png``; exit status 0 when every run finished (faulted or not),
1 if a run raised, 2 on bad input, 130 on Ctrl-C (the finished runs are
kept: run it again to resume).

``reproduce`` runs the paper's scenarios and studies (:mod:`asmc.sim.reproduce`)
into ``DIR`` (default ``reproduce``), draws the paper's figures and writes
``DOCS/results.md`` (default ``docs``); exit status 0, 1 if a run raised, 130
on Ctrl-C (run it again to resume).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from asmc.sim.metrics import metrics, summary
from asmc.sim.scenario import Scenario, ScenarioError, names, parse_value


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="asmc-sim", description="The paper's experiments on the MuJoCo Sawyer.")
    sub = parser.add_subparsers(dest="command", required=True)
    listing = sub.add_parser("list", help="the shipped scenarios (or sweeps)")
    listing.add_argument("what", nargs="?", choices=("scenarios", "sweeps"), default="scenarios")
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
    run.add_argument("--video", action="store_true", help="also render the log to NAME.mp4 (asmc-sim render)")
    _video_options(run)
    _sweep_parser(sub)
    repro = sub.add_parser("reproduce", help="the paper's claims: every scenario and study, figures, results page")
    _backend_options(repro)
    repro.add_argument("--out", default="reproduce", help="directory for the logs and tables (default: reproduce)")
    repro.add_argument("--docs", default="docs", help="where results.md and its figures go (default: docs)")
    repro.add_argument("--no-studies", action="store_true", help="only the paper's scenarios (≈ 3 min on 2 cores)")
    repro.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a key in every run")
    repro.add_argument("--quiet", action="store_true", help="no progress bars")
    ren = sub.add_parser("render", help="a video of a recorded run (H.264; needs the render extra)")
    ren.add_argument("mcap", help="a run's MCAP log")
    ren.add_argument("-o", "--out", default=None, help="the video (default: beside the log, .mp4)")
    _video_options(ren)
    ren.add_argument("--from", dest="start", type=float, default=None, metavar="T", help="start, s of log time")
    ren.add_argument("--to", dest="end", type=float, default=None, metavar="T", help="end, s of log time")
    lay = sub.add_parser("layout", help="write the Foxglove layout for the recorded runs")
    lay.add_argument("-o", "--out", default="asmc.layout.json", help="the file (default: asmc.layout.json)")
    cal = sub.add_parser(
        "calibrate",
        help="calibrate the tool (mass, centre of mass, sensor bias) from static poses; estimate against truth",
    )
    cal.add_argument("--robot", default="sawyer", help="the arm (default: sawyer; see asmc.sim.arms)")
    cal.add_argument("--noise", type=float, default=0.0, help="sensor noise, N and N·m per physics step (default 0)")
    cal.add_argument("--average", type=float, default=None, metavar="S", help="readings averaged per pose, s")
    cal.add_argument("--seed", type=int, default=0, help="seed of the noise (default 0)")
    serve = sub.add_parser("serve", help="a scenario's scene in real time as a robot (ROS 2: needs the ros extra)")
    serve.add_argument("scenario", help="a scenario name or TOML file")
    serve.add_argument("--ros", action="store_true", required=True, help="as a ROS 2 robot (asmc.ros.robot)")
    serve.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a scenario key")
    serve.add_argument("--duration", type=float, default=0.0, help="seconds to run (default 0: until stopped)")
    serve.add_argument("--rate", type=float, default=250.0, help="joint states and wrench per second (default 250)")
    report = sub.add_parser("report", help="metrics of a recorded run")
    report.add_argument("mcap", help="a run's MCAP log")
    report.add_argument("--json", action="store_true", help="print the metrics as JSON")
    report.add_argument(
        "--plot", action="store_true", help="also draw the run's figures (forces, σ and φ, gains, path, joints, |β|)"
    )
    report.add_argument("--plot-dir", metavar="DIR", help="where the figures go (default: beside the log)")
    args = parser.parse_args(argv)
    try:
        if args.command == "list":
            return _list() if args.what == "scenarios" else _list_sweeps()
        if args.command == "show":
            s = Scenario.load(args.name, _overrides(args.set))
            resolved = {
                "controller_config": s.controller_config().to_dict(),
                "scene_config": _jsonable(s.scene_config()),
                "loop_config": s.resolve().loop.keys(),
            }
            print(json.dumps({"name": s.name, **s.to_dict(), "resolved": resolved}, indent=2))
            return 0
        if args.command == "run":
            return _run(args)
        if args.command == "sweep":
            return _sweep(args)
        if args.command == "reproduce":
            return _reproduce(args)
        if args.command == "render":
            return _render(args.mcap, args.out, args.fps, args.size, args.start, args.end)
        if args.command == "calibrate":
            return _calibrate(args)
        if args.command == "serve":
            return _serve(args)
        if args.command == "layout":
            from asmc.sim.layout import write

            print(f"layout: {write(args.out)} (Foxglove: Layouts → Import from file)")
            return 0
        return _report(args.mcap, args.json, args.plot_dir if args.plot else None, args.plot)
    except ScenarioError as e:
        print(f"asmc-sim: {e}", file=sys.stderr)
        return 2


def _serve(args: argparse.Namespace) -> int:
    s = Scenario.load(args.scenario, _overrides(args.set))
    try:
        import rclpy  # noqa: F401

        from asmc.ros.robot import serve
    except ImportError as e:  # rclpy missing
        print(f"asmc-sim: serve --ros needs ROS 2 (pip install 'asmc[ros]'): {e}", file=sys.stderr)
        return 2
    return serve(
        s, args.duration, ready=lambda: print(f"serving {s.name} as a ROS 2 robot", flush=True), rate=args.rate
    )


def _calibrate(args: argparse.Namespace) -> int:
    from asmc.sim import arms
    from asmc.sim.calibrate import AVERAGE, GOALS, calibrate

    if args.robot not in arms.names():
        print(f"asmc-sim: unknown robot {args.robot!r}; one of {', '.join(arms.names())}", file=sys.stderr)
        return 2
    result = calibrate(args.robot, noise=args.noise, seed=args.seed, average=args.average or AVERAGE)
    print(f"tool calibration on the simulated {args.robot}:")
    print(result.table())
    ok = result.within_goals()
    goals = (
        f"mass {100 * GOALS['mass']:g} %, centre of mass {1e3 * GOALS['com']:g} mm, force bias {GOALS['bias_force']} N"
    )
    print(("within" if ok else "NOT within") + f" the goals ({goals})")
    return 0 if ok else 1


def _video_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--fps", type=float, default=30.0, help="frames per second of video (default 30)")
    p.add_argument("--size", default="640x480", help="WIDTHxHEIGHT in pixels (default 640x480)")


def _render(log: str, out: str | None, fps: float, size: str, start: float | None, end: float | None) -> int:
    from asmc.sim.render import RenderError, parse_size, render

    try:
        done = render(log, out or Path(log).with_suffix(".mp4"), fps=fps, size=parse_size(size), start=start, end=end)
    except RenderError as e:
        print(f"asmc-sim: {e}", file=sys.stderr)
        return 2
    print(
        f"video: {done['video']} ({done['frames']} frames, {done['duration']:.1f} s at {done['fps']:g} fps,"
        f" {done['size'][0]}x{done['size'][1]}; rendered at {done['frames_per_second']:.0f} frames/s)"
    )
    return 0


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
        rows.append((name, s.paper, s.controller, s.robot, f"{s.duration:g} s", s.description))
    width = [max(len(r[i]) for r in rows) for i in range(5)]
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r[:5], width, strict=True)) + "  " + r[5])
    return 0


def _list_sweeps() -> int:
    from asmc.sim.sweep import SWEEPS, Sweep

    rows = []
    for path in sorted(SWEEPS.glob("*.toml"), key=lambda p: p.stem):
        sw = Sweep.load(path)
        rows.append((path.stem, sw.scenario, f"{len(sw.points()) * sw.seeds} runs", sw.description))
    width = [max(len(r[i]) for r in rows) for i in range(3)]
    for r in rows:
        print("  ".join(c.ljust(w) for c, w in zip(r[:3], width, strict=True)) + "  " + r[3])
    return 0


class _Progress:
    """A progress bar over a run's simulated time (only on a terminal)."""

    def __init__(self, label: str, duration: float, enabled: bool):
        from tqdm import tqdm

        self.bar = tqdm(
            total=duration,
            desc=label,
            unit="s sim",
            disable=None if enabled else True,
            bar_format="{desc} {percentage:3.0f}% |{bar}| {n:.1f}/{total:g} s sim [{elapsed}<{remaining}]",
        )

    def __call__(self, fraction: float) -> None:
        self.bar.update(fraction * self.bar.total - self.bar.n)

    def close(self) -> None:
        self.bar.close()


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
        print(f"  log: {mcap}  (open in Foxglove with {mcap.with_suffix('.layout.json')})")
    print(f"  metrics: {metrics_path}")
    if args.video:
        if mcap is None:
            print("asmc-sim: --video needs the log (not --no-record)", file=sys.stderr)
            return 2
        status = _render(str(mcap), None, args.fps, args.size, None, None)
        if status:
            return status
    return 1 if result.faults else 0


def _sweep_parser(sub: Any) -> None:
    p = sub.add_parser(
        "sweep",
        help="run a scenario over a grid of settings, random draws and seeds",
        description="Run a scenario (or a sweep file) over a grid, random draws and seeds, on local worker "
        "processes or Ray; one table row per run. Keys are those of --set; list elements as KEY[i].",
    )
    p.add_argument("name", help="a scenario or sweep name, a scenario file or a sweep file (.toml)")
    p.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="KEY=VALUES",
        help="values to run: KEY=V1,V2,… (TOML values), KEY=LO:HI:N or KEY=LO:HI:N:log; every combination",
    )
    p.add_argument(
        "--random", action="append", default=[], metavar="KEY=LO:HI", help="draw KEY uniformly (KEY=LO:HI:log)"
    )
    p.add_argument("--samples", type=int, default=None, metavar="N", help="random draws (with --random)")
    p.add_argument("--draw-seed", type=int, default=None, metavar="N", help="seed of the random draws (default 0)")
    p.add_argument("--seeds", type=int, default=None, metavar="N", help="run each point with N seeds (default 1)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a key in every run")
    _backend_options(p)
    p.add_argument("--out", default=None, help="directory for the table, figure and runs (default: sweeps/NAME)")
    p.add_argument("--record", choices=("none", "faulted", "all"), default=None, help="keep runs' MCAP logs")
    p.add_argument("--plot", action="append", default=None, metavar="METRIC", help="a metric for the figure")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def _backend_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("--jobs", type=int, default=None, metavar="N", help="worker processes (default: the cores)")
    p.add_argument(
        "--ray",
        nargs="?",
        const=True,
        default=False,
        metavar="ADDRESS",
        help="run on Ray: a local Ray without ADDRESS, else a cluster (auto, ray://HOST:10001)",
    )


def _reproduce(args: argparse.Namespace) -> int:
    from asmc.sim.reproduce import reproduce

    try:
        res = reproduce(
            args.out,
            args.docs,
            jobs=args.jobs,
            ray=args.ray,
            studies=not args.no_studies,
            overrides=_overrides(args.set),
            progress=not args.quiet,
        )
    except KeyboardInterrupt:
        print(f"asmc-sim: interrupted; the finished runs are in {args.out} (run it again to resume)", file=sys.stderr)
        return 130
    if res.raised:
        print("asmc-sim: no results page: " + "; ".join(res.raised), file=sys.stderr)
        return 1
    print(f"results: {Path(args.docs) / 'results.md'}")
    for part, seconds in res.times.items():
        print(f"  {part}: {seconds:.0f} s")
    return 0


def _sweep(args: argparse.Namespace) -> int:
    from asmc.sim.sweep import Sweep, parse_grid, parse_random, sweep

    spec = Sweep.load(args.name)
    grid = dict(parse_grid(g) for g in args.grid)
    draws = dict(parse_random(r) for r in args.random)
    try:
        table = sweep(
            spec,
            grid=grid,
            random=draws,
            samples=args.samples,
            seeds=args.seeds,
            draw_seed=args.draw_seed,
            overrides=_overrides(args.set),
            record=args.record,
            plot=args.plot,
            out=args.out,
            jobs=args.jobs,
            ray=args.ray,
            progress=not args.quiet,
        )
    except KeyboardInterrupt:
        out = args.out or f"sweeps/{spec.name}"
        print(
            f"asmc-sim: interrupted; the finished runs are in {out} (run the same command to resume)", file=sys.stderr
        )
        return 130
    info = table.attrs["sweep"]
    out = Path(info["out"])
    faulted, raised = int(table["faulted"].sum()), int((table["error"] != "").sum())
    print(
        f"{info['name']}: {len(table)} runs ({faulted} faulted, {raised} raised), varied: {', '.join(info['varied'])}"
    )
    for _, row in table[table["error"] != ""].iterrows():
        print(f"  run {row['run']} raised: {row['error']}")
    print(f"  table: {out / 'results.csv'}")
    print(f"  figure: {out / 'sweep.png'}")
    return 1 if raised else 0


def _report(path: str, as_json: bool, plot_dir: str | None = None, plot: bool = False) -> int:
    from asmc.sim.logs import LogError, read

    try:
        traces, limits, meta = read(path)
    except LogError as e:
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
    if plot and len(traces.t):
        from asmc.sim.figures import Run, run_figures

        loaded = Run(traces, limits, meta.get("scenario") or Path(path).stem, meta)
        for written in run_figures(path, plot_dir, run=loaded):
            print(f"  figure: {written}", file=sys.stderr if as_json else sys.stdout)
    elif plot:
        print("asmc-sim: the run has no control ticks to draw", file=sys.stderr)
    return 1 if traces.faults else 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
