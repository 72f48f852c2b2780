"""Instructions per tick from Python, by callgrind: repeatable where wall
times on a shared machine are not (docs/performance-notes.md).

    python3 benches/python_instructions.py            # all four
    python3 benches/python_instructions.py step       # or one: step, recorded, dynamic, loop

- ``step``: one ``qdd, d = ctl.step(q, qd, f, p)`` of the in-contact Sawyer
  tick (the calling thread);
- ``recorded``: the same and ``Recorder.record`` (the calling thread; the
  writer thread's own count beside it);
- ``dynamic``: a tick of the ``dynamic`` scenario, all threads, and the
  part inside MuJoCo's ``mj_step``, without and with the log; and bare
  MuJoCo replaying the run's commands (``benches/sim_speed.py``'s
  ``bare``): the ratio of the simulation's thread to it is issue 25's
  wall-time goal (≤ 1.15 with the log) counted in instructions, which
  repeat where this host's wall times move by a third. These counts are
  the whole process's, so the run's include what it does with each tick
  after its loop (the metrics, the traces);
- ``loop``: the same ratio over the loops alone, the part of each run that
  ``benches/sim_speed.py`` times: callgrind collects between each loop's
  first and second clock read (``runner.run``'s and ``sim_speed.bare``'s
  ``time.perf_counter``), with a two-line helper compiled by the system's
  ``cc`` against valgrind's ``callgrind.h``.

Each is the difference of two runs of different length over the extra
ticks, so set-up cancels. Needs valgrind; runs the installed asmc in child
processes of this Python (``PYTHONHASHSEED=0``, ``OPENBLAS_NUM_THREADS=1``).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: The child: `ticks` ticks of one kind (the `step` and `recorded` kinds
#: use python_step.setup's tick).
CHILD = """
import sys, tempfile
sys.path[:0] = [{benches!r}, {tests!r}]
kind, ticks = sys.argv[1], int(sys.argv[2])
if kind in ("step", "recorded"):
    import asmc, python_step
    chain, cfg, ctl, q, qd, f, p = python_step.setup()
    with tempfile.TemporaryDirectory() as tmp, asmc.Recorder(tmp + "/b.mcap", chain=chain) as rec:
        record = rec.record if kind == "recorded" else None
        def loop():
            for k in range(ticks):
                qdd, d = ctl.step(q, qd, f, p)
                if record is not None:
                    record(0.02 * k, d, qd)
        loop()
else:
    import time
    from asmc.sim import Scenario, run, runner
    import sim_speed

    class Toggled:  # collects between the loop's two clock reads (its start and its end)
        reads = 0

        @staticmethod
        def perf_counter():
            Toggled.reads += 1
            if Toggled.reads <= 2:
                ctypes.CDLL(sys.argv[3]).toggle()
            return time.perf_counter()

    if kind.startswith("loop"):
        import ctypes
        (runner if kind == "loop-log" else sim_speed).time = Toggled
    log = kind in ("dynamic-log", "loop-log")
    s = Scenario.load("dynamic", {{"duration": 0.02 * ticks}})
    r = run(s, record=tempfile.mktemp(suffix=".mcap") if log else None)
    if kind in ("bare", "loop-bare"):  # the run, then its commands replayed in bare MuJoCo
        sim_speed.bare(s, r.traces.command)
