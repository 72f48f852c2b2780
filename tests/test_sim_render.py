"""Videos of recorded runs (asmc.sim.render, `asmc-sim render`): a 1 s
render of a short log has the frames, the size and a picture (not blank,
the overlay drawn, the arm moving); bad options are clear errors."""

from __future__ import annotations

import subprocess
import sys

import imageio_ffmpeg  # the render extra; the test extra has it
import numpy as np
import pytest

from asmc.sim import Scenario, run
from asmc.sim.render import RenderError, parse_size, read, render

CLI = [sys.executable, "-m", "asmc.sim.cli"]


@pytest.fixture(scope="module")
def log(tmp_path_factory):
    path = tmp_path_factory.mktemp("render") / "obstacle-mid.mcap"
    run(Scenario.load("obstacle-mid", {"duration": 3.0}), record=path)
    return path


def frames(path):
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = reader.__next__()
    w, h = meta["size"]
    return meta, [np.frombuffer(f, dtype=np.uint8).reshape(h, w, 3) for f in reader]


def test_a_one_second_render_has_its_frames_size_and_a_picture(log, tmp_path):
    out = tmp_path / "clip.mp4"
    done = render(log, out, fps=30, size=(320, 240), start=1.0, end=2.0)
    assert done["frames"] == 31 and done["size"] == [320, 240]
    meta, video = frames(out)
    assert meta["size"] == (320, 240) and meta["fps"] == pytest.approx(30)
    assert len(video) == 31
    picture = video[15][40:, :]  # below the overlay
    assert picture.std() > 10, "a blank frame"
    assert video[15][:30, :150].max() > 200, "no overlay text"
    assert np.abs(video[0].astype(int) - video[-1].astype(int)).mean() > 0.1, "nothing moves in 1 s of the circle"


def test_the_replay_reads_what_the_run_recorded(log):
    rp = read(log)
    assert len(rp.t) == 150 and rp.q.shape == (150, 7) and rp.wrench.shape == (150, 6)
    assert rp.targets == (-15.0, 20.0, 20.0) and rp.scene and "plate" in rp.scene[0]


def test_bad_options_are_clear_errors(log, tmp_path):
    with pytest.raises(RenderError, match="WIDTHxHEIGHT"):
        parse_size("big")
    with pytest.raises(RenderError, match="even sizes"):
        parse_size("641x480")
    with pytest.raises(RenderError, match=r"the log runs from 0 to 2\.98 s"):
        render(log, tmp_path / "x.mp4", start=10.0)
    done = subprocess.run(
        [*CLI, "render", str(log), "--size", "x"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2 and "WIDTHxHEIGHT" in done.stderr and "Traceback" not in done.stderr


def test_run_with_video_renders_at_the_end(tmp_path):
    done = subprocess.run(
        [*CLI, "run", "circle", "--out", ".", "--set", "duration=0.5", "--quiet", "--video", "--size", "160x120"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert "video: circle.mp4" in done.stdout
    _, video = frames(tmp_path / "circle.mp4")
    assert len(video) == 15 and video[0].shape == (120, 160, 3)
