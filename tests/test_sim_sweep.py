"""Sweeps: keys with list indices, grids and draws, the table, resume,
Ctrl-C, raising runs, recording, and the same table on every backend."""

from __future__ import annotations

import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from asmc.sim.backends import Outcome, Task, execute
from asmc.sim.scenario import Scenario, ScenarioError, join_key, names, split_key
from asmc.sim.sweep import SWEEPS, TIMING, Sweep, is_metric, parse_grid, parse_random, sweep

#: A 2 × 2 sweep of a 1 s scenario: the backends' common test.
GRID = {"scene.friction": [0.2, 0.4], "config.tracking.kv": [2.0, 4.0]}
SHORT = {"duration": 1.0}


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "asmc.sim.cli", *args], cwd=cwd, capture_output=True, text=True, check=False
    )


def same_runs(a: pd.DataFrame, b: pd.DataFrame) -> None:
    """Equal tables but for the columns that time the machine."""
    drop = [c for c in TIMING if c in a]
    pd.testing.assert_frame_equal(a.drop(columns=drop), b.drop(columns=drop))


# ------------------------------------------------------------ keys and values


def test_keys_split_into_names_and_indices_and_join_back():
    for key, parts in [
        ("duration", ["duration"]),
        ("config.tracking.kv", ["config", "tracking", "kv"]),
        ("config.weights[3]", ["config", "weights", 3]),
        ("obstacle[0].path[12].t", ["obstacle", 0, "path", 12, "t"]),
        ("config.weights[3,4]", ["config", "weights", (3, 4)]),
        ("config.gain_modes[0,2].leak", ["config", "gain_modes", (0, 2), "leak"]),
    ]:
        assert split_key(key) == parts
        assert join_key(parts) == key
    for bad in ("", ".x", "a..b", "a[x]", "a[1", "[0]", "a b", "a[1,]"):
        with pytest.raises(ScenarioError, match="not a key"):
            split_key(bad)


def test_an_index_sets_one_element_of_a_list_anywhere():
    s = Scenario.load(
        "obstacle-mid",
        {
            "config.weights[3]": 0.2,
            "config.gain_modes[4].window": 3,
            "scene.servo_kp[6]": 1000.0,
            "sensor.bias[2]": 0.5,
            "obstacle[0].path[0].x": -0.25,
        },
    )
    cfg = s.controller_config()
    assert cfg["weights"] == [0.33, 0.3, 0.3, 0.2, 0.069]
    assert [g["window"] for g in cfg["gain_modes"]][3:] == [1, 3]  # the preset: 1
    assert s.scene_config().servo_kp == (51200.0,) * 4 + (32000.0,) * 2 + (1000.0,)
    assert s.sensor["bias"] == [0.62, -0.48, 0.5, 0.012, -0.009, 0.004]  # NANO25_BIAS, one set
    assert s.obstacle[0]["path"][0] == {"t": 0.0, "x": -0.25, "y": 0.0}
    assert Scenario.load("obstacle-mid").obstacle[0]["path"][0]["x"] == -0.2015  # the file is untouched
    both = Scenario.load("obstacle-mid", {"config.weights[3,4]": 1.15, "scene.servo_kp[0, 6]": 1.0})
    assert both.controller_config()["weights"] == [0.33, 0.3, 0.3, 1.15, 1.15]
    assert both.scene_config().servo_kp == (1.0,) + (51200.0,) * 3 + (32000.0,) * 2 + (1.0,)
    rows = Scenario.load("obstacle-mid", {"config.gain_modes[0,2].leak": 0.5}).controller_config()["gain_modes"]
    assert [g["leak"] for g in rows] == [0.5, 0.04, 0.5, 0.0, 0.0]  # the rest of the key in each row named


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"config.weights[5]": 0.1}, "config.weights[5]: `weights[5]` is past the end (the list has 5 entries)"),
        ({"config.weights[4,5]": 0.1}, "`weights[4,5]` is past the end"),
        ({"config.nope[0]": 0.1}, "config.nope[0]: unknown key"),
        ({"config.ts[0]": 0.1}, "indexes something that is not a list"),
        ({"scene.servo_kp[7]": 1.0}, "`servo_kp[7]` is past the end"),
        ({"scene.friction[0]": 1.0}, "`scene.friction` is not a list"),
        ({"scene.nope[0]": 1.0}, "unknown key `scene.nope`"),
        ({"obstacle[1].size": [0.1, 0.1, 0.1]}, "`obstacle[1]` is past the end (the list has 1 entries)"),
        ({"duration[0]": 1.0}, "duration[0]: `duration` is not a table"),
    ],
)
def test_a_bad_index_names_the_key(override, message):
    with pytest.raises(ScenarioError) as e:
        Scenario.load("obstacle-mid", override)
    assert message in str(e.value), str(e.value)


