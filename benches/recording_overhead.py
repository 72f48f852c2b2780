"""Wall time that MCAP recording adds to a simulation run: the 30 s
`circle` scenario without recording and recording every tick (all topics,
`/tf` and `/scene` included), best of three. The recorder encodes and
compresses on its own thread (asmc_mcap::BackgroundRecorder), so what is
left on the simulation thread is copying each tick into its queue.

    python3 benches/recording_overhead.py
"""

from __future__ import annotations

import tempfile

from asmc.sim import Scenario, run


def main() -> None:
    s = Scenario.load("circle")
    bare = min(run(s).wall_time for _ in range(3))
    with tempfile.TemporaryDirectory() as tmp:
        recorded = min(run(s, record=f"{tmp}/circle.mcap").wall_time for _ in range(3))
        raw = min(run(s, record=f"{tmp}/raw.mcap", record_raw=True).wall_time for _ in range(3))
    print(f"{s.duration:g} s simulated, best of 3:")
    print(f"  without recording:                  {bare:.3f} s wall")
    print(f"  recording every tick:               {recorded:.3f} s wall ({100 * (recorded / bare - 1):+.1f} %)")
    print(f"  ... and every physics step's sensor: {raw:.3f} s wall ({100 * (raw / bare - 1):+.1f} %)")


if __name__ == "__main__":
    main()
