"""Figures of one run, or two side by side, in the style of the paper's
Figs. 2–5 and 10–13, drawn from the run's MCAP log alone
(:func:`asmc.sim.logs.read`): nothing but the log is needed, so a log from
a real arm with the same topics draws the same way.

Each figure is a function taking :class:`Run` objects and returning a
:class:`matplotlib.figure.Figure`:

- :func:`forces`: Fz with its reference, Fx and Fy with their limits ±Fmax,
  the torques Fα, Fβ (the paper's names for the moments about the tool's x
  and y axes) with their reference 0;
- :func:`constraints`: σ of each level-1 row (the inequality rows' limit is
  σ ≤ 0) and φ = σ + K σ̇, with the inequality rows' active stretches
  shaded;
- :func:`chatter`: the equality constraints σeq,z = Fz − Fz,ref, σeq,α =
  Fα, σeq,β = Fβ with bands of a given peak (the paper's §7.5);
- :func:`gains`: the switching gains u⁺ = W̄ u⁺ of every level-1 row;
- :func:`path`: the tool's path against the reference, top view (x, y) and
  3-D;
- :func:`joints`: the joint velocity commands;
- :func:`pitch`: |β| of the tool, the paper's Fig. 4a (bottom).

Several runs given to one function are drawn side by side (forces, path,
joints: one column each) or overlaid (gains, pitch), labelled with
:attr:`Run.label`. :func:`run_figures` writes one run's set as PNG files,
which ``asmc-sim report RUN.mcap --plot`` calls.

Signs and frames as everywhere in asmc: the wrench is the environment on
the tool in the tool frame (pressing gives Fz < 0), poses are in the robot's
base frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np

from asmc.sim.controllers import sliding_mode
from asmc.sim.metrics import ROWS, Limits, Traces

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

#: Colours of the paper's plots: measured thin blue, reference thick red.
MEASURED, REFERENCE, LIMIT = "tab:blue", "tab:red", "0.4"
#: Row names as the paper writes them.
ROW_LABELS = {"z": "z", "alpha": "α", "beta": "β", "x": "x", "y": "y"}


@dataclass
class Run:
    """One run to draw: its traces and limits (from its log) and a label."""

    traces: Traces
    limits: Limits
    label: str
    #: What the log's metadata says (scenario, controller, …).
    metadata: dict[str, str]

    @classmethod
    def load(cls, path: str | Path, label: str | None = None) -> Run:
        """A run from its MCAP log; `label` defaults to the scenario's name
        in the log (or the file's stem)."""
        from asmc.sim.logs import read

        traces, limits, metadata = read(path)
        return cls(traces, limits, label or metadata.get("scenario") or Path(path).stem, metadata)

    @property
    def controller(self) -> str:
        return self.metadata.get("controller", "asmc")


def forces(*runs: Run) -> Figure:
    """Fz with its reference; Fx, Fy with ±Fmax; Fα, Fβ with 0 (paper's
    Figs. 10a–b, 11a–b): one column per run."""
    fig, axes = _grid(3, len(runs), sharex="col", height=2.0)
    for col, run in enumerate(runs):
        tr, lim = run.traces, run.limits
        a = axes[0][col]
        a.plot(tr.t, tr.wrench[:, 2], color=MEASURED, lw=0.6, label="Fz")
        a.axhline(lim.fz_ref, color=REFERENCE, lw=1.5, label="Fz,ref")
        a.set_ylabel("Fz [N]")
        a.set_title(run.label)
        a = axes[1][col]
        a.plot(tr.t, tr.wrench[:, 0], color=MEASURED, lw=0.6, label="Fx")
        a.plot(tr.t, tr.wrench[:, 1], color="tab:cyan", lw=0.6, label="Fy")
        for bound in (lim.fx_max, -lim.fx_max):
            a.axhline(bound, color=LIMIT, lw=1.0, ls="--")
        a.set_ylabel("Fx, Fy [N]")
        a = axes[2][col]
        a.plot(tr.t, tr.wrench[:, 3], color=MEASURED, lw=0.6, label="Fα")
        a.plot(tr.t, tr.wrench[:, 4], color="tab:cyan", lw=0.6, label="Fβ")
        a.axhline(0.0, color=REFERENCE, lw=1.0)
        a.set_ylabel("Fα, Fβ [N·m]")
        a.set_xlabel("time [s]")
        for a in (axes[0][col], axes[1][col], axes[2][col]):
            a.legend(loc="upper right", fontsize="x-small", ncol=2)
    return fig


def constraints(*runs: Run) -> Figure:
    """σ and φ of each level-1 row; the inequality rows' active stretches
    shaded (paper's Fig. 5). One column per run."""
    fig, axes = _grid(len(ROWS), len(runs), sharex="col", height=1.4)
    for col, run in enumerate(runs):
        tr = run.traces
        for i, row in enumerate(ROWS):
            a = axes[i][col]
            a.plot(tr.t, tr.sigma[:, i], color=MEASURED, lw=0.6, label=f"σ{ROW_LABELS[row]}")
            if tr.phi is not None:
                a.plot(tr.t, tr.phi[:, i], color="tab:orange", lw=0.4, alpha=0.7, label=f"φ{ROW_LABELS[row]}")
            a.axhline(0.0, color=LIMIT, lw=0.8, ls="--")
            if i >= 3:
                _shade(a, tr.t, tr.active[:, i])
            a.set_ylabel(f"{ROW_LABELS[row]} [N]" if i in (0, 3, 4) else f"{ROW_LABELS[row]} [N·m]")
            a.legend(loc="upper right", fontsize="x-small", ncol=2)
        axes[0][col].set_title(run.label)
        axes[-1][col].set_xlabel("time [s]")
    return fig


def chatter(*runs: Run, peaks: tuple[float, float, float] | None = None) -> Figure:
    """σeq,z = Fz − Fz,ref, σeq,α = Fα and σeq,β = Fβ after the settle and
    in contact (the paper's §7.5 on Figs. 5, 10b, 11b), with ±`peaks`
    (N, N·m, N·m) dashed: one column per run."""
    fig, axes = _grid(3, len(runs), sharex="col", height=1.6)
    for col, run in enumerate(runs):
        tr, lim = run.traces, run.limits
        keep = (tr.t >= lim.settle) & (tr.contact if tr.contact is not None else True)
        t = np.where(keep, tr.t, np.nan)
        for i, (values, label, unit) in enumerate(
            (
                (tr.wrench[:, 2] - lim.fz_ref, "σeq,z", "N"),
                (tr.wrench[:, 3], "σeq,α", "N·m"),
                (tr.wrench[:, 4], "σeq,β", "N·m"),
            )
        ):
            a = axes[i][col]
            a.plot(t, values, color=MEASURED, lw=0.5, label=label)
            if peaks is not None:
                for bound in (peaks[i], -peaks[i]):
                    a.axhline(bound, color=LIMIT, lw=1.0, ls="--")
            a.set_ylabel(f"{label} [{unit}]")
            a.legend(loc="upper right", fontsize="x-small")
        axes[0][col].set_title(run.label)
        axes[-1][col].set_xlabel("time [s]")
    return fig


def gains(*runs: Run, rows: tuple[str, ...] = ROWS, weights: bool = False) -> Figure:
    """The switching gains u⁺ = W̄ u⁺ over time (with `weights`, the
    adaptive weights W̄ themselves: the values the paper's figures label
    u⁺x, see ``obstacle-mid.toml``), one panel per row, the runs overlaid
    (paper's Figs. 2a, 3, 4a top)."""
    fig, axes = _grid(len(rows), 1, sharex="col", height=1.6, width=7.0)
    values = "weights" if weights else "gains"
    for i, row in enumerate(rows):
        a = axes[i][0]
        k = ROWS.index(row)
        for run in runs:
            a.plot(run.traces.t, getattr(run.traces, values)[:, k], lw=0.9, label=run.label)
        a.set_ylabel(f"W̄{ROW_LABELS[row]}" if weights else f"u⁺{ROW_LABELS[row]}")
        a.legend(loc="upper right", fontsize="x-small")
    axes[-1][0].set_xlabel("time [s]")
    return fig


def pitch(*runs: Run) -> Figure:
    """|β| of the tool over time, the runs overlaid (paper's Fig. 4a,
    bottom)."""
    fig, axes = _grid(1, 1, height=2.2, width=7.0)
    a = axes[0][0]
    for run in runs:
        a.plot(run.traces.t, np.abs(run.traces.pose[:, 4]), lw=0.7, label=run.label)
    a.set_ylabel("|β| [rad]")
    a.set_xlabel("time [s]")
    a.legend(loc="upper right", fontsize="x-small")
    return fig


def path(*runs: Run, three_d: bool = True) -> Figure:
    """The tool's path (thin blue) against the reference (thick red): a top
    view (x, y) per run and, with `three_d`, a 3-D view under it (paper's
    Figs. 2b, 4b, 10c–d, 11, 13)."""
    from matplotlib.figure import Figure

    n = len(runs)
    fig = Figure(figsize=(3.6 * n, 7.0 if three_d else 3.6), layout="constrained")
    for col, run in enumerate(runs):
        tr = run.traces
        a = fig.add_subplot(2 if three_d else 1, n, col + 1)
        a.plot(tr.reference[:, 0], tr.reference[:, 1], color=REFERENCE, lw=2.0, label="reference")
        a.plot(tr.pose[:, 0], tr.pose[:, 1], color=MEASURED, lw=0.5, label="tool")
        a.set_aspect("equal", adjustable="datalim")
        a.set_xlabel("X [m]")
        a.set_ylabel("Y [m]")
        a.set_title(run.label)
        a.legend(loc="upper right", fontsize="x-small")
        if three_d:
            b = fig.add_subplot(2, n, n + col + 1, projection="3d")
            b.plot(tr.reference[:, 0], tr.reference[:, 1], tr.reference[:, 2], color=REFERENCE, lw=2.0)
            b.plot(tr.pose[:, 0], tr.pose[:, 1], tr.pose[:, 2], color=MEASURED, lw=0.5)
            b.set_xlabel("X [m]")
            b.set_ylabel("Y [m]")
            b.set_zlabel("Z [m]")
    return fig


def joints(*runs: Run) -> Figure:
    """The joint velocity commands q̇c, one column per run (a log without
    them draws an empty panel saying so)."""
    fig, axes = _grid(1, len(runs), height=2.6)
    for col, run in enumerate(runs):
        a = axes[0][col]
        command = run.traces.command
        if command is None or len(command) == 0:
            a.text(0.5, 0.5, "no joint commands in this log", ha="center", va="center", transform=a.transAxes)
        else:
            for j in range(command.shape[1]):
                a.plot(run.traces.t, command[:, j], lw=0.6, label=f"q̇c{j}")
            a.legend(loc="upper right", fontsize="x-small", ncol=4)
        a.set_title(run.label)
        a.set_xlabel("time [s]")
        a.set_ylabel("q̇c [rad/s]")
    return fig


#: What :func:`run_figures` writes, by file suffix.
FIGURES = {"forces": forces, "constraints": constraints, "gains": gains, "path": path, "joints": joints, "pitch": pitch}


def run_figures(log: str | Path, out: str | Path | None = None, dpi: int = 110, run: Run | None = None) -> list[Path]:
    """Every figure of one run, from its MCAP log (or `run`, the log
    already read), as ``STEM-NAME.png`` in `out` (default: beside the log);
    the admittance controller has no σ and no switching gains, so those two
    are left out for it. Returns the files written."""
    run = run if run is not None else Run.load(log)
    if len(run.traces.t) == 0:
        raise ValueError(f"{log}: the run has no control ticks to draw")
    directory = Path(out) if out is not None else Path(log).parent
    directory.mkdir(parents=True, exist_ok=True)
    written = []
    for name, draw in FIGURES.items():
        if not sliding_mode(run.controller) and name in ("constraints", "gains"):
            continue
        written.append(save(draw(run), directory / f"{Path(log).stem}-{name}.png", dpi=dpi))
    return written


def save(fig: Figure, path: str | Path, dpi: int = 110) -> Path:
    """Write `fig` as a PNG."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(p, dpi=dpi)
    return p


def _grid(
    rows: int,
    cols: int,
    *,
    sharex: bool | Literal["none", "all", "row", "col"] = False,
    height: float = 2.0,
    width: float = 5.0,
) -> tuple[Figure, np.ndarray]:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width * cols, height * rows), layout="constrained")
    axes = fig.subplots(rows, cols, sharex=sharex, squeeze=False)
    return fig, axes


def _shade(a: Axes, t: np.ndarray, active: np.ndarray) -> None:
    """Shade the stretches where `active` holds."""
    on = np.asarray(active, dtype=bool)
    if not on.any():
        return
    edges = np.flatnonzero(np.diff(np.concatenate([[0], on.astype(np.int8), [0]])))
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        a.axvspan(t[start], t[stop - 1] + dt, color="tab:green", alpha=0.15, lw=0)
