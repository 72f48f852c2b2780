"""One run's figures, drawn from its MCAP log alone (asmc.sim.figures), and
the log read back into the traces the run had in memory."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
from matplotlib.image import imread

from asmc.sim import Scenario, run
from asmc.sim.figures import FIGURES, Run, forces, path, run_figures, save
from asmc.sim.logs import read, rpy_from_quaternion


@pytest.fixture(scope="module")
def logs(tmp_path_factory):
    """A short obstacle run (the tool meets the obstacle at 4 s: an
    inequality row switches on) and a short admittance run, recorded."""
    out = tmp_path_factory.mktemp("figures")
    asmc_run = run(Scenario.load("obstacle-mid", {"duration": 6.0}), record=out / "asmc.mcap")
    cac_run = run(Scenario.load("compare-cac", {"duration": 2.0}), record=out / "cac.mcap")
    return out, asmc_run, cac_run


def test_the_log_reads_back_the_runs_poses_angles_phi_and_commands(logs):
    """The angles come from the logged quaternions (R = Rx(α) Ry(β) Rz(γ),
    converted here) and must match the pose vector the Rust kinematics gave
    the controller; φ and the joint commands are the ones sent."""
    out, result, _ = logs
    traces, _, meta = read(out / "asmc.mcap")
    mem = result.traces
    assert meta["scenario"] == "obstacle-mid" and len(traces.t) == len(mem.t) == 300
    assert traces.pose[:, :3] == pytest.approx(mem.pose[:, :3], abs=1e-9)
    wrapped = np.angle(np.exp(1j * (traces.pose[:, 3:] - mem.pose[:, 3:])))  # α sits near ±π
    assert np.abs(wrapped).max() < 1e-9
    assert np.abs(mem.pose[:, 4]).max() > 1e-4  # β moves: the check is not of zeros
    assert traces.phi == pytest.approx(mem.phi, abs=1e-9) and traces.command == pytest.approx(mem.command, abs=1e-9)
    assert traces.active[:, 3:].any(), "the obstacle never switched an inequality row on"


def test_roll_pitch_yaw_of_a_quaternion_follows_the_librarys_convention():
    a, b, g = 0.3, -0.2, 1.1
    half = [np.array([np.cos(v / 2), *(np.sin(v / 2) * e)]) for v, e in zip((a, b, g), np.eye(3), strict=True)]

    def mul(p, q):  # Hamilton product, (w, x, y, z)
        w1, v1, w2, v2 = p[0], p[1:], q[0], q[1:]
        return np.array([w1 * w2 - v1 @ v2, *(w1 * v2 + w2 * v1 + np.cross(v1, v2))])

    w, x, y, z = mul(mul(half[0], half[1]), half[2])  # Rx(α) Ry(β) Rz(γ)
    assert rpy_from_quaternion(x, y, z, w) == pytest.approx((a, b, g), abs=1e-12)


def _drawn(png) -> np.ndarray:
    image = imread(png)
    assert image.ndim == 3 and image.shape[0] > 200 and image.shape[1] > 300
    return image


def test_every_figure_of_a_run_is_drawn_from_its_log(logs):
    out, _, _ = logs
    written = run_figures(out / "asmc.mcap", out / "asmc-figures")
    assert sorted(p.name for p in written) == sorted(f"asmc-{name}.png" for name in FIGURES)
    for p in written:
        image = _drawn(p)
        assert image[..., :3].std() > 0.05, f"{p.name} is blank"
    cac = run_figures(out / "cac.mcap", out / "cac-figures")  # no σ, no switching gains
    assert sorted(p.name for p in cac) == ["cac-forces.png", "cac-joints.png", "cac-path.png", "cac-pitch.png"]


def test_two_runs_side_by_side(logs):
    out, _, _ = logs
    a, b = Run.load(out / "asmc.mcap", "ASMC"), Run.load(out / "cac.mcap", "CAC")
    for draw in (forces, path):
        fig = draw(a, b)
        assert [ax.get_title() for ax in fig.axes if ax.get_title()] == ["ASMC", "CAC"]
        _drawn(save(fig, out / f"side-{draw.__name__}.png"))


def test_report_plot_on_the_command_line(logs, tmp_path):
    out, _, _ = logs
    done = subprocess.run(
        [sys.executable, "-m", "asmc.sim.cli", "report", str(out / "asmc.mcap"), "--plot", "--plot-dir", str(tmp_path)],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.glob("*.png")) == sorted(f"asmc-{name}.png" for name in FIGURES)
    assert "figure:" in done.stdout
