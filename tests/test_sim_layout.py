"""The Foxglove layout (asmc.sim.layout): every topic and message path it
names exists in a recorded log and holds a number there; its panel tree and
its panels agree; a recorded run writes it beside the log, and
`asmc-sim layout` alone."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import defaultdict

import pytest
from mcap.reader import make_reader

from asmc.sim import Scenario, run
from asmc.sim.layout import layout, paths, topics


@pytest.fixture(scope="module")
def recorded(tmp_path_factory):
    path = tmp_path_factory.mktemp("layout") / "obstacle-mid.mcap"
    run(Scenario.load("obstacle-mid", {"duration": 2.0}), record=path)
    messages = defaultdict(list)
    with path.open("rb") as f:
        for _, channel, message in make_reader(f).iter_messages():
            messages[channel.topic].append(json.loads(message.data))
    return path, messages


def _field(message, parts):
    for p in parts:
        message = message[p]
    return message


def test_every_path_the_layout_plots_is_a_number_in_the_log(recorded):
    _, messages = recorded
    assert len(paths()) >= 20
    for path in paths():
        topic, _, field = path.partition(".")
        assert messages.get(topic), f"{path}: no {topic} messages in the log"
        values = [_field(m, field.split(".")) for m in messages[topic]]
        assert all(isinstance(v, int | float) for v in values), f"{path}: not numbers"


def test_every_topic_the_layout_shows_is_in_the_log(recorded):
    _, messages = recorded
    missing = [t for t in topics() if not messages.get(t)]
    assert missing == [], missing
    targets = messages["/asmc/targets"][0]
    assert targets == {"fz_ref": -15.0, "fx_max": 20.0, "fx_min": -20.0, "fy_max": 20.0, "fy_min": -20.0}


def test_the_panel_tree_and_the_panels_agree():
    d = layout()

    def leaves(node):
        if isinstance(node, str):
            return [node]
        assert node["direction"] in ("row", "column")
        return leaves(node["first"]) + leaves(node["second"])

    placed = leaves(d["layout"])
    assert sorted(placed) == sorted(d["configById"]), "a panel placed twice, or configured but not placed"
    kinds = {key.split("!")[0] for key in placed}
    assert kinds == {"3D", "Plot", "RosOut"}


def test_a_recorded_run_writes_the_layout_beside_its_log_and_the_command_line_alone(recorded, tmp_path):
    path, _ = recorded
    assert json.loads(path.with_suffix(".layout.json").read_text()) == layout()
    done = subprocess.run(
        [sys.executable, "-m", "asmc.sim.cli", "layout", "-o", "x.json"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert json.loads((tmp_path / "x.json").read_text()) == layout()