def test_grid_and_draw_values_parse_from_the_command_line():
    assert parse_grid("scene.obstacle_stiffness=500,1000,2000") == ("scene.obstacle_stiffness", [500, 1000, 2000])
    assert parse_grid("scene.friction=0.1:0.5:5") == ("scene.friction", [0.1, 0.2, 0.3, 0.4, 0.5])
    assert parse_grid("k=1:100:3:log") == ("k", [1.0, 10.0, 100.0])
    assert parse_grid("config.rate_filter_hz=none,10") == ("config.rate_filter_hz", ["none", 10])
    assert parse_grid("config.weights=[1, 2], [3, 4]") == ("config.weights", [[1, 2], [3, 4]])
    assert parse_random("scene.friction=0.1:0.5") == ("scene.friction", (0.1, 0.5, "linear"))
    assert parse_random("k=10:1000:log") == ("k", (10.0, 1000.0, "log"))
    assert parse_random("config.gain_modes[3].window=0:3") == ("config.gain_modes[3].window", (0, 3, "integer"))
    for bad, message in [
        ("duration", "expected KEY=VALUES"),
        ("k=0:1:2:log", "log needs LO, HI > 0"),
        ("k=1:0:2.5", "N ≥ 1"),
    ]:
        with pytest.raises(ScenarioError, match=message):
            parse_grid(bad)
    with pytest.raises(ScenarioError, match="expected KEY=LO:HI"):
        parse_random("k=1")
    with pytest.raises(ScenarioError, match="LO ≤ HI"):
        parse_random("k=2:1")


def test_runs_are_grid_points_times_draws_times_seeds():
    sw = Sweep.load("circle").extend(
        grid=GRID, random={"sensor.noise": (0.0, 0.1)}, samples=3, seeds=2, overrides={"seed": 5}
    )
    runs = sw.runs()
    assert len(runs) == 2 * 2 * 3 * 2
    assert [r.index for r in runs] == list(range(24))
    assert [r.seed for r in runs[:4]] == [5, 6, 5, 6]  # seeds s, s + 1 from the scenario's seed
    assert list(runs[0].settings) == ["scene.friction", "config.tracking.kv", "sensor.noise"]
    assert runs[0].scenario.scene["friction"] == 0.2 and runs[-1].scenario.scene["friction"] == 0.4
    assert runs[-1].scenario.controller_config()["tracking.kv"] == 4.0
    noise = [r.settings["sensor.noise"] for r in runs[:6:2]]
    assert len(set(noise)) == 3 and all(0.0 <= v <= 0.1 for v in noise)
    assert noise == [r.settings["sensor.noise"] for r in sw.runs()[:6:2]]  # the draws are seeded
    other = sw.extend(draw_seed=1).runs()
    assert noise != [r.settings["sensor.noise"] for r in other[:6:2]]
    assert len({r.id for r in runs}) == len(runs)
    assert runs[3].id == sw.runs()[3].id  # a run's id is its resolved scenario


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"grid": {"scene.frction": [0.1]}}, "scene.frction: unknown key"),
        ({"grid": {"config.tracking.kv": [2.0, -1.0]}}, "config.tracking.kv"),
        ({"grid": {"config.tracking.kv": []}}, "non-empty list"),
        ({"grid": {"scenario": "circle"}}, "non-empty list of values, got 'circle'"),
        ({"random": {"sensor.noise": (0.0, 0.1)}}, "need --samples"),
        ({"samples": 3}, "no --random key"),
        ({"seeds": 0}, "seeds: expected an integer ≥ 1"),
        ({"record": "some"}, "record: expected one of"),
        ({"plot": ["max_fy"]}, "plot: unknown metric `max_fy`"),
    ],
)
def test_a_bad_sweep_is_refused_before_any_run(tmp_path, change, message):
    with pytest.raises(ScenarioError) as e:
        sweep("circle", overrides=SHORT, out=tmp_path, jobs=1, progress=False, **change)
    assert message in str(e.value), str(e.value)
    assert not list(tmp_path.glob("runs/*.json"))


