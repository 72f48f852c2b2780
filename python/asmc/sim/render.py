"""Video of a recorded run: the logged joint states (`/joint_states`) and
scene (`/scene`: the plate and the obstacles as they were) replayed in the
run's MuJoCo scene, rendered offscreen on the CPU, with the measured wrench
drawn as an arrow at the tool tip and an overlay (time, Fz against its
reference, |Fx| and |Fy| against their limits, the active inequality rows),
encoded H.264 by the ffmpeg that ``imageio-ffmpeg`` ships.

``asmc-sim render RUN.mcap -o RUN.mp4 [--fps 30] [--size 640x480] [--from T]
[--to T]``; ``asmc-sim run NAME --video`` renders at the end of a run.
Needs the ``render`` extra (``pip install '.[render]'``: imageio-ffmpeg,
pillow).

**Headless.** On Linux without a display MuJoCo is pointed at EGL
(``MUJOCO_GL=egl``, set by :mod:`asmc.sim` unless already set): that renders
on the CPU through Mesa's software rasteriser where there is no GPU. With
a display MuJoCo's default (GLFW) is kept. MuJoCo reads the variable when it
is first imported: a program that imports ``mujoco`` before :mod:`asmc.sim`
must set it itself.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from asmc.sim.logs import LogError, run_metadata
from asmc.sim.scenario import Scenario

#: Arrow length per newton of the measured force, m (15 N: 12 cm, out of the
#: tool above the plate).
ARROW_PER_NEWTON = 0.008


class RenderError(ValueError):
    """A log that cannot be rendered, or a bad option; the message says why."""


@dataclass
class Replay:
    """What a video needs from a log, per control tick."""

    t: np.ndarray
    q: np.ndarray
    wrench: np.ndarray
    active: np.ndarray  # (ticks, 2): inequality rows x, y
    #: `/scene` snapshots: times and {geom name: (position, rotation)}.
    scene_t: np.ndarray
    scene: list[dict[str, tuple[np.ndarray, np.ndarray]]]
    targets: tuple[float, float, float]
    scenario: Scenario


def read(path: str | Path) -> Replay:
    """The replay of a run log written by :func:`asmc.sim.run`."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    p = Path(path)
    if not p.is_file():
        raise LogError(f"{p}: no such file")
    rows: dict[str, list[tuple[float, Any]]] = {"/joint_states": [], "/wrench": [], "/asmc/status": [], "/scene": []}
    targets = None
    try:
        with p.open("rb") as f:
            reader = make_reader(f)
            for _, channel, message in reader.iter_messages(topics=[*rows, "/asmc/targets"], log_time_order=False):
                data = json.loads(message.data)
                if channel.topic == "/asmc/targets":
                    targets = targets or (data["fz_ref"], data["fx_max"], data["fy_max"])
                else:
                    rows[channel.topic].append((message.log_time / 1e9, data))
        meta = run_metadata(p)
    except (McapError, json.JSONDecodeError, OSError) as e:
        raise LogError(f"{p}: not a readable MCAP run log ({e})") from None
    n = min(len(rows["/joint_states"]), len(rows["/wrench"]), len(rows["/asmc/status"]))
    if n == 0 or "scenario_json" not in meta:
        raise RenderError(f"{p}: no control ticks or no scenario in the log: nothing to render")
    scenario = Scenario.from_dict(meta.get("scenario", p.stem), json.loads(meta["scenario_json"]))
    if targets is None:
        limits = json.loads(meta.get("limits_json", "{}"))
        targets = (limits.get("fz_ref", -15.0), limits.get("fx_max", 20.0), limits.get("fy_max", 20.0))
    keys = ("fx", "fy", "fz", "tx", "ty", "tz")
    scene_t, scene = [], []
    for t, msg in rows["/scene"]:
        boxes = {}
        for entity in msg["entities"]:
            pose = entity["cubes"][0]["pose"]
            o = pose["orientation"]
            rot = np.zeros(9)
            mujoco.mju_quat2Mat(rot, np.array([o["w"], o["x"], o["y"], o["z"]]))
            boxes[entity["id"]] = (np.array([pose["position"][k] for k in "xyz"]), rot)
        scene_t.append(t)
        scene.append(boxes)
    return Replay(
        t=np.array([t for t, _ in rows["/joint_states"][:n]]),
        q=np.array([m["position"] for _, m in rows["/joint_states"][:n]]),
        wrench=np.array([[m[k] for k in keys] for _, m in rows["/wrench"][:n]]),
        active=np.array([[m["active"]["x"], m["active"]["y"]] for _, m in rows["/asmc/status"][:n]], dtype=bool),
        scene_t=np.array(scene_t),
        scene=scene,
        targets=(float(targets[0]), float(targets[1]), float(targets[2])),
        scenario=scenario,
    )


