"""Time-varying scenes as data: the plate's pose and stiffness and the
obstacles' paths, each a list of keyframes.

Between keyframes values are interpolated linearly; before the first and
after the last they are held. ``present`` (obstacles) is a step: it holds
from its keyframe to the next. The plate's pose is an offset of its base
from where the scene put it (`SceneConfig.plate_offset` from the tool at
home, the top at the tool face); obstacle poses are
in the plate base's frame, the obstacle standing on the plate's top. Angles
are roll–pitch–yaw about x, y, z, composed as ``Rz(yaw) Ry(pitch) Rx(roll)``
(URDF's `rpy`; the controller's pose angles α, β, γ are
another convention, ``Rx(α) Ry(β) Rz(γ)``, eq. 4).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from asmc.sim.scene import PARKED, Scene

#: Plate channels and their units; `stiffness` and `tilt_stiffness` default
#: to the scene's.
PLATE_CHANNELS = {
    "x": "m",
    "y": "m",
    "z": "m",
    "roll": "rad",
    "pitch": "rad",
    "stiffness": "N/m",
    "tilt_stiffness": "N·m/rad",
}
#: Obstacle path channels.
OBSTACLE_CHANNELS = {"x": "m", "y": "m", "yaw": "rad", "present": "bool"}


#: Fastest plate motion a keyframe ramp may ask for, m/s and rad/s (at the
#: circle's 80 mm radius 0.5 rad/s is 40 mm/s). MuJoCo's contacts are soft
#: (20 ms time constant): a plate driven faster into the tool overruns the
#: contact and passes through it.
MAX_PLATE_SPEED = 0.05
MAX_PLATE_TURN = 0.5


def _check_speed(tracks: dict[str, Track], channels: tuple[str, ...], limit: float, unit: str) -> None:
    for c in channels:
        tr = tracks[c]
        dt = np.diff(tr.times)
        dv = np.abs(np.diff(tr.values))
        fast = np.flatnonzero(dv > limit * dt + 1e-12)
        if fast.size:
            i = int(fast[0])
            rate = "a jump" if dt[i] == 0 else f"{dv[i] / dt[i]:.3g} {unit}"
            raise EventError(
                f"plate[{i + 1}].{c}: {rate} between t = {tr.times[i]:g} and {tr.times[i + 1]:g} s;"
                f" at most {limit} {unit} (faster, the soft contact lets the plate pass through the tool)"
            )


class EventError(ValueError):
    """A keyframe list that cannot be used; the message names the entry."""


@dataclass(frozen=True)
class Track:
    """One channel: keyframe times (s, increasing) and values."""

    times: np.ndarray
    values: np.ndarray
    step: bool = False

    def __call__(self, t: float | np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        if self.step:
            i = np.searchsorted(self.times, t, side="right") - 1
            return self.values[np.clip(i, 0, len(self.values) - 1)]
        return np.interp(t, self.times, self.values)


def tracks(
    keyframes: Sequence[Mapping[str, float]], channels: Mapping[str, str], defaults: Mapping[str, float], where: str
) -> dict[str, Track]:
    """Tracks from keyframes (``{"t": …, channel: value, …}``); a channel a
    keyframe leaves out keeps the value it had (the default at first)."""
    times: list[float] = []
    rows: list[dict[str, float]] = []
    current = dict(defaults)
    for i, key in enumerate(keyframes):
        name = f"{where}[{i}]"
        if "t" not in key:
            raise EventError(f"{name}: needs a time `t`")
        unknown = sorted(set(key) - set(channels) - {"t"})
        if unknown:
            raise EventError(f"{name}: unknown key `{unknown[0]}` (known: t, {', '.join(channels)})")
        for k, v in key.items():
            if isinstance(v, bool) and k != "present":
                raise EventError(f"{name}.{k}: expected a number, got {v!r}")
            if not isinstance(v, int | float) or not np.isfinite(v):
                raise EventError(f"{name}.{k}: expected a finite number, got {v!r}")
        t = float(key["t"])
        if times and t < times[-1]:
            raise EventError(f"{name}.t: keyframes must be in time order ({t} after {times[-1]})")
        for k in ("stiffness", "tilt_stiffness"):
            if k in key and key[k] <= 0:
                raise EventError(f"{name}.{k}: must be > 0, not {key[k]}")
        current.update({k: float(v) for k, v in key.items() if k != "t"})
        times.append(t)
        rows.append(dict(current))
    if not rows:
        times, rows = [0.0], [dict(defaults)]
    ts = np.array(times)
    return {
        c: Track(ts, np.array([r[c] for r in rows], dtype=float), step=(units == "bool"))
        for c, units in channels.items()
    }


def quaternion(roll: np.ndarray, pitch: np.ndarray, yaw: np.ndarray) -> np.ndarray:
    """Unit quaternions (w, x, y, z) of ``Rz(yaw) Ry(pitch) Rx(roll)``."""
    cr, sr = np.cos(roll / 2), np.sin(roll / 2)
    cp, sp = np.cos(pitch / 2), np.sin(pitch / 2)
    cy, sy = np.cos(yaw / 2), np.sin(yaw / 2)
    return np.stack(
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ],
        axis=-1,
    )


def rotate(q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rotate vectors `v` (… × 3) by unit quaternions `q` (… × 4)."""
    w, u = q[..., :1], q[..., 1:]
    t = 2 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Quaternion products ``a b`` (… × 4)."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def _yaw(yaw: np.ndarray) -> np.ndarray:
    """Quaternions of turns by `yaw` about z."""
    zero = np.zeros_like(yaw)
    return quaternion(zero, zero, yaw)


