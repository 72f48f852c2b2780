"""A fuzz harness of the Python API: from arbitrary bytes, calls with random
shapes, dtypes and values — URDF text, config keys and values, controller
ticks (state carried over), kinematics, the pseudoinverse and the
hierarchy, and MCAP recording with hostile strings.

The promise it checks: every failure is a typed Python exception
(``ValueError``, ``TypeError``, ``KeyError``, ``OverflowError`` or an
``asmc.AsmcError``) — never a Rust panic (PyO3's ``PanicException``), a
crash, or a NaN in a command.

``python tests/fuzz_api.py [libFuzzer options] [CORPUS]`` fuzzes it with
atheris (coverage-guided; ``scripts/fuzz`` does this); ``test_fuzz_api.py``
runs :func:`one_input` on the committed corpus and on random bytes.
"""

from __future__ import annotations

import math
import struct
import sys
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

import asmc

URDF = (Path(__file__).resolve().parents[1] / "urdf" / "sawyer.urdf").read_text()
#: A 6-joint arm too: the bindings pick the joint count from the URDF.
UR5E = (Path(__file__).resolve().parents[1] / "urdf" / "ur5e.urdf").read_text()
UR5E_HOME = [0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]
#: What a call may raise: typed errors, each naming what was wrong.
TYPED = (ValueError, TypeError, KeyError, OverflowError, asmc.AsmcError)
_CHAIN = asmc.Chain.from_urdf_string(URDF, "right_arm_base_link", "tool_tip")
_CHAIN6 = asmc.Chain.from_urdf_string(UR5E, "base", "tool_tip")
_TMP = Path(tempfile.mkdtemp(prefix="asmc-fuzz-"))


class Bytes:
    """Draws values from a byte string; zeros once it runs out."""

    def __init__(self, data: bytes):
        self.data, self.at = data, 0

    def byte(self) -> int:
        if self.at >= len(self.data):
            return 0
        self.at += 1
        return self.data[self.at - 1]

    def more(self) -> bool:
        return self.at < len(self.data)

    def pick(self, options: list[Any] | tuple[Any, ...]) -> Any:
        return options[self.byte() % len(options)]

    def number(self, typical: float = 0.0, scale: float = 1.0) -> float:
        b = self.byte()
        if b < 248:
            return typical + scale * (int.from_bytes(bytes([self.byte(), self.byte()]), "little", signed=True) / 32768)
        special = [math.nan, math.inf, -math.inf, 1e300, -1e300, -0.0, 5e-324]
        if b - 248 < len(special):
            return special[b - 248]
        raw = bytes(self.byte() for _ in range(8))
        return struct.unpack("<d", raw)[0]

    def within(self, lo: float, hi: float) -> float:
        """A uniform number in [lo, hi] from two bytes."""
        return lo + (hi - lo) * int.from_bytes(bytes([self.byte(), self.byte()]), "little") / 65535

    def text(self) -> str:
        n = self.byte() % 24
        chars = [
            self.pick(["a", "/", '"', "\\", "\n", "\x00", "é", "\u2028", "\ud800", "{", "}", "💥", " ", "%s", "\x7f"])
            for _ in range(n)
        ]
        return "".join(chars)

    def array(self, length: int, typical: Any = 0.0, scale: float = 1.0) -> Any:
        """Mostly a float64 array of `length`; sometimes the wrong length,
        shape, dtype or type."""
        kind = self.byte()
        base = np.broadcast_to(np.asarray(typical, dtype=float), (length,))
        values = np.array([self.number(float(base[i]), scale) for i in range(length)])
        if kind < 235:
            return values
        with np.errstate(over="ignore", invalid="ignore"):
            return self._variant(values, length)

    def _variant(self, values: np.ndarray, length: int) -> Any:
        return self.pick(
            [
                values[: max(length - 1, 0)],
                np.concatenate([values, [0.0]]),
                values.reshape(1, -1),
                values.astype(np.float32),
                values.astype(np.int64, copy=False)
                if np.isfinite(values).all() and np.abs(values).max() < 1e9
                else values,
                values.tolist(),
                values.astype(object),
                None,
                "q",
                np.asfortranarray(np.tile(values, (2, 1)))[0],
                values[::-1][::-1],
                np.zeros(0),
            ]
        )

    def value(self) -> Any:
        """Anything a config key might be given."""
        return self.pick(
            [
                self.number(1.0, 10.0),
                int(self.byte()) - 128,
                bool(self.byte() & 1),
                None,
                self.text(),
                [self.number() for _ in range(self.byte() % 8)],
                {"mode": self.pick(["adaptive", "fixed", "x"]), "mu": self.number(0.02), "window": self.byte() % 10},
                [{"mode": "adaptive", "mu": self.number(0.02), "window": self.byte() % 10}] * (self.byte() % 7),
                np.array([self.number() for _ in range(self.byte() % 8)]),
                "none",
            ]
        )