def test_the_bad_value_is_named_with_its_run():
    with pytest.raises(ScenarioError, match=r"config.tracking.kv.*in the run with config.tracking.kv=-1"):
        Sweep.load("circle").extend(grid={"config.tracking.kv": [2.0, -1.0]}).runs()


def test_metric_names_are_those_a_run_reports():
    m = execute(Task("x", Scenario.load("circle", {"duration": 0.2}))).metrics
    assert is_metric("max_abs_fy") and is_metric("final_weights.y") and is_metric("task_time")
    assert not is_metric("max_fy")
    from asmc.sim.sweep import _flatten

    assert all(is_metric(k) for k in _flatten(m) if k not in ("scenario", "controller")), _flatten(m)


# --------------------------------------------------------------- sweep files


@pytest.mark.parametrize("path", sorted(SWEEPS.glob("*.toml")), ids=lambda p: p.stem)
def test_every_shipped_sweep_loads_and_its_runs_check(path):
    sw = Sweep.load(path.stem)
    assert sw.description and sw.varied()
    assert len(sw.runs()) >= 2
    assert path.stem not in names(), "a sweep named like a scenario hides it from `asmc-sim sweep NAME`"


def test_the_command_line_lists_the_shipped_sweeps(tmp_path):
    listed = cli("list", "sweeps", cwd=tmp_path)
    assert listed.returncode == 0, listed.stderr
    assert [line.split()[0] for line in listed.stdout.splitlines()] == sorted(p.stem for p in SWEEPS.glob("*.toml"))
    assert re.search(r"^obstacle-stiffness +obstacle-mid +12 runs ", listed.stdout, re.M), listed.stdout


def test_one_sweep_runs_several_scenarios_with_the_same_settings(tmp_path):
    sw = Sweep.load("circle").extend(grid={"scenario": ["circle", "obstacle-mid"], "scene.friction": [0.2, 0.4]})
    runs = sw.runs()
    assert [(r.scenario.name, r.scenario.scene["friction"]) for r in runs] == [
        ("circle", 0.2),
        ("circle", 0.4),
        ("obstacle-mid", 0.2),
        ("obstacle-mid", 0.4),
    ]
    assert runs[2].scenario.obstacle and not runs[0].scenario.obstacle
    table = sweep(sw, overrides=SHORT, out=tmp_path, jobs=1, progress=False)
    assert list(table["scenario"]) == ["circle", "circle", "obstacle-mid", "obstacle-mid"]
    with pytest.raises(ScenarioError, match="no scenario named 'nope'"):
        Sweep.load("circle").extend(grid={"scenario": ["nope"]}).runs()