"""

#: Turns callgrind's collection on or off (the ``loop`` kinds), compiled
#: with the system's C compiler against valgrind's header.
TOGGLE = "#include <valgrind/callgrind.h>\nvoid toggle(void) { CALLGRIND_TOGGLE_COLLECT; }\n"


def counts(kind: str, ticks: int) -> dict[str, int]:
    """Instructions of the child's threads (callgrind, one file each), the
    calling thread's as "main", and inside mj_step as "mj_step"."""
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "child.py"
        script.write_text(CHILD.format(benches=str(ROOT / "benches"), tests=str(ROOT / "tests")))
        env = os.environ | {"PYTHONHASHSEED": "0", "OPENBLAS_NUM_THREADS": "1"}
        toggle = Path(tmp) / "libtoggle.so"
        if kind.startswith("loop"):
            (Path(tmp) / "toggle.c").write_text(TOGGLE)
            subprocess.run(["cc", "-O2", "-shared", "-fPIC", "-o", toggle, Path(tmp) / "toggle.c"], check=True)
        subprocess.run(
            [
                "valgrind",
                "--tool=callgrind",
                "--trace-children=yes",
                "--separate-threads=yes",
                *(["--collect-atstart=no"] if kind.startswith("loop") else []),
                f"--callgrind-out-file={tmp}/cg.%p",
                sys.executable,
                str(script),
                kind,
                str(ticks),
                str(toggle),
            ],
            env=env,
            check=True,
            capture_output=True,
        )
        # The child's own files (the largest process); one per thread.
        files = sorted(Path(tmp).glob("cg.*-*"))
        pids: dict[str, list[Path]] = {}
        for f in files:
            pids.setdefault(f.name.split("-")[0], []).append(f)
        threads = max(pids.values(), key=lambda fs: sum(f.stat().st_size for f in fs))
        out = {"main": 0, "all": 0, "mj_step": 0, "writer": 0}
        for f in sorted(threads):
            text = subprocess.run(
                ["callgrind_annotate", "--inclusive=yes", "--show-percs=no", "--threshold=100", str(f)],
                capture_output=True,
                text=True,
                check=True,
            ).stdout
            found = re.search(r"([\d,]+)\s+\(?.*PROGRAM TOTALS", text)  # none where nothing was collected
            total = int(found.group(1).replace(",", "")) if found else 0
            step = [int(m.group(1).replace(",", "")) for m in re.finditer(r"^\s*([\d,]+)\s+\S*:mj_step \[", text, re.M)]
            out["all"] += total
            out["mj_step"] += max(step, default=0)
            if f.name.endswith("-01"):
                out["main"] = total
            elif "background::write" in text:
                out["writer"] += total
        return out


def per_tick(kind: str, short: int, long: int) -> dict[str, float]:
    a, b = counts(kind, short), counts(kind, long)
    return {k: (b[k] - a[k]) / (long - short) for k in a}


def main() -> None:
    which = sys.argv[1:] or ["step", "recorded", "dynamic", "loop"]
    if "step" in which:
        t = per_tick("step", 1000, 4000)
        print(f"qdd, d = step(...):              {t['main']:9,.0f} instructions a tick (calling thread)")
    if "recorded" in which:
        t = per_tick("recorded", 1000, 4000)
        print(
            f"step + Recorder.record:          {t['main']:9,.0f} instructions a tick (calling thread);"
            f" the writer thread {t['writer']:,.0f}"
        )
    if "dynamic" in which:
        ticks = {kind: per_tick(kind, 1000, 2000) for kind in ("dynamic", "dynamic-log", "bare")}
        bare = {k: ticks["bare"][k] - ticks["dynamic"][k] for k in ticks["bare"]}  # the replay alone
        for kind in ("dynamic", "dynamic-log"):
            t = ticks[kind]
            label = "a tick of `dynamic` with its log:" if kind.endswith("log") else "a tick of `dynamic`:"
            print(
                f"{label:35s}{t['all']:9,.0f} instructions, all threads;"
                f" inside mj_step {t['mj_step']:,.0f}, outside {t['all'] - t['mj_step']:,.0f};"
                f" the simulation's thread outside mj_step {t['main'] - t['mj_step']:,.0f}"
            )
        print(
            f"{'bare MuJoCo, the same commands:':35s}{bare['main']:9,.0f} instructions;"
            f" inside mj_step {bare['mj_step']:,.0f}, outside {bare['main'] - bare['mj_step']:,.0f}"
        )
        for kind in ("dynamic", "dynamic-log"):
            t = ticks[kind]
            print(
                f"  {kind} / bare: the simulation's thread {t['main'] / bare['main']:.3f},"
                f" all threads {t['all'] / bare['main']:.3f}"
            )
    if "loop" in which:
        run_, bare_ = per_tick("loop-log", 1000, 2000), per_tick("loop-bare", 1000, 2000)
        print(
            f"the loops alone (what sim_speed.py times): a recorded tick {run_['main']:,.0f} instructions"
            f" (inside mj_step {run_['mj_step']:,.0f}), bare MuJoCo's {bare_['main']:,.0f}"
            f" (inside mj_step {bare_['mj_step']:,.0f}); ratio {run_['main'] / bare_['main']:.3f}"
        )


if __name__ == "__main__":
    main()
