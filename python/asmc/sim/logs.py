"""The MCAP run log read back: a log written by :func:`asmc.sim.run` (or
any recording with the same topics) into :class:`Traces`, the limits the
run was held to and its metadata (``asmc-sim report`` prints its metrics)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from asmc.sim.metrics import ROWS, WORK, Limits, Traces

#: What every tick of a run log has; φ and the joint commands are read too
#: where the log has them.
_REQUIRED = ("/wrench", "/pose", "/reference", "/asmc/gains", "/asmc/sigma", "/asmc/status")
_TOPICS = (*_REQUIRED, "/asmc/phi", "/joint_states", "/log", "/scene")
_WRENCH = ("fx", "fy", "fz", "tx", "ty", "tz")


class LogError(ValueError):
    """A file that is not a readable run log."""


def read(path: str | Path) -> tuple[Traces, Limits, dict[str, str]]:
    """Traces, the limits the run was held to, and the run's metadata."""
    from mcap.exceptions import McapError
    from mcap.reader import make_reader

    p = Path(path)
    if not p.is_file():
        raise LogError(f"{p}: no such file")
    rows: dict[str, list[Any]] = {t: [] for t in _TOPICS}
    times: list[float] = []
    faults: list[str] = []
    scene: list[tuple[float, np.ndarray]] = []  # (time, the plate's normal)
    metadata: dict[str, str] = {}
    try:
        with p.open("rb") as f:
            reader = make_reader(f)
            # File order: each topic in the order written (time order across
            # topics is not needed, and sorting costs more than the decoding).
            for _, channel, message in reader.iter_messages(topics=list(_TOPICS), log_time_order=False):
                data = json.loads(message.data)
                if channel.topic == "/log":
                    if data.get("level") == 4:  # foxglove.Log ERROR
                        faults.append(f"t = {message.log_time / 1e9:.2f} s: {data.get('message', '')}")
                    continue
                if channel.topic == "/wrench":
                    times.append(message.log_time / 1e9)
                if channel.topic == "/scene":
                    plate = _plate_normal(data)
                    if plate is not None:
                        scene.append((message.log_time / 1e9, plate))
                    continue
                rows[channel.topic].append(data)
        metadata = run_metadata(p)
    except (McapError, json.JSONDecodeError, OSError) as e:
        raise LogError(f"{p}: not a readable MCAP run log ({e})") from None
    n = min(len(rows[t]) for t in _REQUIRED)
    limits = Limits(**json.loads(metadata["limits_json"])) if "limits_json" in metadata else Limits()
    if n == 0:
        if not metadata and not faults:
            raise LogError(f"{p}: no control ticks and no run metadata: not a run log")
        empty = Traces.empty()
        empty.faults = faults
        return empty, limits, metadata  # the run stopped at its first tick

    def pose(msg: dict[str, Any]) -> list[float]:
        pos, q = msg["pose"]["position"], msg["pose"]["orientation"]
        return [pos["x"], pos["y"], pos["z"], *rpy_from_quaternion(q["x"], q["y"], q["z"], q["w"])]

    t = np.array(times[:n])
    poses = np.array([pose(m) for m in rows["/pose"][:n]])
    traces = Traces(
        t=t,
        wrench=np.array([[m[k] for k in _WRENCH] for m in rows["/wrench"][:n]]),
        pose=poses,
        reference=np.array([pose(m) for m in rows["/reference"][:n]]),
        weights=np.array([[m["weights"][r] for r in ROWS] for m in rows["/asmc/gains"][:n]]),
        gains=np.array([[m["effective"][r] for r in ROWS] for m in rows["/asmc/gains"][:n]]),
        sigma=np.array([[m[r] for r in ROWS] for m in rows["/asmc/sigma"][:n]]),
        active=np.array([[m["active"][r] for r in ROWS] for m in rows["/asmc/status"][:n]], dtype=bool),
        contact=np.array([m["phase"] == "contact" for m in rows["/asmc/status"][:n]], dtype=bool),
        work=(
            np.array([[m["active_work"][k] for k in WORK] for m in rows["/asmc/status"][:n]])
            if all("active_work" in m for m in rows["/asmc/status"][:n])
            else None  # a log from before 0.4.0
        ),
        faults=faults,
        phi=np.array([[m[r] for r in ROWS] for m in rows["/asmc/phi"][:n]]) if len(rows["/asmc/phi"]) >= n else None,
        command=(
            np.array([m["velocity_command"] for m in rows["/joint_states"][:n]])
            if len(rows["/joint_states"]) >= n
            else None
        ),
        tilt=_tilt(t, poses, scene),
    )
    return traces, limits, metadata


def _plate_normal(update: dict[str, Any]) -> np.ndarray | None:
    """The plate's upward normal in a `/scene` update (its cube's z axis),
    or None if the update has no plate."""
    for entity in update.get("entities", []):
        if entity.get("id") == "plate" and entity.get("cubes"):
            q = entity["cubes"][0]["pose"]["orientation"]
            w, x, y, z = q["w"], q["x"], q["y"], q["z"]
            return np.array([2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)])
    return None


def _tilt(t: np.ndarray, poses: np.ndarray, scene: list[tuple[float, np.ndarray]]) -> np.ndarray | None:
    """The tool's tilt against the plate at each tick (``Traces.tilt``),
    the plate's normal interpolated between its `/scene` samples; None for
    a log without them."""
    from asmc.sim.measures import tool_tilt

    if not scene:
        return None
    ts = np.array([s[0] for s in scene])
    normals = np.array([s[1] for s in scene])
    at = np.stack([np.interp(t, ts, normals[:, k]) for k in range(3)], axis=1)
    at /= np.linalg.norm(at, axis=1, keepdims=True)
    return tool_tilt(poses, at)


def run_metadata(path: Path) -> dict[str, str]:
    """The log's `run` metadata record (scenario, config, limits: what
    :func:`asmc.sim.run` wrote), empty if it has none."""
    from mcap.reader import make_reader

    with path.open("rb") as f:
        for record in make_reader(f).iter_metadata():
            if record.name == "run":
                return dict(record.metadata)
    return {}


def rpy_from_quaternion(x: float, y: float, z: float, w: float) -> tuple[float, float, float]:
    """Roll-pitch-yaw [α β γ] (rad) of a unit quaternion, with the
    library's convention R = Rx(α) Ry(β) Rz(γ) (`asmc_core::kinematics`):
    the angles of the paper's pose vector (1)."""
    r02 = 2.0 * (x * z + y * w)
    r12 = 2.0 * (y * z - x * w)
    r22 = 1.0 - 2.0 * (x * x + y * y)
    r01 = 2.0 * (x * y - z * w)
    r00 = 1.0 - 2.0 * (y * y + z * z)
    beta = float(np.arcsin(np.clip(r02, -1.0, 1.0)))
    return float(np.arctan2(-r12, r22)), beta, float(np.arctan2(-r01, r00))
