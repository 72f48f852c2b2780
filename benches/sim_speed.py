"""Wall time of the 250 s dynamic scenario (§6.5) with MCAP logging against
stepping the same scene through the same motion in bare MuJoCo, measured in
one run.

The bare run replays the recorded run open loop: per 20 ms tick it sets the
joint velocity commands the controller sent and the mocap poses (plate,
obstacles) at the tick's start, then calls `mj_step(model, data, nstep=10)` —
no controller, sensor, events per physics step or log. So both runs do the
same physics (contacts included) and the difference is everything asmc adds.
Each run also splits its ticks into the time inside MuJoCo (its rollout
call: the physics and the sensor rows of the 10 steps) and the rest (the
Python loop, the sensor model, the driver's tick, the log's calls): on a
host whose speed moves by a third from run to run, the rest per tick is the
steadier figure.

    python3 benches/sim_speed.py [SCENARIO]
"""

from __future__ import annotations

import sys
import tempfile
import time

import mujoco
import numpy as np

from asmc.sim import scene as scene_module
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


class PhysicsClock:
    """Seconds spent inside MuJoCo's rollout calls of the scenes built while
    it is installed (it wraps the call :func:`asmc.sim.scene.rollout_call`
    gives each scene)."""

    def __init__(self):
        self.seconds = 0.0
        self._rollout_call = scene_module.rollout_call

    def __enter__(self):
        clock, make = self, self._rollout_call

        def timed_call(*args):
            call = make(*args)

            def timed(*args):
                start = time.perf_counter()
                try:
                    return call(*args)
                finally:
                    clock.seconds += time.perf_counter() - start

            return timed

        scene_module.rollout_call = timed_call
        return self

    def __exit__(self, *exc):
        scene_module.rollout_call = self._rollout_call


def main() -> None:
    name = sys.argv[1] if len(sys.argv) > 1 else "dynamic"
    s = Scenario.load(name)
    runs, rest = [], []
    ticks = round(s.duration / 0.02)
    for _ in range(5):
        with tempfile.TemporaryDirectory() as tmp, PhysicsClock() as physics:
            r = run(s, record=f"{tmp}/{name}.mcap")
        assert r.traces.command is not None
        rest.append((r.wall_time - physics.seconds) / ticks)
        plain = run(s)  # the same run without its log
        runs.append((bare(s, r.traces.command), r.wall_time, plain.wall_time))
    b, w, p = min(runs, key=lambda x: x[1] / x[0])
    print(f"{name}: {s.duration:g} s simulated ({ticks} ticks of 10 physics steps); best of 5 by ratio")
    print(f"  bare MuJoCo, same motion (mj_step nstep=10): {b:.2f} s wall ({s.duration / b:.0f}x real time)")
    print(f"  asmc.sim.run, MCAP logging:                {w:.2f} s wall ({s.duration / w:.0f}x real time)")
    print(f"  asmc.sim.run, no log:                      {p:.2f} s wall ({s.duration / p:.0f}x real time)")
    print(f"  ratio {w / b:.2f}   (all runs: {', '.join(f'{x[1] / x[0]:.2f}' for x in runs)})")
    best_bare, best_run = min(x[0] for x in runs), min(x[1] for x in runs)
    print(f"  ratio of the bests (each side's fastest of 5): {best_run / best_bare:.2f}")
    print(f"  ratio without logging {p / b:.2f}")
    print(f"  per tick: bare {1e6 * b / ticks:.0f} µs, run {1e6 * w / ticks:.0f} µs")
    print(
        f"  per tick outside MuJoCo (recorded runs): median {1e6 * np.median(rest):.0f} µs"
        f" (runs: {', '.join(f'{1e6 * x:.0f}' for x in rest)})"
    )


if __name__ == "__main__":
    main()
