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


def run(record: bool, tf: bool, seconds: float = 30.0) -> float:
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
        for tick in range(int(seconds / 0.02)):
            q, qd = scene.q, scene.qd
            qdd, diag = ctl.step(q, qd, w, p_ref)
            command = qd + 0.02 * qdd
            for _ in range(10):
                scene.step(command)
                w = sensor.update()
            if rec:
                rec.record(0.02 * tick, q, qd, qdd, command, w, p_ref, diag)
        if rec:
            rec.close()
        return time.perf_counter() - start


def main() -> None:
    base = min(run(False, False) for _ in range(3))
    ticks = min(run(True, False) for _ in range(3))
    with_tf = min(run(True, True) for _ in range(3))
    print(f"30 s simulated: {base:.3f} s wall without recording")
    print(f"  recording every tick:          {ticks:.3f} s  (+{100 * (ticks / base - 1):.1f} %)")
    print(f"  recording every tick with /tf: {with_tf:.3f} s  (+{100 * (with_tf / base - 1):.1f} %)")


if __name__ == "__main__":
    main()
