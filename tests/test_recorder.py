"""MCAP recording, read back with the independent Python `mcap` reader:
message counts, monotonic log times, schema names, values that round-trip
exactly, metadata, and a file that survives a killed recording process."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
from mcap.reader import make_reader
from mcap.stream_reader import StreamReader

import asmc

import mujoco_reference as ref

TOPICS = {
    "/joint_states": "asmc.JointState",
    "/wrench": "asmc.Wrench",
    "/pose": "foxglove.PoseInFrame",
    "/reference": "foxglove.PoseInFrame",
    "/asmc/sigma": "asmc.Constraints",
    "/asmc/phi": "asmc.Constraints",
    "/asmc/gains": "asmc.Gains",
    "/asmc/status": "asmc.Status",
}


def run(path, ticks, flush=None):
    chain = asmc.Chain.from_urdf(str(ref.URDF), "right_arm_base_link", "tool_tip")
    cfg = asmc.AsmcConfig.sawyer()
    cfg["approach.enabled"] = False
    ctl = asmc.Asmc(chain, cfg)
    q = np.array(cfg["posture.q0"])
    qd = np.zeros(7)
    p = chain.kinematics(q).pose_vector
    rng = np.random.default_rng(3)
    sent = []
    with asmc.Recorder(str(path), {"scenario": "test", "seed": "3"}, chain=chain) as rec:
        if flush:
            rec.set_flush_interval(flush)
        rec.log(0.0, "info", "start")
        for i in range(ticks):
            w = np.array([rng.uniform(-5, 5), rng.uniform(-5, 5), rng.uniform(-20, -10), 0.01, -0.02, 0.0])
            qdd, d = ctl.step(q, qd, w, p)
            cmd = qd + 0.02 * qdd
            rec.record(0.02 * i, d, cmd)
            sent.append((qdd.copy(), w.copy(), d.weights.copy()))
            qd = cmd
            q = q + 0.02 * qd
    return sent


def test_a_recorded_run_reads_back_exactly(tmp_path):
    path = tmp_path / "run.mcap"
    sent = run(path, 120)
    with path.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        schemas = {c.topic: summary.schemas[c.schema_id].name for c in summary.channels.values()}
        for topic, name in TOPICS.items():
            assert schemas[topic] == name
        assert schemas["/log"] == "foxglove.Log"
        meta = list(reader.iter_metadata())
        assert meta[0].name == "run" and meta[0].metadata == {"scenario": "test", "seed": "3"}
        counts = {t: 0 for t in schemas}
        last = {t: -1 for t in schemas}
        joint, wrench, gains = [], [], []
        for schema, channel, message in reader.iter_messages():
            assert schema.encoding == "jsonschema" and channel.message_encoding == "json"
            counts[channel.topic] += 1
            assert message.log_time >= last[channel.topic], "log times must not go back"
            last[channel.topic] = message.log_time
            data = json.loads(message.data)
            if channel.topic == "/joint_states":
                joint.append(data)
            elif channel.topic == "/wrench":
                wrench.append(data)
            elif channel.topic == "/asmc/gains":
                gains.append(data)
            elif channel.topic == "/asmc/status":
                assert data["phase"] == "contact" and len(data["residuals"]["level3"]) == 7
                assert data["residual_norms"][0] == pytest.approx(np.linalg.norm(data["residuals"]["level1"]))
    assert all(counts[t] == 120 for t in TOPICS), counts
    assert counts["/log"] == 1
    assert counts["/tf"] == 120 and schemas["/tf"] == "foxglove.FrameTransforms"
    for (qdd, w, weights), j, wr, g in zip(sent, joint, wrench, gains, strict=True):
        assert j["acceleration_command"] == qdd.tolist()  # exact round trip
        assert [wr[k] for k in ("fx", "fy", "fz", "tx", "ty", "tz")] == w.tolist()
        assert [g["weights"][k] for k in ("z", "alpha", "beta", "x", "y")] == weights.tolist()
    assert last["/joint_states"] == round(0.02 * 119 * 1e9)


def test_bad_arguments_and_closed_recorders(tmp_path):
    rec = asmc.Recorder(str(tmp_path / "x.mcap"))
    with pytest.raises(ValueError, match="level"):
        rec.log(0.0, "loud", "x")
    rec.close()
    rec.close()
    with pytest.raises(asmc.AsmcError, match="closed"):
        rec.log(0.0, "info", "x")
    with pytest.raises(OSError):
        asmc.Recorder(str(tmp_path / "no" / "such" / "dir.mcap"))


WRITER = """
import sys, time, numpy as np, asmc
chain = asmc.Chain.from_urdf(sys.argv[2], "right_arm_base_link", "tool_tip")
cfg = asmc.AsmcConfig.sawyer(); cfg["approach.enabled"] = False
ctl = asmc.Asmc(chain, cfg)
q = np.array(cfg["posture.q0"]); qd = np.zeros(7); p = chain.kinematics(q).pose_vector
rec = asmc.Recorder(sys.argv[1], {"scenario": "killed"})
flush = None if sys.argv[3] == "None" else float(sys.argv[3])
if flush is not None:
    rec.set_flush_interval(flush)