def parse_size(text: str) -> tuple[int, int]:
    """``"640x480"`` → (640, 480)."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise RenderError(f"--size: expected WIDTHxHEIGHT, like 640x480, not {text!r}") from None
    if not (16 <= w <= 4096 and 16 <= h <= 4096) or w % 2 or h % 2:
        raise RenderError(f"--size: even sizes from 16 to 4096 pixels, not {text!r}")
    return w, h


def render(
    log: str | Path,
    out: str | Path,
    *,
    fps: float = 30.0,
    size: tuple[int, int] = (640, 480),
    start: float | None = None,
    end: float | None = None,
    progress: Callable[[float], None] | None = None,
) -> dict[str, Any]:
    """Render the run `log` to the H.264 video `out`; returns what was
    written (frames, fps, size, duration, wall time)."""
    import time

    try:
        import imageio_ffmpeg
        from PIL import Image, ImageDraw
    except ImportError as e:
        raise RenderError(f"rendering needs the render extra (pip install 'asmc[render]'): {e}") from None
    if not (0 < fps <= 240):
        raise RenderError(f"--fps: from 0 to 240, not {fps}")
    rp = read(log)
    t0 = rp.t[0] if start is None else max(start, rp.t[0])
    t1 = rp.t[-1] if end is None else min(end, rp.t[-1])
    if t1 < t0:
        raise RenderError(f"--from {start} / --to {end}: the log runs from {rp.t[0]:g} to {rp.t[-1]:g} s")
    times = np.arange(t0, t1 + 1e-9, 1.0 / fps)
    scene, _ = rp.scenario.build()
    m, d = scene.model, scene.data
    width, height = size
    m.vis.global_.offwidth = max(m.vis.global_.offwidth, width)
    m.vis.global_.offheight = max(m.vis.global_.offheight, height)
    m.vis.headlight.ambient[:] = 0.35
    m.vis.headlight.diffuse[:] = 0.6
    try:
        renderer = mujoco.Renderer(m, height, width)
    except Exception as e:  # no OpenGL context: MuJoCo's backend was chosen before asmc.sim set it
        raise RenderError(
            f"no OpenGL context for offscreen rendering ({e}); without a display set MUJOCO_GL=egl"
            " before anything imports mujoco"
        ) from None
    camera = mujoco.MjvCamera()
    camera.type = mujoco.mjtCamera.mjCAMERA_FREE
    camera.distance, camera.azimuth, camera.elevation = 0.75, 135.0, -30.0
    # The force arrow stands 7 cm to the side of the tool tip, in view (at
    # the tip it would point up into the wrist and be hidden).
    a = np.radians(camera.azimuth)
    beside = 0.07 * np.array([np.sin(a), -np.cos(a), 0.0])
    geoms = {name: m.geom(name).id for name in ("plate", *(f"obstacle{i}" for i in range(len(scene.config.obstacles))))}
    tip = scene.ids["tool_tip"]
    fz_ref, fx_max, fy_max = rp.targets
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    writer = imageio_ffmpeg.write_frames(
        str(out), (width, height), fps=fps, codec="libx264", pix_fmt_out="yuv420p", quality=7, macro_block_size=2
    )
    writer.send(None)
    began = time.perf_counter()
    try:
        for i, t in enumerate(times):
            k = min(int(np.searchsorted(rp.t, t, side="right")) - 1, len(rp.t) - 1)
            d.qpos[: scene.dof] = rp.q[max(k, 0)]
            mujoco.mj_kinematics(m, d)
            _place(d, geoms, rp, t)
            camera.lookat[:] = d.site_xpos[tip]
            renderer.update_scene(d, camera)
            w = rp.wrench[max(k, 0)]
            _arrow(renderer.scene, d.site_xpos[tip] + beside, d.site_xmat[tip].reshape(3, 3) @ w[:3])
            frame = Image.fromarray(renderer.render())
            draw = ImageDraw.Draw(frame)
            active = " ".join(r for r, on in zip(("x", "y"), rp.active[max(k, 0)], strict=True) if on) or "none"
            text = (
                f"t {t:6.2f} s   {rp.scenario.name}\n"
                f"Fz {w[2]:6.1f} N (ref {fz_ref:g})\n"
                f"|Fx| {abs(w[0]):5.1f} / {fx_max:g} N   |Fy| {abs(w[1]):5.1f} / {fy_max:g} N\n"
                f"active inequality rows: {active}"
            )
            draw.rectangle((0, 0, width, 62), fill=(0, 0, 0))
            draw.multiline_text((6, 4), text, fill=(255, 255, 255), spacing=2)
            writer.send(np.ascontiguousarray(np.asarray(frame)))
            if progress and (i + 1) % max(len(times) // 100, 1) == 0:
                progress((i + 1) / len(times))
    finally:
        writer.close()
        renderer.close()
        scene.close()
    wall = time.perf_counter() - began
    return {
        "video": str(out),
        "frames": len(times),
        "fps": fps,
        "size": [width, height],
        "duration": len(times) / fps,
        "wall_time": wall,
        "frames_per_second": len(times) / wall if wall > 0 else 0.0,
    }


def _place(d: mujoco.MjData, geoms: dict[str, int], rp: Replay, t: float) -> None:
    """Plate and obstacles where the log's newest `/scene` had them (an
    obstacle not in it was parked out of sight)."""
    if not rp.scene:
        return
    j = max(int(np.searchsorted(rp.scene_t, t, side="right")) - 1, 0)
    boxes = rp.scene[j]
    for name, g in geoms.items():
        if name in boxes:
            d.geom_xpos[g], d.geom_xmat[g] = boxes[name]
        else:
            d.geom_xpos[g] = (0.0, 0.0, -10.0)


def _arrow(scene: mujoco.MjvScene, at: np.ndarray, force: np.ndarray) -> None:
    """The measured force on the tool (base axes) as an arrow from `at`."""
    if scene.ngeom >= scene.maxgeom or not np.all(np.isfinite(force)):
        return
    g = scene.geoms[scene.ngeom]
    red = np.array([1.0, 0.2, 0.1, 1.0])
    mujoco.mjv_initGeom(g, mujoco.mjtGeom.mjGEOM_ARROW, np.zeros(3), np.zeros(3), np.zeros(9), red)
    mujoco.mjv_connector(g, mujoco.mjtGeom.mjGEOM_ARROW, 0.006, at, at + ARROW_PER_NEWTON * force)
    scene.ngeom += 1
