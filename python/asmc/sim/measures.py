"""What the paper's §6–7 claims measure in a run, computed from its traces
(in memory or read back from its MCAP log), each defined once here and on
the results page (docs/results.md); the claims themselves are
:mod:`asmc.sim.claims`.

- :func:`pitch_rms` and :func:`path_width` (§6.4): how much the tool pitches
  and how wide its path is where it rides along the obstacle;
- :func:`mean_gain_between` (§6.5): a gain's mean over stretches of time
  (u⁺z while the plate is lifted against while it lies on the table);
- :func:`settling_times` (§7.3): how long the torques Fα, Fβ take to settle
  after each tilt of the plate;
- :func:`stable` (§7.4): whether a run counts as stable.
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


def settling_times(tr: Traces, steps: Sequence[tuple[float, float]], horizon: float = 10.0) -> list[float]:
    """For each tilt step (ramp end, next keyframe), the time, s, from the
    ramp's end until the :data:`SETTLE_WINDOW` moving mean of both Fα and
    Fβ stays within ±:data:`SETTLE_BAND` up to the next keyframe (at most
    `horizon` s later); ``inf`` if it does not settle by then."""
    dt = float(tr.t[1] - tr.t[0])
    n = max(round(SETTLE_WINDOW / dt), 1)
    kernel = np.ones(n) / n
    mean = np.stack([np.convolve(tr.wrench[:, k], kernel, mode="full")[: len(tr.t)] for k in (3, 4)], axis=1)
    out = []
    for end, following in steps:
        stop = min(following, end + horizon)
        window = (tr.t >= end) & (tr.t < stop)
        if not window.any():
            continue
        outside = np.abs(mean[window]).max(axis=1) > SETTLE_BAND
        t = tr.t[window]
        if outside[-1]:
            out.append(float("inf"))
        else:
            last = np.flatnonzero(outside)
            out.append(float(t[last[-1]] + dt - end) if last.size else 0.0)
    return out


def stable(metrics: Mapping[str, Any], reference: Mapping[str, Any]) -> bool:
    """§7.4: a run is stable when it ends without a safety stop and its
    force error RMS is within twice that of the same controller without
    Jacobian error (`reference`). The tracking error is not part of it: a
    wrong Jacobian distorts the path in proportion to the error (a static
    error, reported beside), it does not make the loop oscillate."""
    if metrics.get("faults"):
        return False
    return bool(metrics["fz_error_rms"] <= 2.0 * reference["fz_error_rms"])
