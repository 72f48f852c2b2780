"""What the paper's §6–7 claims measure in a run, computed from its traces
(in memory or read back from its MCAP log), each defined once here and on
the results page (docs/results.md); the claims themselves are
:mod:`asmc.sim.claims`.

- :func:`pitch_rms` and :func:`path_width` (§6.4): how much the tool pitches
  and how wide its path is where it rides along the obstacle;
- :func:`mean_gain_between` (§6.5): a gain's mean over stretches of time
  (u⁺z while the plate is lifted against while it lies on the table);
- :func:`settling_times` (§7.3): how long the torques Fα, Fβ take to settle
  after each tilt of the plate; :func:`tilt_settling_times` the same for
  the tool's tilt against the plate (the paper's own measure, by eye);
- :func:`stable` (§7.4): whether a run counts as stable, by the force and
  by the path (:data:`PATH_BAND` on the metric ``path_oscillation``,
  :func:`asmc.sim.metrics.path_oscillation`);
- :func:`equality_peaks` (§7.5): the largest peaks of the equality
  constraints σeq,z = Fz − Fz,ref, σeq,α = Fα, σeq,β = Fβ.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from asmc.sim.metrics import ROWS, Traces

#: §7.3: a torque has settled once its 0.5 s moving mean stays within this
#: band around 0, N·m (about a tenth of what a 3° tilt of the plate loads
#: the tool with on its tilt springs: 27 N·m/rad × 0.05 rad ≈ 1.4 N·m).
SETTLE_BAND = 0.1
#: §7.3: the moving mean's window, s (longer than the switching's chatter).
SETTLE_WINDOW = 0.5
#: §7.3 as the paper ran it: the tool's tilt against the plate has settled
#: once its moving mean stays within this, rad (1°: a fifteenth of a 15°
#: tilt, about the tilt that loads the pad with a 0.1 N·m torque — 27
#: N·m/rad × 0.017 rad ≈ 0.47 N·m — a little more).
TILT_BAND = np.radians(1.0)
#: §7.4 judged on the path as the paper judged it, by eye on its top views
#: (Fig. 13): a path counts as oscillating once its oscillation about its
#: own smooth course (the metric ``path_oscillation``) exceeds this, m.
#: 0.5 mm RMS is a 1.4 mm wide band for a sinusoid: about 0.4 mm on a
#: page where a top view spans the 160 mm circle in 5 cm, wider than its
#: path's line — the least we take a reader of Fig. 13 to see as a wavy,
#: unstable path. A judgment, not a measured figure; every table prints
#: the number beside it.
PATH_BAND = 0.5e-3


def pitch_rms(tr: Traces, settle: float = 1.0) -> float:
    """RMS of the tool's pitch angle β (rad) after `settle` s: the paper's
    Fig. 4a plots |β|; on a flat plate the perpendicular tool has β = 0."""
    keep = tr.t >= settle
    return float(np.sqrt(np.mean(tr.pose[keep, 4] ** 2)))


def path_width(tr: Traces) -> float:
    """How wide the tool's path is where it rides along an obstacle (§6.4:
    "thinner for the proposed ASG in the part where the robot tool is in
    contact with the obstacle"): the 5–95 % range, m, of the tool's distance
    from the reference circle's centre over the ticks on which an
    inequality row is active. 0 if none ever is."""
    on = tr.active[:, 3:].any(axis=1)
    if not on.any():
        return 0.0
    centre = tr.reference[:, :2].mean(axis=0)
    r = np.linalg.norm(tr.pose[on, :2] - centre, axis=1)
    lo, hi = np.percentile(r, [5.0, 95.0])
    return float(hi - lo)


def mean_gain_between(tr: Traces, row: str, spans: Sequence[tuple[float, float]]) -> float:
    """Mean of `row`'s switching gain u⁺ over the ticks inside any of
    `spans` ((start, stop) in s); NaN if the run has none there."""
    k = ROWS.index(row)
    inside = np.zeros(len(tr.t), dtype=bool)
    for start, stop in spans:
        inside |= (tr.t >= start) & (tr.t < stop)
    return float(tr.gains[inside, k].mean()) if inside.any() else float("nan")


def tilt_steps(plate: Sequence[Mapping[str, Any]]) -> list[tuple[float, float]]:
    """The plate's tilt changes in a scenario's keyframes: (end of the ramp,
    time of the next keyframe after it) for each keyframe whose roll or
    pitch differs from the one before (values not given keep the previous
    one, as in :mod:`asmc.sim.events`)."""
    steps = []
    roll = pitch = 0.0
    frames = sorted(plate, key=lambda f: f["t"])
    for i, frame in enumerate(frames):
        r, p = frame.get("roll", roll), frame.get("pitch", pitch)
        if (r, p) != (roll, pitch):
            following = frames[i + 1]["t"] if i + 1 < len(frames) else float("inf")
            steps.append((float(frame["t"]), float(following)))
        roll, pitch = r, p
    return steps


def tool_tilt(pose: np.ndarray, plate_normal: np.ndarray) -> np.ndarray:
    """The tool's tilt against the plate, rad in [0, π]: the angle between
    the tool's z axis (into the surface), from the pose's roll-pitch-yaw
    ``[x y z α β γ]`` (``0Rn = Rx(α) Ry(β) Rz(γ)``, so its z axis is
    ``[sin β, −sin α cos β, cos α cos β]``), and the plate's inward normal
    (−`plate_normal`, the plate's upward z axis in the base frame). One pose
    (6) or many (n × 6), with one normal each."""
    pose, normal = np.asarray(pose, dtype=float), np.asarray(plate_normal, dtype=float)
    a, b = pose[..., 3], pose[..., 4]
    tool_z = np.stack([np.sin(b), -np.sin(a) * np.cos(b), np.cos(a) * np.cos(b)], axis=-1)
    inward = -normal / np.linalg.norm(normal, axis=-1, keepdims=True)
    # atan2 of |sin| and cos: accurate near 0, where arccos of the dot is not.
    return np.arctan2(np.linalg.norm(np.cross(tool_z, inward), axis=-1), np.sum(tool_z * inward, axis=-1))


def settling_times(tr: Traces, steps: Sequence[tuple[float, float]], horizon: float = 10.0) -> list[float]:
    """For each tilt step (ramp end, next keyframe), the time, s, from the
    ramp's end until the :data:`SETTLE_WINDOW` moving mean of both Fα and
    Fβ stays within ±:data:`SETTLE_BAND` up to the next keyframe (at most
    `horizon` s later); ``inf`` if it does not settle by then."""
    return _settling(tr.t, tr.wrench[:, 3:5], SETTLE_BAND, steps, horizon)


def tilt_settling_times(tr: Traces, steps: Sequence[tuple[float, float]], horizon: float = 10.0) -> list[float]:
    """As :func:`settling_times`, for the tool's tilt against the plate
    (:attr:`Traces.tilt`, ground truth) within :data:`TILT_BAND`."""
    if tr.tilt is None:
        raise ValueError("tilt: the traces have no tool tilt (a run read back from its log has none)")
    return _settling(tr.t, tr.tilt[:, None], TILT_BAND, steps, horizon)


def _settling(
    t: np.ndarray, signals: np.ndarray, band: float, steps: Sequence[tuple[float, float]], horizon: float
) -> list[float]:
    """Settling times of the :data:`SETTLE_WINDOW` moving mean of every
    column of `signals` into ±`band`, for each (ramp end, next keyframe)."""
    dt = float(t[1] - t[0])
    n = max(round(SETTLE_WINDOW / dt), 1)
    kernel = np.ones(n) / n
    mean = np.stack([np.convolve(col, kernel, mode="full")[: len(t)] for col in signals.T], axis=1)
    out = []
    for end, following in steps:
        stop = min(following, end + horizon)
        window = (t >= end) & (t < stop)
        if not window.any():
            continue
        outside = np.abs(mean[window]).max(axis=1) > band
        times = t[window]
        if outside[-1]:
            out.append(float("inf"))
        else:
            last = np.flatnonzero(outside)
            out.append(float(times[last[-1]] + dt - end) if last.size else 0.0)
    return out


def stable(metrics: Mapping[str, Any], reference: Mapping[str, Any]) -> bool:
    """§7.4: a run is stable when it ends without a safety stop, its force
    error RMS is within twice that of the same controller without Jacobian
    error (`reference`), and its path does not oscillate
    (:func:`stable_path`). The tracking error itself is not part of it: a
    wrong Jacobian distorts the path in proportion to the error (a static
    error, reported beside), it does not make the loop oscillate."""
    if metrics.get("faults"):
        return False
    return bool(metrics["fz_error_rms"] <= 2.0 * reference["fz_error_rms"]) and stable_path(metrics)


def stable_path(metrics: Mapping[str, Any]) -> bool:
    """§7.4 as the paper judged it, on the path (Fig. 13): the tool's
    top-view path oscillates by at most :data:`PATH_BAND` about its own
    smooth course (a run too short to measure it, ``None`` or NaN in a
    sweep's table, counts as stable)."""
    oscillation = metrics.get("path_oscillation")
    if oscillation is None or np.isnan(oscillation):
        return True
    return bool(oscillation <= PATH_BAND)


def equality_peaks(tr: Traces, fz_ref: float, settle: float) -> tuple[float, float, float]:
    """§7.5: the largest |σeq,z| = |Fz − Fz,ref| (N), |σeq,α| = |Fα| and
    |σeq,β| = |Fβ| (N·m) the controller read, after `settle` s and in
    contact (the approach's force ramp is not chatter; traces without the
    phase: after `settle`)."""
    keep = tr.t >= settle
    if tr.contact is not None:
        keep &= tr.contact
    if not keep.any():
        return (float("nan"),) * 3
    w = tr.wrench[keep]
    return float(np.abs(w[:, 2] - fz_ref).max()), float(np.abs(w[:, 3]).max()), float(np.abs(w[:, 4]).max())