for i in range(300):
    w = np.array([0.0, 0.0, -15.0 + 0.01 * (i % 7), 0.0, 0.0, 0.0])  # a live sensor: never frozen
    qdd, d = ctl.step(q, qd, w, p)
    rec.record(0.02 * i, d, qd)
print("ready", flush=True)
time.sleep(60)
"""


def _readable_after_kill(path, flush):
    """Log time (s) readable in a recording killed 0.2 s after it wrote 6 s
    of log time (300 ticks, far below one size-based chunk) and stopped."""
    proc = subprocess.Popen(
        [sys.executable, "-c", WRITER, str(path), str(ref.URDF), repr(flush)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout.readline().strip() == "ready"
        time.sleep(0.2)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    times = []
    with path.open("rb") as f:
        try:
            for record in StreamReader(f, skip_magic=False, emit_chunks=False).records:
                if type(record).__name__ == "Message":
                    times.append(record.log_time)
        except Exception:  # the torn tail of the file
            pass
    assert times == sorted(times)
    return max(times, default=-1e9) / 1e9


def test_a_killed_recording_keeps_all_but_the_last_second(tmp_path):
    written = 299 * 0.02
    readable = _readable_after_kill(tmp_path / "killed.mcap", None)
    assert readable >= written - 1.0 - 0.02, f"only {readable:.2f} s readable of {written} s"
    # What keeps it is the time-based flush: without it (an interval longer
    # than the run) the 300 ticks sit in one unfinished chunk and are lost.
    lost = _readable_after_kill(tmp_path / "unflushed.mcap", 1e6)
    assert lost < written - 1.0 - 0.02, f"{lost:.2f} s readable without time-based flushing"


def test_transforms_compose_to_the_tool_pose(tmp_path):
    """The /tf chain base → joints → tool multiplies out to the kinematics'
    tool pose."""
    path = tmp_path / "tf.mcap"
    run(path, 3)
    chain = asmc.Chain.from_urdf(str(ref.URDF), "right_arm_base_link", "tool_tip")
    with path.open("rb") as f:
        reader = make_reader(f)
        tf = next(json.loads(m.data) for _, c, m in reader.iter_messages(topics=["/tf"]))
        q = next(np.array(json.loads(m.data)["position"]) for _, c, m in reader.iter_messages(topics=["/joint_states"]))
    total = np.eye(4)
    names = [t["child_frame_id"] for t in tf["transforms"]]
    assert names == [*chain.joint_names, "tool_tip"]
    assert tf["transforms"][0]["parent_frame_id"] == "right_arm_base_link"
    for t in tf["transforms"]:
        x, y, z, w = (t["rotation"][k] for k in "xyzw")
        rot = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        m = np.eye(4)
        m[:3, :3] = rot
        m[:3, 3] = [t["translation"][k] for k in "xyz"]
        total = total @ m
    k = chain.kinematics(q)
    np.testing.assert_allclose(total[:3, 3], k.position, rtol=0, atol=1e-12)
    np.testing.assert_allclose(total[:3, :3], k.rotation, rtol=0, atol=1e-12)


def test_scene_and_raw_sensor_topics(tmp_path):
    path = tmp_path / "scene.mcap"
    with asmc.Recorder(str(path)) as rec:
        plate = ("plate", np.array([0.45, 0.16, -0.03]), np.eye(3), np.array([0.4, 0.4, 0.003]), (0.8, 0.8, 0.8, 1.0))
        rec.scene(0.0, [plate])
        for i in range(10):
            rec.raw_wrench(0.002 * i, np.array([0.0, 0.0, -15.0 - i, 0.0, 0.0, 0.0]))
        block = np.zeros((5, 6))
        block[:, 2] = -25.0 - np.arange(5)
        rec.raw_wrenches(0.02, 0.002, block)  # 5 more at 0.020 … 0.028 s
        with pytest.raises(ValueError, match=r"wrenches: expected shape \(k, 6\)"):
            rec.raw_wrenches(0.03, 0.002, np.zeros((3, 5)))
        with pytest.raises(ValueError, match="dt > 0"):
            rec.raw_wrenches(0.03, 0.0, block)
        with pytest.raises(ValueError, match="size"):
            rec.scene(0.1, [("bad", np.zeros(3), np.eye(3), np.zeros(2), (1.0, 1.0, 1.0, 1.0))])
    with path.open("rb") as f:
        reader = make_reader(f)
        msgs = [(s.name, c.topic, json.loads(m.data)) for s, c, m in reader.iter_messages()]
    scene = [m for n, t, m in msgs if t == "/scene"]
    assert len(scene) == 1 and [n for n, t, _ in msgs if t == "/scene"] == ["foxglove.SceneUpdate"]
    cube = scene[0]["entities"][0]["cubes"][0]
    assert scene[0]["entities"][0]["id"] == "plate"
    assert cube["size"] == {"x": 0.4, "y": 0.4, "z": 0.003}
    assert cube["pose"]["orientation"]["w"] == 1.0
    raw = [m["fz"] for n, t, m in msgs if t == "/ft_sensor/raw"]
    assert raw == [-15.0 - i for i in range(10)] + [-25.0 - i for i in range(5)]
