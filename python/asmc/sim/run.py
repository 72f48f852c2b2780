"""A closed-loop run on the scene: the controller at its period, the sensor
at the physics rate, optional MCAP recording, and the run's metrics."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

import asmc
from asmc.sim.scene import ForceTorqueSensor, Scene, SceneConfig


def circle(t: float, p0: np.ndarray, radius: float = 0.08, period: float = 10.0) -> np.ndarray:
    """The paper's path: a circle of `radius` (m) in the base xy plane,
    `period` (s) per turn, starting at the pose `p0` (its centre `radius`
    behind p0 along −x); z, α, β, γ held at p0's."""
    a = 2 * np.pi * t / period
    p = p0.copy()
    p[0] += radius * (np.cos(a) - 1.0)
    p[1] += radius * np.sin(a)
    return p


@dataclass
class Result:
    """Per-tick traces (base-frame tracking error, tool-frame wrench) and
    the metrics of a run."""

    t: np.ndarray
    wrench: np.ndarray
    tracking_error: np.ndarray
    weights: np.ndarray
    faults: list[str] = field(default_factory=list)

    def metrics(self, fz_ref: float = -15.0, settle: float = 1.0) -> dict[str, float | list[float] | list[str]]:
        """Force error RMS and peak, lateral force peaks, tracking RMS (after
        `settle` s), final weights, faults."""
        keep = self.t >= settle
        if not keep.any():  # a run shorter than the settling time
            keep = np.ones_like(self.t, dtype=bool)
        fz_err = self.wrench[keep, 2] - fz_ref
        xy = np.linalg.norm(self.tracking_error[keep, :2], axis=1)
        return {
            "fz_error_rms": float(np.sqrt(np.mean(fz_err**2))),
            "fz_error_peak": float(np.abs(fz_err).max()),
            "max_abs_fx": float(np.abs(self.wrench[:, 0]).max()),
            "max_abs_fy": float(np.abs(self.wrench[:, 1]).max()),
            "tracking_rms": float(np.sqrt(np.mean(xy**2))),
            "final_weights": self.weights[-1].tolist(),
            "faults": list(self.faults),
        }


def run(
    controller: str = "asmc",
    seconds: float = 10.0,
    scene_config: SceneConfig | None = None,
    asmc_config: asmc.AsmcConfig | None = None,
    admittance_config: asmc.AdmittanceConfig | None = None,
    reference=circle,
    record: str | None = None,
) -> Result:
    """Run `controller` ("asmc" or "cac") for `seconds` on a new scene,
    pressing from rest; `reference(t, p0)` gives the pose reference. A fault
    stops the run (recorded in `faults`)."""
    scene = Scene.build(scene_config or SceneConfig(preload=0.0017))
    sensor = ForceTorqueSensor(scene)
    chain = asmc.Chain.from_urdf(scene.config.urdf, "right_arm_base_link", "tool_tip")
    ctl: asmc.Asmc | asmc.Admittance
    if controller == "asmc":
        cfg = asmc_config or asmc.AsmcConfig.sawyer()
        ts = cfg["ts"]
        ctl = asmc.Asmc(chain, cfg)
    elif controller == "cac":
        acfg = admittance_config or asmc.AdmittanceConfig.paper()
        ts = acfg["ts"]
        ctl = asmc.Admittance(chain, acfg)
    else:
        raise ValueError(f"controller: 'asmc' or 'cac', not {controller!r}")
    substeps = round(ts / scene.config.timestep)
    w = np.zeros(6)
    for _ in range(50):  # let the contact settle
        scene.step(np.zeros(7))
        w = sensor.update()
    p0 = chain.kinematics(scene.q).pose_vector
    rec = asmc.Recorder(record, {"controller": controller}, chain=chain) if record else None
    ts_, wrenches, errors, weights, faults = [], [], [], [], []
    try:
        for tick in range(round(seconds / ts)):
            t = tick * ts
            q, qd = scene.q, scene.qd
            p_ref = reference(t, p0)
            try:
                qdd, diag = ctl.step(q, qd, w, p_ref)
            except asmc.ControlFault as e:
                faults.append(f"t = {t:.2f} s: {e}")
                if rec:
                    rec.log(t, "error", str(e))
                break
            command = qd + ts * qdd
            if rec:
                rec.record(t, q, qd, qdd, command, w, p_ref, diag)
            ts_.append(t)
            wrenches.append(w.copy())
            errors.append(p_ref - diag.pose)
            weights.append(diag.weights)
            for _ in range(substeps):
                scene.step(command)
                w = sensor.update()
    finally:
        if rec:
            rec.close()
    return Result(np.array(ts_), np.array(wrenches), np.array(errors), np.array(weights), faults)