def by_runs(f: Callable[..., Any], *inputs: Any) -> Any:
    """``f(*inputs)`` computed once for each run of steps whose inputs all
    hold the previous step's floats (bit for bit, so −0.0 is not 0.0), then
    repeated for the run's steps: the same floats as step by step for any
    `f` that works step by step (NumPy's element-wise arithmetic does).

    Each input is an array with a step axis first, or a dict or list of
    them (nested); so is what `f` returns."""
    leaves = [leaf for x in inputs for leaf in _leaves(x)]
    n = len(leaves[0])
    if n < 2:
        return f(*inputs)
    new = np.zeros(n, dtype=bool)
    new[0] = True
    for v in leaves:
        bits = np.ascontiguousarray(v, dtype=float).view(np.int64).reshape(n, -1)
        for column in bits.T:
            new[1:] |= column[1:] != column[:-1]
    if new.all():
        return f(*inputs)
    first = np.flatnonzero(new)  # each run's first step
    lengths = np.diff(first, append=n)
    held = f(*(_map(lambda v: v.take(first, axis=0), x) for x in inputs))
    return _map(lambda v: v.repeat(lengths, axis=0), held)


def _leaves(x: Any) -> list[np.ndarray]:
    if isinstance(x, dict):
        return [leaf for v in x.values() for leaf in _leaves(v)]
    if isinstance(x, list | tuple):
        return [leaf for v in x for leaf in _leaves(v)]
    return [x]


def _map(g: Callable[[np.ndarray], np.ndarray], x: Any) -> Any:
    if isinstance(x, dict):
        return {k: _map(g, v) for k, v in x.items()}
    if isinstance(x, list | tuple):
        return type(x)(_map(g, v) for v in x)
    return g(x)


@dataclass
class Timeline:
    """The scene's events: plate keyframes and one path per obstacle."""

    scene: Scene
    plate: Sequence[Mapping[str, float]] = ()
    obstacles: Sequence[Sequence[Mapping[str, float]]] = ()
    varies_stiffness: bool = field(init=False)
    _plate: dict[str, Track] = field(init=False)
    _obstacles: list[dict[str, Track]] = field(init=False)

    def __post_init__(self) -> None:
        c = self.scene.config
        if len(self.obstacles) != len(c.obstacles):
            raise EventError(f"obstacles: {len(self.obstacles)} paths for {len(c.obstacles)} obstacles in the scene")
        plate_defaults = {k: 0.0 for k in PLATE_CHANNELS} | {
            "stiffness": c.plate_stiffness,
            "tilt_stiffness": c.tilt_stiffness,
        }
        self._plate = tracks(self.plate, PLATE_CHANNELS, plate_defaults, "plate")
        _check_speed(self._plate, ("x", "y", "z"), MAX_PLATE_SPEED, "m/s")
        _check_speed(self._plate, ("roll", "pitch"), MAX_PLATE_TURN, "rad/s")
        self._obstacles = [
            tracks(path, OBSTACLE_CHANNELS, {"x": 0.0, "y": 0.0, "yaw": 0.0, "present": 1.0}, f"obstacle[{i}].path")
            for i, path in enumerate(self.obstacles)
        ]

        #: Whether any keyframe changes the plate's springs.
        self.varies_stiffness = any(np.ptp(self._plate[k].values) > 0 for k in ("stiffness", "tilt_stiffness"))

    def stiffness(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Plate normal (N/m) and tilt (N·m/rad) stiffness at `t`."""
        return self._plate["stiffness"](t), self._plate["tilt_stiffness"](t)

    def poses(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Mocap positions (len(t) × nmocap × 3) and quaternions
        (len(t) × nmocap × 4) at times `t`, the plate base first.

        Steps whose channels all hold the previous step's values share its
        poses: they are computed once for each run of equal steps (most
        steps of a scene: the plate and the obstacles move in ramps between
        holds), the same floats as step by step."""
        t = np.asarray(t, dtype=float)
        plate = {k: track(t) for k, track in self._plate.items()}
        obstacles = [{k: track(t) for k, track in path.items()} for path in self._obstacles]
        return by_runs(self._poses, plate, obstacles)

    def _poses(self, p: dict[str, np.ndarray], obstacles: list[dict[str, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`poses` from the channels' values at each step; each body's
        pose too is computed once for each run of steps where what it
        depends on holds (the plate tilts while an obstacle stays put)."""
        origin = self.scene.plate_origin
        base_pos = origin + np.stack([p["x"], p["y"], p["z"]], axis=-1)
        base_quat = by_runs(lambda roll, pitch: quaternion(roll, pitch, np.zeros_like(roll)), p["roll"], p["pitch"])
        pos = [base_pos]
        quat = [base_quat]
        top = self.scene.config.plate_size[2] / 2
        for o in obstacles:
            local = np.stack([o["x"], o["y"], np.full_like(o["x"], top)], axis=-1)
            here = by_runs(lambda at, turn, offset: at + rotate(turn, offset), base_pos, base_quat, local)
            present = o["present"][:, None] > 0.5
            pos.append(np.where(present, here, PARKED))
            quat.append(by_runs(lambda turn, yaw: multiply(turn, _yaw(yaw)), base_quat, o["yaw"]))
        return np.stack(pos, axis=1), np.stack(quat, axis=1)

    def controls(self, t0: float, steps: int) -> np.ndarray:
        """Control rows for :meth:`Scene.advance` for `steps` physics steps
        from `t0` (each step's mocap poses at its start)."""
        return self.controls_at(t0 + self.scene.config.timestep * np.arange(steps))

    def controls_at(self, t: np.ndarray) -> np.ndarray:
        """Control rows for :meth:`Scene.advance` with the mocap poses at
        the times `t` (s), one row each."""
        return self.scene.mocap_controls(*self.poses(t))