def test_a_sweep_file_finds_a_scenario_beside_it(tmp_path):
    (tmp_path / "mine.toml").write_text('extends = "circle"\nduration = 0.4\n')
    f = tmp_path / "study.toml"
    f.write_text(
        'scenario = "mine"\ndescription = "d"\nseeds = 2\nplot = ["tracking_rms"]\n'
        '[set]\n"scene.friction" = 0.5\n[grid]\n"config.tracking.kv" = [2.0, 4.0]\n'
    )
    sw = Sweep.load(f)
    runs = sw.runs()
    assert sw.name == "study" and len(runs) == 4
    assert runs[0].scenario.duration == 0.4 and runs[0].scenario.scene["friction"] == 0.5
    (tmp_path / "typo.toml").write_text('scenario = "circle"\n[grids]\nx = [1]\n')
    with pytest.raises(ScenarioError, match="unknown sweep key `grids`"):
        Sweep.load(tmp_path / "typo.toml")


# ------------------------------------------------------------ running sweeps


def test_a_sweep_gives_one_row_per_run_with_settings_metrics_and_a_figure(tmp_path):
    table = sweep("circle", grid=GRID, overrides=SHORT, out=tmp_path, jobs=1, progress=False)
    assert len(table) == 4 and list(table["run"]) == [0, 1, 2, 3]
    assert list(table.columns[:6]) == ["run", "id", "scene.friction", "config.tracking.kv", "seed", "faulted"]
    assert list(table["scene.friction"]) == [0.2, 0.2, 0.4, 0.4]
    assert list(table["config.tracking.kv"]) == [2.0, 4.0, 2.0, 4.0]
    assert (table["ticks"] == 50).all() and not table["faulted"].any() and (table["error"] == "").all()
    assert {"final_weights.y", "max_sigma_inequality.x", "friction.tool", "task_time", "wall_time"} <= set(table)
    # The table's metrics are the runs' own.
    one = execute(Task("x", Scenario.load("circle", SHORT | {"scene.friction": 0.4, "config.tracking.kv": 2.0})))
    assert table.loc[2, "tracking_rms"] == one.metrics["tracking_rms"]
    assert table.loc[2, "final_weights.z"] == one.metrics["final_weights"]["z"]
    # pandas reads it back in one call, CSV and Parquet alike.
    same_runs(pd.read_csv(tmp_path / "results.csv", keep_default_na=False), table)
    same_runs(pd.read_parquet(tmp_path / "results.parquet"), table)
    mixed = sweep("circle", grid={"config.rate_filter_hz": ["none", 10.0]}, overrides=SHORT, out=tmp_path / "m", jobs=1)
    assert list(pd.read_parquet(tmp_path / "m" / "results.parquet")["config.rate_filter_hz"]) == ["none", "10.0"]
    assert list(mixed["config.rate_filter_hz"]) == ["none", 10.0]  # the table keeps the values
    assert (tmp_path / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert json.loads((tmp_path / "sweep.json").read_text())["grid"] == GRID
    assert not list(tmp_path.glob("runs/*.mcap"))  # record = "none"


def payloads(path) -> list[tuple[str, int, bytes]]:
    """Every message of an MCAP log: topic, log time, payload bytes."""
    from mcap.reader import make_reader

    with open(path, "rb") as f:
        return [(c.topic, m.log_time, m.data) for _, c, m in make_reader(f).iter_messages(log_time_order=False)]


def test_the_pool_and_local_ray_give_the_same_table_and_logs_as_one_process(tmp_path):
    """Determinism across backends: the same metrics, and bit-identical MCAP
    message payloads (the controller's outputs among them) for each run."""
    kw = {"grid": GRID, "overrides": SHORT, "record": "all", "progress": False}
    one = sweep("circle", out=tmp_path / "one", jobs=1, **kw)
    pool = sweep("circle", out=tmp_path / "pool", jobs=2, **kw)
    ray = sweep("circle", out=tmp_path / "ray", jobs=2, ray=True, **kw)
    same_runs(pool, one)
    same_runs(ray, one)
    assert len(set(one["tracking_rms"])) == 4  # the settings matter: not four copies of one run
    for run_id in one["id"]:
        here = payloads(tmp_path / "one" / "runs" / f"{run_id}.mcap")
        assert len(here) > 400  # 50 ticks of a dozen topics
        assert payloads(tmp_path / "pool" / "runs" / f"{run_id}.mcap") == here
        assert payloads(tmp_path / "ray" / "runs" / f"{run_id}.mcap") == here


def test_a_sweep_resumes_where_it_stopped(tmp_path):
    first = sweep("circle", grid=GRID, overrides=SHORT, out=tmp_path, jobs=1, progress=False)
    again = sweep("circle", grid=GRID, overrides=SHORT, out=tmp_path, jobs=1, progress=False)
    pd.testing.assert_frame_equal(first, again)  # timing too: nothing ran again
    lost = tmp_path / "runs" / f"{first.loc[1, 'id']}.json"
    lost.unlink()
    wider = sweep(
        "circle",
        grid=GRID | {"config.tracking.kv": [2.0, 4.0, 6.0]},
        overrides=SHORT,
        out=tmp_path,
        jobs=1,
        progress=False,
    )
    assert len(wider) == 6 and lost.is_file()
    kept = wider.set_index("id").loc[first["id"], "task_time"]
    assert (kept.to_numpy() == first["task_time"].to_numpy()).sum() == 3  # all but the lost one were reused


def test_ctrl_c_keeps_the_finished_runs_and_the_next_call_resumes(tmp_path, monkeypatch):
    import asmc.sim.backends as backends

    calls = []

    def interrupted(task: Task) -> Outcome:
        calls.append(task.id)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return execute(task)

    monkeypatch.setattr(backends, "execute", interrupted)
    with pytest.raises(KeyboardInterrupt):
        sweep("circle", grid=GRID, overrides=SHORT, out=tmp_path, jobs=1, progress=False)
    kept = pd.read_csv(tmp_path / "results.csv", keep_default_na=False)
    assert list(kept["run"]) == [0, 1]
    monkeypatch.setattr(backends, "execute", execute)
    table = sweep("circle", grid=GRID, overrides=SHORT, out=tmp_path, jobs=1, progress=False)
    assert list(table["run"]) == [0, 1, 2, 3]
    assert list(table["task_time"][:2]) == list(kept["task_time"])


def test_ctrl_c_on_the_command_line_stops_the_pool_and_keeps_what_finished(tmp_path):
    args = [sys.executable, "-m", "asmc.sim.cli", "sweep", "circle", "--grid", "duration=0.2,0.4,300,300,300,300"]
    # A shell's background job (CI's, for one) starts with SIGINT ignored, and
    # a child inherits that; with a handler here the child starts with the
    # default, as from a terminal.
    ignored = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        proc = subprocess.Popen([*args, "--jobs", "2", "--out", "out"], cwd=tmp_path, stderr=subprocess.PIPE, text=True)
    finally:
        signal.signal(signal.SIGINT, ignored)
    deadline = time.monotonic() + 120
    while len(list((tmp_path / "out" / "runs").glob("*.json"))) < 2 and time.monotonic() < deadline:
        time.sleep(0.1)
    os.kill(proc.pid, signal.SIGINT)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130, stderr
    # A clean message, not the interrupt's traceback (a worker's pipe may
    # break as it is stopped; that is not the sweep's output).
    assert stderr.rstrip().endswith("run the same command to resume)") and "KeyboardInterrupt" not in stderr, stderr
    kept = pd.read_csv(tmp_path / "out" / "results.csv")
    assert 2 <= len(kept) < 6 and list(kept["duration"][:2]) == [0.2, 0.4]


def test_a_run_that_raises_is_a_row_with_its_error_and_the_others_finish(tmp_path):
    # A pad mass of 0 passes the scenario's checks but not MuJoCo's compiler.
    grid = {"scene.pad_mass": [0.002, 0.0, 0.004]}
    table = sweep("circle", grid=grid, overrides=SHORT, out=tmp_path, jobs=2, progress=False)
    assert list(table["error"] != "") == [False, True, False]
    assert "mass" in table.loc[1, "error"].lower() and table.loc[[0, 2], "ticks"].tolist() == [50, 50]
    done = cli("sweep", "circle", "--grid", "scene.pad_mass=0.002,0", "--set", "duration=0.4", "--jobs", "1",
               "--out", "out", cwd=tmp_path)  # fmt: skip
    assert done.returncode == 1 and "run 1 raised" in done.stdout, done.stdout + done.stderr


def test_record_keeps_the_logs_asked_for(tmp_path):
    grid = {"config.safety.min_singular_value": [0.001, 5.0]}  # the second stops the arm at its first tick
    table = sweep("circle", grid=grid, overrides=SHORT, out=tmp_path / "f", record="faulted", jobs=1, progress=False)
    assert list(table["faulted"]) == [False, True] and "singular" in table.loc[1, "fault"]
    assert [p.stem for p in (tmp_path / "f" / "runs").glob("*.mcap")] == [table.loc[1, "id"]]
    table = sweep("circle", grid=grid, overrides=SHORT, out=tmp_path / "a", record="all", jobs=1, progress=False)
    assert sorted(p.stem for p in (tmp_path / "a" / "runs").glob("*.mcap")) == sorted(table["id"])
    from asmc.sim.logs import read

    traces, _, meta = read(tmp_path / "a" / "runs" / f"{table.loc[0, 'id']}.mcap")
    assert len(traces.t) == 50 and meta["scenario"] == "circle"


def test_ray_missing_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "ray", None)  # import ray fails
    with pytest.raises(ScenarioError, match=r"pip install 'asmc\[ray\]'"):
        sweep("circle", grid=GRID, overrides=SHORT, out=tmp_path, ray=True, progress=False)


