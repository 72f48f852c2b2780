"""Sensor faults as data: a scenario's ``[[fault]]`` entries change the
sensor's raw reading (its own axes, about its origin, as the controller
side receives it before the wrench pipeline; never the physics, never the
noise-free ground truth the run keeps beside it). Scene faults — a plate that softens, stiffens or
drops away, an obstacle slammed into the tool — are plate and obstacle
keyframes (:mod:`asmc.sim.events`); ``docs/safety.md`` lists what the
controllers do about each.

Keys of one entry (times in s, forces in N, torques in N·m)::

    [[fault]]
    kind = "flip"       # freeze | spike | nan | flip | drift
    t = 20.0            # when it starts
    duration = 5.0      # how long (default: to the end; a spike: one tick)
    axis = "fx"         # fx fy fz tx ty tz (all but freeze)
    value = 60.0        # spike: added to the axis
    rate = 0.05         # drift: bias growth per second (kept after `duration`)

- ``freeze``: the reading stops changing (a stalled stream re-sending its
  last value; a dropout).
- ``spike``: `value` added to one axis.
- ``nan``: one axis reads NaN.
- ``flip``: one axis has the wrong sign.
- ``drift``: one axis's bias grows at `rate`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

#: Fault kinds and the keys each takes besides `kind`, `t` and `duration`.
KINDS = {"freeze": (), "spike": ("axis", "value"), "nan": ("axis",), "flip": ("axis",), "drift": ("axis", "rate")}
#: Wrench axes, in the library's order (the sensor's axes, which on every
#: shipped arm are the tool's; torques about x, y, z at the sensor origin).
AXES = ("fx", "fy", "fz", "tx", "ty", "tz")


class FaultError(ValueError):
    """A `[[fault]]` entry that cannot be used; the message names it."""


@dataclass(frozen=True)
class SensorFault:
    """One fault: `kind` on `axis` (an index, −1 for all) from `start` for
    `duration` s (inf: to the end)."""

    kind: str
    start: float
    duration: float
    axis: int = -1
    value: float = 0.0
    rate: float = 0.0

    def active(self, t: float) -> bool:
        return self.start <= t < self.start + self.duration

    def describe(self) -> str:
        what = {
            "freeze": "the wrench freezes",
            "spike": f"{AXES[self.axis]} spikes by {self.value:g}",
            "nan": f"{AXES[self.axis]} reads NaN",
            "flip": f"{AXES[self.axis]} flips sign",
            "drift": f"{AXES[self.axis]} bias drifts at {self.rate:g}/s",
        }[self.kind]
        until = "" if np.isinf(self.duration) else f" for {self.duration:g} s"
        return f"sensor fault: {what}{until}"


def parse(entries: Sequence[Mapping[str, Any]], ts: float) -> list[SensorFault]:
    """The faults of a scenario's `[[fault]]` list (`ts`: the controller's
    period, a spike's default length); raises :class:`FaultError`."""
    out = []
    for i, e in enumerate(entries):
        where = f"fault[{i}]"
        if not isinstance(e, Mapping):
            raise FaultError(f"{where}: expected a table with `kind` and `t`")
        kind = e.get("kind")
        if kind not in KINDS:
            raise FaultError(f"{where}.kind: one of {', '.join(KINDS)}, not {kind!r}")
        allowed = {"kind", "t", "duration", *KINDS[kind]}
        unknown = sorted(set(e) - allowed)
        if unknown:
            raise FaultError(f"{where}.{unknown[0]}: not a key of a {kind} fault (keys: {', '.join(sorted(allowed))})")
        start = _number(e, "t", where, minimum=0.0)
        duration = _number(e, "duration", where, minimum=0.0, default=ts if kind == "spike" else float("inf"))
        fields: dict[str, Any] = {}
        if "axis" in KINDS[kind]:
            axis = e.get("axis")
            if axis not in AXES:
                raise FaultError(f"{where}.axis: one of {', '.join(AXES)}, not {axis!r}")
            fields["axis"] = AXES.index(axis)
        for key in ("value", "rate"):
            if key in KINDS[kind]:
                fields[key] = _number(e, key, where)
        out.append(SensorFault(kind, start, duration, **fields))
    return out


def _number(
    e: Mapping[str, Any], key: str, where: str, minimum: float | None = None, default: float | None = None
) -> float:
    if key not in e:
        if default is None:
            raise FaultError(f"{where}.{key}: required")
        return default
    v = e[key]
    if isinstance(v, bool) or not isinstance(v, int | float) or not np.isfinite(v):
        raise FaultError(f"{where}.{key}: expected a finite number, got {v!r}")
    if minimum is not None and v < minimum:
        raise FaultError(f"{where}.{key}: must be ≥ {minimum:g}, not {v}")
    return float(v)


class Sensor:
    """Applies faults to the readings, tick by tick, in time order."""

    def __init__(self, faults: Sequence[SensorFault]):
        self.faults = list(faults)
        self._held: dict[int, np.ndarray] = {}

    def __bool__(self) -> bool:
        return bool(self.faults)

    def read(self, t: float, wrench: np.ndarray) -> np.ndarray:
        """What the controller reads at tick time `t` for the sensor's `wrench`."""
        w = np.array(wrench, dtype=float)
        for i, f in enumerate(self.faults):
            if f.kind == "drift" and t >= f.start:
                w[f.axis] += f.rate * (min(t, f.start + f.duration) - f.start)
                continue
            if not f.active(t):
                self._held.pop(i, None)
                continue
            if f.kind == "freeze":
                w = self._held.setdefault(i, w.copy()).copy()
            elif f.kind == "spike":
                w[f.axis] += f.value
            elif f.kind == "nan":
                w[f.axis] = np.nan
            elif f.kind == "flip":
                w[f.axis] = -w[f.axis]
        return w
