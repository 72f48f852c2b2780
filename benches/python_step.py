"""Cost of one `Asmc.step` called from Python, argument conversion included,
on the 7-joint Sawyer and the 6-joint UR5e, beside a no-op call into the
extension and the NumPy reference tick of the tests, in one run; and the
cost of recording a tick to MCAP.

    python3 benches/python_step.py
    python3 benches/python_step.py --step   # the steps only: runs with any
                                            # installed asmc, e.g. an older one
"""

from __future__ import annotations

import sys
import timeit
from pathlib import Path

import numpy as np

import asmc

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

import mujoco  # noqa: E402

import mujoco_reference as ref  # noqa: E402


def median_us(fn, number: int, repeat: int = 7) -> float:
    return float(np.median(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6)


def setup():
    """The Sawyer chain, an in-contact ASMC and one tick's inputs."""
    chain = asmc.Chain.from_urdf(str(ref.URDF), "right_arm_base_link", "tool_tip")
    cfg = asmc.AsmcConfig.sawyer()
    cfg["approach.enabled"] = False
    # The same tick again and again: the frozen-sensor check would refuse it
    # after 10 (a refused tick costs less); with it off the check still runs.
    cfg["safety.frozen_ticks"] = 0
    q = np.array(cfg["posture.q0"])
    f = np.array([1.0, -2.0, -14.0, 0.02, -0.01, 0.0])
    return chain, cfg, asmc.Asmc(chain, cfg), q, np.zeros(7), f, chain.kinematics(q).pose_vector


def main() -> None:
    from test_reference_tick import Kin, NumpyAsmc

    chain, cfg, ctl, q, qd, f, p = setup()
    model, site = ref.load_model()
    data = mujoco.MjData(model)
    np_ctl = NumpyAsmc(cfg.to_dict())

    ctl.step(q, qd, f, p)  # raises if the tick is refused
    step = median_us(lambda: ctl.step(q, qd, f, p), 20000)
    native = native_us(ctl, q, qd, f, p)
    noop = median_us(lambda: chain.dof, 200000)
    reference = median_us(lambda: np_ctl.step(Kin(model, data, site, q, qd), q, qd, f, p), 500)
    print(f"Asmc.step from Python:            {step:8.2f} us")
    if native is not None:
        print(f"the same tick in Rust (in-process):{native:8.2f} us   (Python / Rust {step / native:.2f}x)")
    six = six_joint_step()
    if six is not None:
        print(f"Asmc.step, 6 joints (UR5e):       {six:8.2f} us")
    print(f"no-op call into the extension:    {noop:8.2f} us")
    print(f"NumPy reference tick (+ MuJoCo):  {reference:8.2f} us")


def native_us(ctl, q, qd, f, p) -> float | None:
    """The same tick in Rust, in this process (None with an extension
    without the hook, before asmc 0.4): best of 7 medians of 20000."""
    if not hasattr(ctl, "_native_tick_seconds"):
        return None
    return float(np.median([ctl._native_tick_seconds(q, qd, f, p, 20000) for _ in range(7)]) * 1e6)


def six_joint_step() -> float | None:
    """`Asmc.step` on the UR5e (None with an extension that takes 7 joints
    only, i.e. before asmc 0.3)."""
    urdf = ROOT / "urdf" / "ur5e.urdf"
    try:
        chain = asmc.Chain.from_urdf(str(urdf), "base", "tool_tip")
    except asmc.ChainError:
        return None
    home = [0.0, -1.5707963267948966, 1.5707963267948966, -1.5707963267948966, -1.5707963267948966, 0.0]
    cfg = asmc.AsmcConfig.sawyer()
    cfg["posture.q0"] = home
    cfg["approach.enabled"] = False
    cfg["safety.frozen_ticks"] = 0
    ctl = asmc.Asmc(chain, cfg)
    q, qd = np.array(home), np.zeros(6)
    f = np.array([1.0, -2.0, -14.0, 0.02, -0.01, 0.0])
    p = chain.kinematics(q).pose_vector
    ctl.step(q, qd, f, p)
    return median_us(lambda: ctl.step(q, qd, f, p), 20000)


def recorder_cost() -> None:
    """Cost of recording one tick (all topics) beside the step itself."""
    import tempfile

    _, _, ctl, q, qd, f, p = setup()
    _, d = ctl.step(q, qd, f, p)
    with tempfile.TemporaryDirectory() as tmp, asmc.Recorder(f"{tmp}/bench.mcap") as rec:
        clock = iter(range(10**9))
        record = median_us(lambda: rec.record(0.02 * next(clock), d, qd), 5000)
    print(f"Recorder.record (9 topics, zstd): {record:8.2f} us per tick")


def steps() -> None:
    """The two steps alone, best of 5 medians (for A/B runs of two builds)."""
    _, _, ctl, q, qd, f, p = setup()
    seven = min(median_us(lambda: ctl.step(q, qd, f, p), 20000) for _ in range(5))
    print(f"asmc {asmc.__file__}")
    print(f"Asmc.step, 7 joints (Sawyer):     {seven:8.2f} us")
    six = six_joint_step()
    print(f"Asmc.step, 6 joints (UR5e):       {six:8.2f} us" if six is not None else "6 joints: not supported")


if __name__ == "__main__":
    if "--step" in sys.argv:
        steps()
    else:
        main()
        recorder_cost()
