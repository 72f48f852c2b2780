"""Wall time of the 250 s dynamic scenario (§6.5) with MCAP logging against
stepping the same scene through the same motion in bare MuJoCo, measured in
one run.

The bare run replays the recorded run open loop: per 20 ms tick it sets the
joint velocity commands the controller sent and the mocap poses (plate,
obstacles) at the tick's start, then calls `mj_step(model, data, nstep=10)` —
no controller, sensor, events per physics step or log. So both runs do the
same physics (contacts included) and the difference is everything asmc adds.

    python3 benches/sim_speed.py [SCENARIO]
"""

from __future__ import annotations

import sys
import tempfile
import time

import mujoco
import numpy as np

from asmc.sim.runner import SETTLE_STEPS, run
from asmc.sim.scenario import Scenario


def bare(s: Scenario, commands: np.ndarray) -> float:
    """Seconds to replay `commands` (ticks × 7) on the scenario's scene."""
    scene, timeline = s.build()
    steps = round(0.02 / scene.config.timestep)
    ticks = len(commands)
    pos, quat = timeline.poses(0.02 * np.arange(ticks))
    ids = scene.mocap_ids
    m, d = scene.model, scene.data
    d.ctrl[:] = 0.0
    mujoco.mj_step(m, d, nstep=SETTLE_STEPS)
    start = time.perf_counter()
    for tick in range(ticks):
        d.ctrl[:7] = commands[tick]
        d.mocap_pos[ids] = pos[tick]
        d.mocap_quat[ids] = quat[tick]
        mujoco.mj_step(m, d, nstep=steps)
    wall = time.perf_counter() - start
    scene.close()
    return wall


def main() -> None:
    name = sys.argv[1] if len(sys.argv) > 1 else "dynamic"
    s = Scenario.load(name)
    runs = []
    for _ in range(5):
        with tempfile.TemporaryDirectory() as tmp:
            r = run(s, record=f"{tmp}/{name}.mcap")
        assert r.traces.command is not None
        plain = run(s)  # the same run without its log
        runs.append((bare(s, r.traces.command), r.wall_time, plain.wall_time))
    b, w, p = min(runs, key=lambda x: x[1] / x[0])
    ticks = round(s.duration / 0.02)
    print(f"{name}: {s.duration:g} s simulated ({ticks} ticks of 10 physics steps); best of 5 by ratio")
    print(f"  bare MuJoCo, same motion (mj_step nstep=10): {b:.2f} s wall ({s.duration / b:.0f}x real time)")
    print(f"  asmc.sim.run, MCAP logging:                {w:.2f} s wall ({s.duration / w:.0f}x real time)")
    print(f"  asmc.sim.run, no log:                      {p:.2f} s wall ({s.duration / p:.0f}x real time)")
    print(f"  ratio {w / b:.2f}   (all runs: {', '.join(f'{x[1] / x[0]:.2f}' for x in runs)})")
    print(f"  ratio without logging {p / b:.2f}")
    print(f"  per tick: bare {1e6 * b / ticks:.0f} µs, run {1e6 * w / ticks:.0f} µs")


if __name__ == "__main__":
    main()
