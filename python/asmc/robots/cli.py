"""``asmc-robot``: a scenario's controller and reference on a real arm.

    asmc-robot franka HOST SCENARIO [--set KEY=VALUE …] [--duration S] [--record FILE]
                                    [--wrench virtual|estimated] [--sim]

``franka``: a Franka (FR3, Panda) at ``HOST`` through libfranka
(:mod:`asmc.robots.franka`), pressing on a virtual plate
(:mod:`asmc.robots.virtual`, the default) or on what it touches, read
from the arm's own estimate ``O_F_ext_hat_K`` (``--wrench estimated``). The
scenario must be a Panda's (``robot = "panda"``: ``circle-panda``,
``obstacle-mid-panda``). ``--sim`` starts franka-sim on 127.0.0.1 (its
environment made on first use: :func:`asmc.robots.franka_sim.env_dir`) and
stops it afterwards; HOST is then 127.0.0.1. ``--record`` writes the run's
MCAP log with the simulation's topics (``asmc-sim report FILE`` reads it).
Exit status: 0 done, 1 stopped (the reason printed), 2 bad input.
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

import numpy as np

import asmc
from asmc.robots.franka import WRENCH_SOURCES


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="asmc-robot", description="A scenario's controller on a real arm.")
    sub = parser.add_subparsers(dest="robot", required=True)
    fr = sub.add_parser("franka", help="a Franka (FR3, Panda) through libfranka, joint velocities at 1 kHz")
    fr.add_argument("host", help="the robot's address (with --sim: 127.0.0.1)")
    fr.add_argument("scenario", help="a Panda scenario (asmc-sim list), e.g. circle-panda")
    fr.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="override a scenario key")
    fr.add_argument("--duration", type=float, default=None, help="seconds of control (default: the scenario's)")
    fr.add_argument("--record", default=None, metavar="FILE", help="write the run's MCAP log")
    fr.add_argument(
        "--wrench",
        choices=WRENCH_SOURCES,
        default="virtual",
        help="the wrench: a virtual plate (default) or the robot's estimate O_F_ext_hat_K",
    )
    fr.add_argument("--plate-gap", type=float, default=0.005, help="the virtual plate below the tool at home, m")
    fr.add_argument("--sim", action="store_true", help="start franka-sim on 127.0.0.1 for the run")
    args = parser.parse_args(argv)
    return _franka(args)


def _franka(args: argparse.Namespace) -> int:
    from asmc.robots import franka, franka_sim
    from asmc.robots.franka_sim import FrankaSim, FrankaSimError
    from asmc.sim.cli import _overrides
    from asmc.sim.runner import limits_of, metadata_of, reference_path
    from asmc.sim.scenario import Scenario, ScenarioError

    try:
        s = Scenario.load(args.scenario, _overrides(args.set))
    except ScenarioError as e:
        print(f"asmc-robot: {e}", file=sys.stderr)
        return 2
    if s.robot != "panda":
        print(f"asmc-robot: {s.name} is a {s.robot} scenario; a Franka runs a Panda's (circle-panda)", file=sys.stderr)
        return 2
    cfg = s.controller_config()
    chain = s.build()[0].arm.chain()
    ctl = s.resolve().controller.build(chain, cfg)
    duration = args.duration if args.duration is not None else s.duration
    paths: dict[str, object] = {}

    def reference(t: float, p0: np.ndarray) -> np.ndarray:
        if "path" not in paths:
            paths["path"] = reference_path(s.reference, p0)
        return paths["path"](t)  # type: ignore[operator]

    recorder = None
    if args.record:
        Path(args.record).parent.mkdir(parents=True, exist_ok=True)
        meta = metadata_of(s, cfg, limits_of(s, ctl)) | {"robot_host": args.host, "robot": "franka"}
        recorder = asmc.Recorder(str(args.record), meta, chain=chain)
    host = "127.0.0.1" if args.sim else args.host
    try:
        with FrankaSim() if args.sim else contextlib.nullcontext():
            run = franka.run(
                host,
                ctl,
                chain,
                reference,
                duration,
                plate_gap=args.plate_gap,
                realtime=not args.sim,
                recorder=recorder,
                setup=franka.Setup.for_controller(ctl, flange=franka_sim.FLANGE if args.sim else "panda_link8"),
                wrench=args.wrench,
            )
    except (franka.FrankaError, FrankaSimError) as e:
        print(f"asmc-robot: {e}", file=sys.stderr)
        if recorder is not None:
            recorder.log(0.0, "error", str(e))
            recorder.close()
        return 1
    if recorder is not None:
        if run.stop:
            recorder.log(run.t[-1] if run.t else 0.0, "error", f"stopped: {run.stop}")
        recorder.close()
    compute = np.array(run.compute) * 1e6
    fz = run.fz_error_rms(ctl.force_targets["fz_ref"], since=min(5.0, duration / 2))
    print(
        f"{run.cycles} cycles ({run.late} late, {run.lost} lost); {len(run.t)} controller ticks; "
        f"Fz error RMS {fz:.2f} N in contact; cycle (readOnce to writeOnce) p50 {np.percentile(compute, 50):.0f} µs, "
        f"p99 {np.percentile(compute, 99):.0f} µs, max {compute.max():.0f} µs of 1000"
        if len(compute)
        else f"{run.cycles} cycles"
    )
    if run.stop:
        print(f"asmc-robot: stopped: {run.stop}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