def _keys(cfg: asmc.AsmcConfig | asmc.AdmittanceConfig) -> list[str]:
    out: list[str] = []

    def walk(prefix: str, d: dict[str, Any]) -> None:
        for k, v in d.items():
            key = f"{prefix}{k}"
            if isinstance(v, dict):
                walk(key + ".", v)
            else:
                out.append(key)

    walk("", cfg.to_dict())
    return [*out, "nope", "safety", "posture.q0.x", ""]


def _check_tick(qdd: np.ndarray, diag: asmc.Diagnostics, dof: int) -> None:
    assert qdd.shape == (dof,) and qdd.dtype == np.float64
    assert np.isfinite(qdd).all(), f"a non-finite command: {qdd}"
    assert diag.phase in ("approach", "contact") and len(diag.active) == 5
    _ = (diag.sigma, diag.weights, diag.residual_level1, diag.contributions, diag.pose_error)


def _controller(b: Bytes) -> tuple[asmc.Asmc | asmc.Admittance, asmc.Chain]:
    smc = b.byte() & 1
    cfg = (
        (asmc.AsmcConfig.sawyer() if b.byte() & 1 else asmc.AsmcConfig.paper())
        if smc
        else asmc.AdmittanceConfig.paper()
    )
    chain = _CHAIN
    if b.byte() > 170:  # a third of the inputs: the 6-joint UR5e
        chain = _CHAIN6
        cfg["posture.q0"] = UR5E_HOME
    keys = _keys(cfg)
    edits = b.byte() % 5 if b.byte() > 180 else 0  # most inputs tick a valid controller
    for _ in range(edits):
        try:
            cfg[b.pick(keys)] = b.value()
        except TYPED:
            pass
    if b.byte() == 255:
        cfg = type(cfg).from_dict(cfg.to_dict())  # round trip
    # An edit of posture.q0 may have changed the joint count: a ValueError.
    return (asmc.Asmc(chain, cfg) if smc else asmc.Admittance(chain, cfg)), chain


class TickStats:
    """What the tick areas did, over every input since the last
    :meth:`clear`: ticks stepped, accepted (a command), and the most
    accepted ticks one controller state carried (until a reset)."""

    ticks = accepted = carried = 0

    @classmethod
    def clear(cls) -> None:
        cls.ticks = cls.accepted = cls.carried = 0


def _tick_arguments(b: Bytes, q0: np.ndarray, pose: np.ndarray) -> list[Any]:
    """A plausible contact (torques within ±2 N·m, Fz in [−40, −1] N, joint
    rates within ±0.2 rad/s) and, about one tick in ten, one argument broken:
    a bad value in it, or the wrong length, shape, dtype or type."""
    n = len(q0)
    q = q0 + np.array([b.within(-0.3, 0.3) for _ in range(n)])
    qd = np.array([b.within(-0.2, 0.2) for _ in range(n)])
    w = np.array([b.within(-15, 15), b.within(-15, 15), b.within(-40, -1), *(b.within(-2, 2) for _ in range(3))])
    p = pose + np.array([b.within(-0.03, 0.03) for _ in range(6)])
    args: list[Any] = [q, qd, w, p]
    if b.byte() > 200:
        args += [np.array([b.within(-0.1, 0.1) for _ in range(6)]), np.array([b.within(-1, 1) for _ in range(6)])]
    if b.byte() < 26:
        i = b.byte() % len(args)
        if b.byte() & 1:
            args[i][b.byte() % len(args[i])] = b.number(0.0, 1e3)
        else:
            with np.errstate(over="ignore", invalid="ignore"):
                args[i] = b._variant(args[i], len(args[i]))
    return args


