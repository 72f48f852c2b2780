"""A closed-loop run of a scenario: the controller at its period, the physics
and the sensor at the physics rate, the scene's events, optional MCAP
recording, and the run's metrics.

Deterministic: the same scenario (and seed) gives the same traces and the
same log, whatever the machine's speed (log time is simulation time), on
one machine; another CPU's BLAS kernel may move the last bits
(:mod:`asmc.sim.numerics`, named in each log's metadata).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

import asmc
from asmc.sim.faults import Sensor as FaultySensor
from asmc.sim.layout import write as write_layout
from asmc.sim.loop import Loop
from asmc.sim.measures import tool_tilt
from asmc.sim.metrics import ROWS, WORK, Limits, Traces, metrics
from asmc.sim.numerics import provenance
from asmc.sim.scenario import Resolved, Scenario
from asmc.sim.scene import Scene
from asmc.sim.sensor import ForceTorqueSensor, pipeline_for

#: Physics steps before the first tick, the controller not yet running: the
#: contact settles from the scene's preload.
SETTLE_STEPS = 50
#: The tare before a run (:func:`_tared_driver`): how far the plate is
#: lowered, m, the ticks the arm gets to come to rest, the ticks read.
TARE_CLEARANCE = 0.1
TARE_SETTLE_TICKS = 15
TARE_TICKS = 25
#: The scene's step times count from the start of each block of this many
#: ticks (block start + k · timestep: how they are rounded).
TIME_BLOCK_TICKS = 250
#: Ticks of mocap controls, springs and reference computed at once (whole
#: time blocks).
CHUNK_TICKS = 10 * TIME_BLOCK_TICKS
#: Ticks between two `/scene` messages.
SCENE_EVERY = 5


def circle(t: float | np.ndarray, p0: np.ndarray, radius: float = 0.08, period: float = 10.0) -> np.ndarray:
    """The paper's path: a circle of `radius` (m) in the base xy plane,
    `period` (s) per turn, starting at the pose `p0` (its centre `radius`
    behind p0 along −x); z, α, β, γ held at p0's. At an array of times,
    one row per time (each the same floats as at that time alone)."""
    a = 2 * np.pi * np.asarray(t, dtype=float) / period
    p = np.array(np.broadcast_to(p0, a.shape + p0.shape))
    p[..., 0] += radius * (np.cos(a) - 1.0)
    p[..., 1] += radius * np.sin(a)
    return p


def reference_path(spec: dict[str, Any], p0: np.ndarray) -> Callable[[Any], np.ndarray]:
    """The scenario's `[reference]` as a function of time: at a time the
    pose (6,), at an array of times one pose per row."""
    start = float(spec["start"])
    if spec["path"] == "hold":
        return lambda t: p0 if np.ndim(t) == 0 else np.array(np.broadcast_to(p0, np.shape(t) + p0.shape))
    if spec["path"] == "line":
        v = np.array([*map(float, spec["velocity"]), 0.0, 0.0, 0.0, 0.0])
        return lambda t: p0 + v * np.maximum(np.asarray(t, dtype=float) - start, 0.0)[..., None]
    radius, period = float(spec["radius"]), float(spec["period"])
    return lambda t: circle(np.maximum(np.asarray(t, dtype=float) - start, 0.0), p0, radius, period)


@dataclass
class Result:
    """What a run produced."""

    scenario: Scenario
    traces: Traces
    limits: Limits
    wall_time: float
    #: The MCAP log and the metrics JSON beside it, if recorded.
    mcap: Path | None = None
    metrics_path: Path | None = None
    #: Sliding friction per contact geom, as MuJoCo will combine them.
    friction: dict[str, float] = field(default_factory=dict)

    @property
    def faults(self) -> list[str]:
        return self.traces.faults

    def metrics(self) -> dict[str, Any]:
        m = metrics(self.traces, self.limits)
        m["wall_time"] = self.wall_time
        m["real_time_factor"] = m.get("duration", 0.0) / self.wall_time if self.wall_time > 0 else 0.0
        m["scenario"] = self.scenario.name
        m["controller"] = self.scenario.controller
        m["friction"] = self.friction
        return m


def limits_of(scenario: Scenario, ctl: asmc.Asmc | asmc.Admittance) -> Limits:
    """The forces the run holds the contact to (the controller's own)."""
    t = ctl.force_targets
    return Limits(fz_ref=t["fz_ref"], fx_max=t["fx_max"], fy_max=t["fy_max"], settle=scenario.settle)


def run(
    scenario: Scenario | str = "circle",
    *,
    record: str | Path | None = None,
    record_raw: bool = False,
    progress: Callable[[float], None] | None = None,
) -> Result:
    """Run `scenario` (a :class:`Scenario` or a name for
    :meth:`Scenario.load`). With `record`, the run goes to that MCAP file
    (with `/tf`, `/scene`, `/asmc/targets`, events and faults on `/log`;
    with `record_raw` also every physics step's raw sensor reading), its
    metrics to the same path with ``.json`` and the Foxglove layout
    (:mod:`asmc.sim.layout`) with ``.layout.json``. `progress(fraction)` is
    called about a hundred times. A controller fault stops the run and is
    listed in `faults`."""
    s = scenario if isinstance(scenario, Scenario) else Scenario.load(scenario)
    parts = s.resolve()
    cfg, ts = parts.config, parts.ts
    scene, timeline = s.build()
    sensor = ForceTorqueSensor.from_config(scene, parts.sensor, seed=s.seed)
    chain = scene.arm.chain()
    ctl = parts.controller.build(chain, cfg)
    steps = round(ts / scene.config.timestep)  # a whole number: Scenario.validate checks it
    limits = limits_of(s, ctl)
    ticks = round(s.duration / ts)

    sd = np.empty((steps, scene.model.nsensordata))
    raw = np.empty((steps, 6)) if record_raw else None
    # The controller side reads the raw sensor through the pipeline of the
    # sensor's mount and tool (what a calibration gives: `asmc-sim
    # calibrate`), its bias tared first, out of contact.
    # (The driver is made from a loop of the run's settings; the run's own
    # loop starts after the settle, from its first reading.)
    loop0 = Loop(scene, steps, np.zeros(6), parts.loop)
    driver = _tared_driver(scene, sensor, ctl, loop0, timeline, parts.sensor.compensate)
    # Settle: the contact finds its rest with the servos holding home.
    scene.set_plate_stiffness(*(float(k) for k in timeline.stiffness(0.0)))
    settle_rows = timeline.controls(-SETTLE_STEPS * scene.config.timestep, SETTLE_STEPS)
    scene.advance(np.zeros(scene.dof), settle_rows, np.empty((SETTLE_STEPS, scene.model.nsensordata)))
    w = sensor.update()
    first_truth = sensor.raw()
    p0 = chain.kinematics(scene.q).pose_vector
    reference = reference_path(s.reference, p0)
    loop = Loop(scene, steps, w, parts.loop)
    tr = Traces(
        t=ts * np.arange(ticks),
        wrench=np.zeros((ticks, 6)),
        pose=np.zeros((ticks, 6)),
        reference=np.zeros((ticks, 6)),
        weights=np.zeros((ticks, len(ROWS))),
        gains=np.zeros((ticks, len(ROWS))),
        sigma=np.zeros((ticks, len(ROWS))),
        phi=np.zeros((ticks, len(ROWS))),
        active=np.zeros((ticks, len(ROWS)), dtype=bool),
        command=(commands := np.zeros((ticks, scene.dof))),
        true_wrench=(truth := np.zeros((ticks, 6))),
        contact=np.zeros(ticks, dtype=bool),
        work=np.zeros((ticks, len(WORK))),
    )
    table = asmc.DiagnosticsTable(max(ticks, 1))  # each tick's diagnostics, into `tr` after the run
    normals = np.zeros((ticks, 3))  # the plate's normal at each tick, for `Traces.tilt`
    faulty = FaultySensor(list(parts.faults))
    has_faults = bool(faulty)
    if ticks:
        truth[0] = first_truth
    rec = None
    mcap_path = Path(record) if record is not None else None
    if mcap_path is not None:
        mcap_path.parent.mkdir(parents=True, exist_ok=True)
        meta = metadata_of(s, cfg, limits) | {"friction_json": json.dumps(scene.contact_friction())}
        rec = asmc.Recorder(str(mcap_path), meta, chain=chain)
    events = _events(s, parts)
    next_event = events[0][0] if events else np.inf
    boxes = _boxes(scene)
    targets = (limits.fz_ref, limits.fx_max, limits.fy_max)
    springs = None  # the plate's stiffness last set
    plate_normal = scene.plate_normal_view()
    done = 0
    every = max(ticks // 100, 1)
    start = time.perf_counter()
    try:
        for tick in range(ticks):
            t = tick * ts
            if tick % CHUNK_TICKS == 0:
                n = min(CHUNK_TICKS, ticks - tick)
                rows = timeline.controls_at(block_times(tick, n, ts, steps, scene.config.timestep))
                normal, tilt = timeline.stiffness(block_times(tick, n, ts, 1, ts))
                stiffness = list(zip(normal.tolist(), tilt.tolist(), strict=True))  # each tick's (normal, tilt)
                chunk = tr.reference[tick : tick + n]
                chunk[:] = reference(ts * np.arange(tick, tick + n))
            if timeline.varies_stiffness and (now := stiffness[tick % CHUNK_TICKS]) != springs:
                scene.set_plate_stiffness(*now)
                springs = now
            q, qd = loop.state()
            p_ref = chunk[tick % CHUNK_TICKS]
            if has_faults:
                w = faulty.read(t, w)  # what the controller reads (the physics is untouched)
            command, diag = loop.drive(driver, q, qd, w, p_ref)
            if diag is None:  # a refused tick (a NaN input among them): the arm stops
                e = driver.stop_reason
                tr.faults.append(f"t = {t:.2f} s: {e}")
                if rec:
                    rec.log(t, "error", f"fault, arm stopped: {e}")
                break
            if rec:
                rec.record(t, diag, command)
                while t >= next_event:
                    rec.log(t, "info", events.pop(0)[1])
                    next_event = events[0][0] if events else np.inf
                if tick % SCENE_EVERY == 0:
                    rec.scene(t, boxes())
                    rec.targets(t, *targets)
            table.push(diag)  # the wrench (what the controller read: the pipeline's), pose, σ, φ, …
            commands[tick] = command
            normals[tick] = plate_normal  # the tilt is computed once, after the run
            done = tick + 1
            k = (tick % CHUNK_TICKS) * steps
            w = loop.advance(command, rows[k : k + steps], sd, sensor, raw)
            if tick + 1 < ticks:
                sensor.convert(sd[-1], out=truth[tick + 1])
            if rec and raw is not None:
                rec.raw_wrenches(t + scene.config.timestep, scene.config.timestep, raw)
            if progress and (tick + 1) % every == 0:
                progress((tick + 1) / ticks)
    except BaseException as e:  # Ctrl-C, a bug: the log says why it ends here
        if rec:
            rec.log(done * ts, "error", f"run aborted: {type(e).__name__}: {e}")
        raise
    finally:
        wall = time.perf_counter() - start
        if rec:
            rec.close()
        scene.close()
    _fill(tr, table)
    tr = tr.first(done)
    tr.tilt = tool_tilt(tr.pose, normals[:done])
    result = Result(s, tr, limits, wall, mcap=mcap_path, friction=scene.contact_friction())
    if mcap_path is not None:
        result.metrics_path = mcap_path.with_suffix(".json")
        result.metrics_path.write_text(json.dumps(result.metrics(), indent=2) + "\n")
        write_layout(mcap_path.with_suffix(".layout.json"))
    return result


def block_times(first: int, ticks: int, ts: float, per_tick: int, dt: float) -> np.ndarray:
    """The times of `per_tick` steps of `dt` s in each of `ticks` ticks
    (period `ts`) from tick `first` (a multiple of
    :data:`TIME_BLOCK_TICKS`), each counted from the start of its time
    block: ``block start + k dt``."""
    blocks = [
        start * ts + dt * np.arange(min(TIME_BLOCK_TICKS, first + ticks - start) * per_tick)
        for start in range(first, first + ticks, TIME_BLOCK_TICKS)
    ]
    return np.concatenate(blocks)


def _fill(tr: Traces, table: asmc.DiagnosticsTable) -> None:
    """The rows of `tr` that come from the controller's diagnostics, from
    the ticks `table` kept."""
    n, cols = len(table), table.columns()
    cols["work"] = cols.pop("active_work")  # the traces' name for it
    for name, column in cols.items():
        getattr(tr, name)[:n] = column


def _tared_driver(
    scene: Scene,
    sensor: ForceTorqueSensor,
    ctl: asmc.Asmc | asmc.Admittance,
    loop: Loop,
    timeline: Any,
    compensate: bool = True,
) -> asmc.Driver:
    """The run's :class:`asmc.Driver` (`loop`'s, with the pipeline of the
    scene's sensor, :func:`asmc.sim.sensor.pipeline_for`), its sensor tared
    as an operator would before the approach: the plate lowered
    :data:`TARE_CLEARANCE` out of reach, the servos holding home,
    :data:`TARE_SETTLE_TICKS` ticks to let the arm come to rest, then
    :data:`TARE_TICKS` ticks of readings. The scene is then put back as
    built (:meth:`Scene.reset`: the run starts exactly as without the tare);
    the sensor's clock (its drift) runs on. Without `compensate`
    (``sensor.compensate = false``) no pipeline and no tare: the raw reading
    goes to the controller as if it were the tool wrench."""
    if not compensate:  # the raw reading taken for the tool wrench
        return loop.driver(ctl, None)
    pipeline = pipeline_for(scene)
    driver = loop.driver(ctl, pipeline)
    driver.tare(TARE_TICKS)
    steps, dt = loop.steps, scene.config.timestep
    ticks = TARE_SETTLE_TICKS + TARE_TICKS
    rows = timeline.controls(-(ticks * steps + SETTLE_STEPS) * dt, ticks * steps)
    rows[:, scene.model.nu + 3 * scene.mocap_ids[0] + 2] -= TARE_CLEARANCE
    sd = np.empty((steps, scene.model.nsensordata))
    q0 = np.array(scene.q)
    hold = scene.arm.chain().kinematics(q0).pose_vector
    for k in range(ticks):
        scene.advance(np.zeros(scene.dof), rows[k * steps : (k + 1) * steps], sd)
        w = sensor.update_block(sd)
        if k >= TARE_SETTLE_TICKS:
            driver.tick(scene.q, scene.qd, w, hold)
    if driver.status != "running":
        raise RuntimeError(f"the tare did not finish: {driver.status} ({driver.stop_reason})")
    scene.reset()
    sensor.filtered = None
    return driver


def metadata_of(s: Scenario, cfg: asmc.AsmcConfig | asmc.AdmittanceConfig, limits: Limits) -> dict[str, str]:
    """A run's MCAP metadata: what `asmc-sim report` and `render` read back."""
    return {
        "scenario": s.name,
        "controller": s.controller,
        "paper": s.paper,
        "description": s.description,
        "seed": str(s.seed),
        "scenario_json": json.dumps(s.to_dict()),
        "config_json": json.dumps(cfg.to_dict()),
        "limits_json": json.dumps(limits.__dict__),
        **provenance(),
    }


def _events(s: Scenario, parts: Resolved) -> list[tuple[float, str]]:
    """`/log` messages for the scenario's keyframes, in time order."""
    out = []
    for key in s.plate:
        values = ", ".join(f"{k} {v:g}" for k, v in key.items() if k != "t")
        out.append((float(key["t"]), f"plate keyframe: {values}"))
    for i, o in enumerate(s.obstacle):
        for key in o.get("path", []):
            values = ", ".join(f"{k} {v:g}" for k, v in key.items() if k != "t")
            out.append((float(key["t"]), f"obstacle {i} keyframe: {values}"))
    for f in parts.faults:
        out.append((f.start, f.describe()))
    return sorted(out, key=lambda e: e[0])


_PLATE_RGBA = (0.6, 0.7, 0.9, 0.6)
_OBSTACLE_RGBA = (0.9, 0.5, 0.2, 0.8)


def _boxes(
    scene: Scene,
) -> Callable[[], list[tuple[str, np.ndarray, np.ndarray, np.ndarray, tuple[float, float, float, float]]]]:
    """A function giving the `/scene` boxes now: the plate and the
    obstacles that are in (their geoms looked up once)."""
    m, d = scene.model, scene.data
    geoms = [
        (name, m.geom(name).id, rgba)
        for name, rgba in (
            ("plate", _PLATE_RGBA),
            *((f"obstacle{i}", _OBSTACLE_RGBA) for i in range(len(scene.config.obstacles))),
        )
    ]
    # Views of each geom's pose in MuJoCo's data, made once (they follow the physics).
    views = [(name, d.geom_xpos[g], d.geom_xmat[g].reshape(3, 3), 2 * m.geom_size[g], rgba) for name, g, rgba in geoms]

    def boxes() -> list[tuple[str, np.ndarray, np.ndarray, np.ndarray, tuple[float, float, float, float]]]:
        return [box for box in views if not box[1][2] < -1.0]  # those not parked

    return boxes
