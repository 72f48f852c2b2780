"""Wall time that MCAP recording adds to a simulation run: a 30 s ASMC run
in contact on the MuJoCo scene (50 Hz ticks, 10 physics steps each), best of
three, without recording, recording every tick, and every tick with `/tf`.

    python3 benches/recording_overhead.py
"""

from __future__ import annotations

import tempfile
import time

import numpy as np

import asmc
from asmc.sim import ForceTorqueSensor, Scene, SceneConfig


def run(record: bool, tf: bool, seconds: float = 30.0) -> tuple[float, float]:
    """Wall time of the run and the part of it spent in `Recorder.record`."""
    scene = Scene.build(SceneConfig(preload=0.0017))
    sensor = ForceTorqueSensor(scene)
    chain = asmc.Chain.from_urdf(scene.config.urdf, "right_arm_base_link", "tool_tip")
    cfg = asmc.AsmcConfig.sawyer()
    cfg["approach.enabled"] = False
    ctl = asmc.Asmc(chain, cfg)
    w = np.zeros(6)
    p_ref = chain.kinematics(scene.q).pose_vector
    with tempfile.TemporaryDirectory() as tmp:
        rec = asmc.Recorder(f"{tmp}/run.mcap", chain=chain if tf else None) if record else None
        start = time.perf_counter()
        recording = 0.0
        for tick in range(int(seconds / 0.02)):
            q, qd = scene.q, scene.qd
            qdd, diag = ctl.step(q, qd, w, p_ref)
            command = qd + 0.02 * qdd
            for _ in range(10):
                scene.step(command)
                w = sensor.update()
            if rec:
                t0 = time.perf_counter()
                rec.record(0.02 * tick, q, qd, qdd, command, w, p_ref, diag)
                recording += time.perf_counter() - t0
        if rec:
            t0 = time.perf_counter()
            rec.close()
            recording += time.perf_counter() - t0
        return time.perf_counter() - start, recording


def main() -> None:
    # Wall-time differences between runs are as noisy as the effect on a
    # shared 2-core machine, so the time spent inside the recorder is also
    # measured directly, in the same run.
    base = min(run(False, False)[0] for _ in range(3))
    print(f"30 s simulated: {base:.3f} s wall without recording (best of 3)")
    for label, tf in (("recording every tick", False), ("recording every tick with /tf", True)):
        runs = [run(True, tf) for _ in range(3)]
        wall = min(r[0] for r in runs)
        share = min(r[1] / (r[0] - r[1]) for r in runs)
        print(
            f"  {label:<30} {wall:.3f} s wall (+{100 * (wall / base - 1):.1f} %), in the recorder +{100 * share:.1f} %"
        )


if __name__ == "__main__":
    main()