def _ticks(b: Bytes) -> None:
    ctl, chain = _controller(b)
    q0 = np.array(UR5E_HOME if chain.dof == 6 else asmc.AsmcConfig.sawyer()["posture.q0"])
    pose = chain.kinematics(q0).pose_vector
    carried = 0
    for _ in range(60):
        if not b.more():
            return
        args = _tick_arguments(b, q0, pose)
        TickStats.ticks += 1
        try:
            qdd, diag = ctl.step(*args)
        except TYPED:
            continue
        _check_tick(qdd, diag, chain.dof)
        TickStats.accepted += 1
        carried += 1
        TickStats.carried = max(TickStats.carried, carried)
        if b.byte() == 254:
            ctl.reset()
            carried = 0


def _urdf(b: Bytes) -> None:
    text = b.pick([URDF, URDF, UR5E])
    for _ in range(b.byte() % 4):
        at = (b.byte() * 256 + b.byte()) % len(text)
        text = text[:at] + b.text() + text[at + b.byte() % 40 :]
    if b.byte() > 250:
        text = b.text()
    base, tip = b.pick(
        [
            ("right_arm_base_link", "tool_tip"),
            ("right_l0", "right_hand"),
            ("base", "tool_tip"),
            ("shoulder_link", "flange"),
            ("x", "tool_tip"),
            ("", ""),
        ]
    )
    chain = asmc.Chain.from_urdf_string(text, base, tip)
    n = b.pick([chain.dof, chain.dof, chain.dof, 6 if chain.dof == 7 else 7])  # sometimes the other count
    k = chain.kinematics(b.array(n, 0.0, 3.0), b.array(n, 0.0, 1.0) if b.byte() & 1 else None)
    _ = (k.position, k.rotation, k.jacobian_tool, k.jdot_qdot_base)


def _linear_algebra(b: Bytes) -> None:
    rows, cols = 1 + b.byte() % 8, 1 + b.byte() % 8
    a = np.array([[b.number(0.0, 2.0) for _ in range(cols)] for _ in range(rows)])
    p, rank = asmc.pseudo_inverse(a, b.number(1e-9, 1e-8))
    assert p.shape == (cols, rows) and 0 <= rank <= min(rows, cols)
    n = b.pick([6, 7])
    row = b.array(n, 0.0, 1.0)  # any of array()'s variants, as a one-row task
    if isinstance(row, np.ndarray) and row.ndim == 1:
        row = row.reshape(1, -1)
    tasks = [(row if b.byte() < 250 else a, b.array(1, 0.0, 1.0))]
    asmc.solve_hierarchy(tasks, 1e-9)
    asmc.with_jacobian_error(np.ones((6, n)) * b.number(), b.number(0.0, 0.5))


def _recording(b: Bytes) -> None:
    path = _TMP / "fuzz.mcap"
    metadata = {b.text(): b.text() for _ in range(b.byte() % 3)} if b.byte() < 250 else {1: object()}
    ctl = asmc.Asmc(_CHAIN, asmc.AsmcConfig.sawyer())
    q0 = np.array(ctl.config["posture.q0"])
    _, diag = ctl.step(q0, np.zeros(7), np.array([0.0, 0.0, -15.0, 0.0, 0.0, 0.0]), _CHAIN.kinematics(q0).pose_vector)
    with asmc.Recorder(str(path), metadata, chain=_CHAIN if b.byte() & 1 else None) as rec:
        for _ in range(b.byte() % 8):
            t = b.number(1.0, 10.0)
            try:
                match b.byte() % 4:
                    case 0:
                        rec.log(t, b.pick(["info", "error", "warning", "debug", "loud", ""]), b.text())
                    case 1:
                        rec.record(t, diag, b.array(7))
                    case 2:
                        rec.scene(t, [(b.text(), b.array(3), np.eye(3), b.array(3, 0.1), (1.0, 0.5, 0.5, b.number()))])
                    case _:
                        rec.raw_wrenches(t, b.number(0.002), np.array([b.array(6) for _ in range(1 + b.byte() % 3)]))
            except TYPED:
                pass


def one_input(data: bytes) -> None:
    """One fuzz input: an API area chosen by the first byte."""
    b = Bytes(data)
    area = b.pick([_ticks, _ticks, _urdf, _linear_algebra, _recording])
    try:
        area(b)
    except TYPED:
        pass


def main() -> None:
    import atheris

    atheris.instrument_all()
    atheris.Setup(sys.argv, one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main()
