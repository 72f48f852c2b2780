"""What a run measured: traces per tick and the metrics computed from them,
the same whether they come from a run in memory or from its MCAP log."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from asmc.sim.controllers import sliding_mode

#: Rows of level 1, in the library's order.
ROWS = ("z", "alpha", "beta", "x", "y")
#: The safety monitor's contact work sums: along tool x, y, about tool x, y.
WORK = ("x", "y", "alpha", "beta")
#: §7.4 judged on the path (Fig. 13's top views): the window, s, of the
#: local quadratic fit that :func:`path_oscillation` measures the path
#: about. A tenth of the circle's 10 s period: the fit follows a distortion
#: that varies around the circle (what a wrong Jacobian does) to within
#: 0.1 % and leaves an oscillation of the loop in the residual: within
#: ±21 % of its RMS from 1.5 Hz up (0.79 at 1.5 Hz, 1.21 at 2 Hz, 0.89–1.07
#: from 3 Hz), a quarter of it at 1 Hz, 2 % at 0.5 Hz.
PATH_WINDOW = 1.0


@dataclass
class Traces:
    """Per-tick traces of a run (base frame poses, tool-frame wrench)."""

    #: Tick times, s.
    t: np.ndarray
    #: Sensor wrench the controller saw (environment on tool), N and N·m.
    wrench: np.ndarray
    #: Measured and reference tool poses [x y z α β γ], m and rad.
    pose: np.ndarray
    reference: np.ndarray
    #: Adaptive weights W̄ and effective gains W̄u⁺ per level-1 row.
    weights: np.ndarray
    gains: np.ndarray
    #: σ per level-1 row, and which rows were active.
    sigma: np.ndarray
    active: np.ndarray
    faults: list[str] = field(default_factory=list)
    #: Joint velocity commands sent each tick, rad/s.
    command: np.ndarray | None = None
    #: The wrench as a perfect sensor would read it at the tick (no noise,
    #: bias or filter; runs in memory only): ground truth beside `wrench`.
    true_wrench: np.ndarray | None = None
    #: φ = σ + K σ̇ per level-1 row (the switching function), N or N·m.
    phi: np.ndarray | None = None
    #: Whether the controller was in contact (not approaching) at the tick.
    contact: np.ndarray | None = None
    #: The safety monitor's contact work sums after the tick, J, as
    #: :data:`WORK` (``Diagnostics.active_work``).
    work: np.ndarray | None = None
    #: The tool's tilt against the plate at the tick, rad
    #: (:func:`asmc.sim.measures.tool_tilt` of the tick's pose and the
    #: plate's normal; read back from a log's `/scene`, sampled every few
    #: ticks, in between interpolated).
    tilt: np.ndarray | None = None

    def first(self, n: int) -> Traces:
        """The first `n` ticks (a fault ends a run early; a shorter run of
        the same scenario is a prefix of a longer one)."""
        return Traces(
            **{
                f.name: (v if f.name == "faults" or v is None else v[:n])
                for f in dataclasses.fields(self)
                for v in (getattr(self, f.name),)
            }
        )

    @classmethod
    def empty(cls) -> Traces:
        z = np.zeros((0, 6))
        r = np.zeros((0, len(ROWS)))
        return cls(np.zeros(0), z, z, z, r, r, r, r.astype(bool))


@dataclass(frozen=True)
class Limits:
    """What the metrics compare against."""

    fz_ref: float = -15.0
    fx_max: float = 20.0
    fy_max: float = 20.0
    #: Seconds left out of the force and tracking figures (the start).
    settle: float = 1.0


def phases(active: np.ndarray, merge_gap: int = 25) -> int:
    """Number of separate stretches during which a row was active; gaps of
    fewer than `merge_gap` ticks (0.5 s at 50 Hz: the rows chatter on and
    off along an obstacle) do not split a stretch."""
    on = np.flatnonzero(np.asarray(active, dtype=bool))
    if on.size == 0:
        return 0
    return int(1 + np.count_nonzero(np.diff(on) > merge_gap))


def metrics(tr: Traces, limits: Limits) -> dict[str, Any]:
    """Force error RMS and peak, lateral force peaks against their limits,
    tracking RMS and peak (xy, after `settle`), final weights and gains,
    the weights' mean over the second half (`settled_weights`) and their
    trend there (`weights_trend`: the last quarter's mean less the third
    quarter's, over the second half's mean: 0 for a gain that settled),
    the most each weight reached (`peak_weights`),
    inequality activity, faults; plain JSON types."""
    n = len(tr.t)
    if n == 0:
        return {"ticks": 0, "faults": list(tr.faults), "status": "stopped" if tr.faults else "completed"}
    keep = tr.t >= limits.settle
    if not keep.any():  # a run shorter than the settling time
        keep = np.ones(n, dtype=bool)
    fz_err = tr.wrench[keep, 2] - limits.fz_ref
    xy = np.linalg.norm(tr.reference[keep, :2] - tr.pose[keep, :2], axis=1)
    return (
        {
            "ticks": n,
            "duration": round(float(tr.t[-1] + (tr.t[1] - tr.t[0] if n > 1 else 0.0)), 9),
            "fz_mean": float(tr.wrench[keep, 2].mean()),
            "fz_error_rms": float(np.sqrt(np.mean(fz_err**2))),
            "fz_error_peak": float(np.abs(fz_err).max()),
            "max_abs_fx": float(np.abs(tr.wrench[:, 0]).max()),
            "max_abs_fy": float(np.abs(tr.wrench[:, 1]).max()),
            "max_abs_lateral": float(np.abs(tr.wrench[:, :2]).max()),
            "fx_max": limits.fx_max,
            "fy_max": limits.fy_max,
            "tracking_rms": float(np.sqrt(np.mean(xy**2))),
            "tracking_peak": float(xy.max()),
            "path_oscillation": path_oscillation(tr.t[keep], tr.reference[keep, :2] - tr.pose[keep, :2]),
            "final_weights": dict(zip(ROWS, tr.weights[-1].tolist(), strict=True)),
            "final_gains": dict(zip(ROWS, tr.gains[-1].tolist(), strict=True)),
            # The weights' mean over the second half: where an adaptive gain
            # settles (one tick's value moves with the sliding mode's chatter).
            "settled_weights": dict(zip(ROWS, tr.weights[n // 2 :].mean(axis=0).tolist(), strict=True)),
            "weights_trend": dict(zip(ROWS, _trend(tr.weights).tolist(), strict=True)),
            # The most each weight reached: against `max_weights` (the cap a safety net only).
            "peak_weights": dict(zip(ROWS, tr.weights.max(axis=0).tolist(), strict=True)),
            "max_sigma_inequality": {r: float(tr.sigma[:, i].max()) for i, r in enumerate(ROWS) if i >= 3},
            "active_fraction": {r: float(tr.active[:, i].mean()) for i, r in enumerate(ROWS) if i >= 3},
            "active_phases": {r: phases(tr.active[:, i]) for i, r in enumerate(ROWS) if i >= 3},
            "faults": list(tr.faults),
            "status": "stopped" if tr.faults else "completed",
            "reapproaches": _reapproaches(tr.contact),
        }
        | _truth(tr, keep, limits)
        | _work(tr)
    )


def path_oscillation(t: np.ndarray, error: np.ndarray, window: float = PATH_WINDOW) -> float | None:
    """How much the tool's top-view path oscillates, m: the RMS of the
    tracking error (`error`, ticks × 2, reference less pose in x and y)
    about its own local quadratic fit over `window` s (a Savitzky–Golay
    smoother). A static distortion of the path — a wrong Jacobian's, or a
    lag — is followed by the fit and gives about 0; a loop that oscillates
    leaves its oscillation in the residual. This is §7.4's stability as the
    paper judged it, by eye on the top views (Fig. 13), made a number.
    ``None`` for a run shorter than the window."""
    if len(t) < 2:
        return None
    m = round(window / float(t[1] - t[0])) // 2
    if len(t) < 2 * m + 1 or m < 2:
        return None
    k = np.arange(-m, m + 1, dtype=float)
    # The quadratic Savitzky–Golay smoother's weights (centre value of the
    # least-squares parabola through 2m + 1 samples).
    kernel = (3.0 * (3 * m * m + 3 * m - 1) - 15.0 * k**2) / ((2 * m - 1) * (2 * m + 1) * (2 * m + 3))
    fit = np.stack([np.convolve(col, kernel, mode="valid") for col in error.T], axis=1)
    residual = error[m : len(error) - m] - fit
    return float(np.sqrt(np.mean(np.sum(residual**2, axis=1))))


def _trend(weights: np.ndarray) -> np.ndarray:
    """Per row: (mean of the last quarter − mean of the third) / mean of
    the second half; 0 where the second half's mean is 0."""
    n = len(weights)
    half, third, last = weights[n // 2 :], weights[n // 2 : (3 * n) // 4], weights[(3 * n) // 4 :]
    if len(third) == 0 or len(last) == 0:
        return np.zeros(weights.shape[1])
    mean = half.mean(axis=0)
    change = last.mean(axis=0) - third.mean(axis=0)
    return np.divide(change, mean, out=np.zeros_like(change), where=mean != 0)


def _reapproaches(contact: np.ndarray | None) -> int:
    """Times the controller left contact for the approach (contact lost)."""
    if contact is None or len(contact) < 2:
        return 0
    c = np.asarray(contact, dtype=bool)
    return int(np.count_nonzero(c[:-1] & ~c[1:]))


def _work(tr: Traces) -> dict[str, dict[str, float]]:
    """The largest contact work sums of the safety monitor (J), when the
    run kept them: what `safety.max_active_work` (x, y) and
    `safety.max_active_work_torque` (alpha, beta) are compared with."""
    if tr.work is None:
        return {}
    return {"max_active_work": dict(zip(WORK, tr.work.max(axis=0).tolist(), strict=True))}


def _truth(tr: Traces, keep: np.ndarray, limits: Limits) -> dict[str, float]:
    """Force figures from the noise-free sensor, when the run kept them."""
    if tr.true_wrench is None:
        return {}
    err = tr.true_wrench[keep, 2] - limits.fz_ref
    return {
        "true_fz_mean": float(tr.true_wrench[keep, 2].mean()),
        "true_fz_error_rms": float(np.sqrt(np.mean(err**2))),
        # The contact's lateral force itself, beside the reading's
        # `max_abs_lateral` (the reading lags it by the sensor's low-pass).
        "true_max_abs_lateral": float(np.abs(tr.true_wrench[:, :2]).max()),
    }


def summary(m: dict[str, Any], title: str = "") -> str:
    """One screen of text from :func:`metrics`."""
    if m.get("ticks", 0) == 0:
        return f"{title}: no ticks ran" + "".join(f"\n  fault: {f}" for f in m.get("faults", []))
    w, g = m["final_weights"], m["final_gains"]
    smc = sliding_mode(m.get("controller", "asmc"))  # the admittance controller has no σ, W̄
    lines = [
        title,
        f"  ticks {m['ticks']} ({m['duration']:.1f} s)",
        f"  force Fz: mean {m['fz_mean']:.2f} N, error RMS {m['fz_error_rms']:.2f} N, peak {m['fz_error_peak']:.2f} N"
        + (
            f" (noise-free sensor: mean {m['true_fz_mean']:.2f} N, RMS {m['true_fz_error_rms']:.2f} N)"
            if "true_fz_mean" in m and abs(m["true_fz_mean"] - m["fz_mean"]) > 0.05
            else ""
        ),
        f"  lateral: max |Fx| {m['max_abs_fx']:.2f} N (limit {m['fx_max']:g}),"
        f" max |Fy| {m['max_abs_fy']:.2f} N (limit {m['fy_max']:g})",
        f"  tracking (xy): RMS {1e3 * m['tracking_rms']:.2f} mm, peak {1e3 * m['tracking_peak']:.2f} mm",
    ]
    if smc:
        lines += [
            "  inequalities: "
            + ", ".join(
                f"{r} active {100 * m['active_fraction'][r]:.1f} % in {m['active_phases'][r]} phases,"
                f" max σ {m['max_sigma_inequality'][r]:.3g} N"
                for r in ("x", "y")
            ),
            "  final W̄: " + " ".join(f"{r} {v:.4g}" for r, v in w.items()),
            "  final W̄u⁺: " + " ".join(f"{r} {v:.4g}" for r, v in g.items()),
        ]
    if m.get("friction"):
        values = sorted(set(m["friction"].values()))
        lines.append(f"  friction: {', '.join(f'{v:g}' for v in values)} (set on {', '.join(m['friction'])})")
    if "wall_time" in m:
        lines.append(f"  wall time {m['wall_time']:.2f} s ({m['real_time_factor']:.0f}× real time)")
    if m.get("reapproaches"):
        lines.append(f"  contact lost and re-approached {m['reapproaches']} times")
    faults = m.get("faults", [])
    lines.append("  faults: none" if not faults else "  faults:\n" + "\n".join(f"    {f}" for f in faults))
    lines.append(f"  status: {m.get('status', 'completed')}" + (" (the arm was stopped)" if faults else ""))
    return "\n".join(line for line in lines if line)