# ------------------------------------------------------------ command line


def test_the_command_line_sweeps_a_grid_and_a_sweep_file(tmp_path):
    done = cli(
        "sweep", "circle", "--grid", "scene.friction=0.2,0.4", "--seeds", "2", "--set", "duration=0.4",
        "--jobs", "2", "--out", "out", "--plot", "tracking_rms", cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert "4 runs (0 faulted, 0 raised), varied: scene.friction" in done.stdout
    table = pd.read_csv(tmp_path / "out" / "results.csv")
    assert list(table["seed"]) == [0, 1, 0, 1] and (table["ticks"] == 20).all()
    assert np.isfinite(table["tracking_rms"]).all()
    f = tmp_path / "s.toml"
    f.write_text('scenario = "circle"\ndescription = "d"\n[set]\nduration = 0.4\n[grid]\n"scene.friction" = [0.3]\n')
    done = cli("sweep", str(f), "--jobs", "1", "--quiet", cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert len(pd.read_csv(tmp_path / "sweeps" / "s" / "results.csv")) == 1


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("--grid", "scene.frction=0.2"), "scene.frction: unknown key"),
        (("--grid", "config.tracking.kv=2,-1"), "config.tracking.kv"),
        (("--random", "scene.friction=0.1:0.5"), "need --samples"),
        (("--plot", "max_fy"), "unknown metric `max_fy`"),
        (("--grid", "duration"), "expected KEY=VALUES"),
        (("--jobs", "0", "--grid", "duration=0.2"), "--jobs: expected at least 1"),
    ],
)
def test_the_command_line_refuses_a_bad_sweep_with_status_2(tmp_path, args, message):
    done = cli("sweep", "circle", *args, "--out", "out", cwd=tmp_path)
    assert done.returncode == 2 and message in done.stderr, done.stderr
    assert "Traceback" not in done.stderr and not list(tmp_path.glob("out/runs/*.json"))
