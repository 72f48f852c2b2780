"""The wrist force/torque sensor as the controller sees it: the scene's
MuJoCo reading (what the flange exerts on the tool, in sensor axes, tool
weight included) turned into the library's convention — the wrench of the
environment on the tool, in tool axes, about the tool tip — with the known
tool mass compensated, optional seeded noise and bias, and the sensor's
first-order low-pass at the physics rate (:class:`SensorConfig`: a
scenario's ``[sensor]`` table).

Speed: the conversion is one constant linear map of the sensor data and the
filter one weighted sum per tick.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

import asmc
from asmc.sim.scene import Scene


@dataclass(frozen=True)
class SensorConfig:
    """A scenario's ``[sensor]``: the electronics' low-pass cut-off, Hz (the
    ATI Nano25's 73 Hz), noise (N and N·m, standard deviation per physics
    step) and a constant bias (6 values, N and N·m)."""

    cutoff_hz: float = 73.0
    noise: float = 0.0
    bias: tuple[float, ...] = field(default=(0.0,) * 6)


class ForceTorqueSensor:
    """The wrist sensor as the controller sees it.

    Per physics step it takes MuJoCo's sensor reading (flange on tool, in
    sensor axes), subtracts the tool's weight, converts to the wrench of the
    environment on the tool about the tool tip in tool axes, adds optional
    seeded noise and bias, and runs a first-order low-pass (default 73 Hz,
    the Nano25 electronics). With the sensor frame fixed in the tool all of
    this except the filter is one constant linear map of the sensor data
    (force, torque, the world's z axis in sensor axes), see :meth:`convert`.

    Call :meth:`update` after each :meth:`Scene.step`, or :meth:`update_block`
    with the sensor data of a :meth:`Scene.advance`.
    """

    @classmethod
    def from_config(cls, scene: Scene, config: SensorConfig, seed: int = 0) -> ForceTorqueSensor:
        """The sensor of a scenario's `config`, its noise drawn from `seed`."""
        return cls(scene, cutoff_hz=config.cutoff_hz, noise=config.noise, bias=config.bias, seed=seed)

    def __init__(self, scene: Scene, cutoff_hz: float = 73.0, noise: float = 0.0, bias=None, seed: int = 0):
        self.scene = scene
        self.alpha = 1.0 - np.exp(-2 * np.pi * cutoff_hz * scene.config.timestep)
        self.noise = noise
        self.bias = np.zeros(6) if bias is None else np.asarray(bias, dtype=float)
        if self.bias.shape != (6,):
            raise ValueError(f"bias: expected 6 values, got shape {self.bias.shape}")
        self.rng = np.random.default_rng(seed)
        self.filtered: np.ndarray | None = None
        self._map = _sensor_map(scene)
        self._weights: dict[int, tuple[float, np.ndarray]] = {}
        self._step_cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def convert(self, sensordata: np.ndarray) -> np.ndarray:
        """Raw wrenches (rows × 6, library convention, weight compensated,
        no noise or filter) from rows of MuJoCo sensor data."""
        return sensordata[..., :9] @ self._map.T

    def raw(self) -> np.ndarray:
        """The environment's wrench on the tool now, tool axes, about the tip."""
        return self.convert(self.scene.data.sensordata)

    def update(self) -> np.ndarray:
        """One physics step of the sensor; returns the filtered wrench."""
        return self.update_block(self.scene.data.sensordata[None])

    def update_block(
        self, sensordata: np.ndarray, raw_out: np.ndarray | None = None, filtered_out: np.ndarray | None = None
    ) -> np.ndarray:
        """Several physics steps (rows of sensor data, oldest first); returns
        the filtered wrench after the last. `raw_out` (rows × 6), if given,
        receives each step's unfiltered reading (with noise and bias), and
        `filtered_out` (rows × 6) each step's filtered one."""
        if self.filtered is not None and self.noise == 0 and raw_out is None and filtered_out is None:
            # The common block: the filter's weighted sum taken over the raw
            # sensor data before the (linear) map, one small product (the
            # weights sum to 1 − decay).
            decay, weights = self._block_weights(len(sensordata))
            mapped = (weights @ sensordata[:, :9]) @ self._map.T
            self.filtered = decay * self.filtered + mapped + (1 - decay) * self.bias
            return self.filtered
        w = self.convert(sensordata) + self.bias
        if self.noise > 0:
            w += self.rng.normal(0.0, self.noise, w.shape)
        if raw_out is not None:
            raw_out[...] = w
        first = self.filtered is None
        if first:  # the filter starts at the first reading
            self.filtered = w[0].copy()
            w = w[1:]
            if filtered_out is not None:
                filtered_out[0] = self.filtered
            if len(w) == 0:
                return self.filtered
        assert self.filtered is not None
        if filtered_out is not None:  # every step: y_j = (1 − α)^j y_0 + Σ_{k ≤ j} α (1 − α)^{j−k} x_k
            decays, matrix = self._step_weights(len(w))
            filtered_out[int(first) :] = decays[:, None] * self.filtered + matrix @ w
            self.filtered = filtered_out[-1].copy()
            return self.filtered
        # y_k = y_{k-1} + α (x_k − y_{k-1}) over the block: y_n = (1 − α)ⁿ y_0 + Σ α (1 − α)^{n−k} x_k.
        decay, weights = self._block_weights(len(w))
        self.filtered = decay * self.filtered + weights @ w
        return self.filtered

    def _step_weights(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """(1 − α)^j for j = 1 … n and the lower-triangular α (1 − α)^{j−k}."""
        if n not in self._step_cache:
            j = np.arange(1, n + 1)
            power = np.subtract.outer(j, j).astype(float)
            matrix = np.where(power >= 0, self.alpha * (1.0 - self.alpha) ** np.maximum(power, 0), 0.0)
            self._step_cache[n] = ((1.0 - self.alpha) ** j, matrix)
        return self._step_cache[n]

    def _block_weights(self, n: int) -> tuple[float, np.ndarray]:
        if n not in self._weights:
            a = self.alpha
            self._weights[n] = ((1 - a) ** n, a * (1 - a) ** np.arange(n - 1, -1, -1))
        return self._weights[n]


def _sensor_map(scene: Scene) -> np.ndarray:
    """The 6 × 9 map from sensor data (f, t: flange on tool in sensor axes;
    u: the world's z axis in sensor axes) to the environment's wrench on the
    tool, tool axes, about the tip. At rest flange + weight + environment = 0:

        f_env = −f − m g u⁻,         with the weight m g u⁻ = −m |g| u,
        τ_env(site) = −t − c × (m g u⁻),
        τ_env(tip) = τ_env(site) − p × f_env,

    with c the tool's centre of mass and p the tip, both in sensor axes
    (constant: the sensor site, the tool body and the tip are one body).
    """
    m, d, ids = scene.model, mujoco.MjData(scene.model), scene.ids
    mujoco.mj_kinematics(m, d)
    mujoco.mj_comPos(m, d)
    rot = d.site_xmat[ids["ft"]].reshape(3, 3)
    site = d.site_xpos[ids["ft"]]
    # Everything below the sensor (tool, pad): its mass and, at rest, its
    # centre of mass.
    c = rot.T @ (d.subtree_com[ids["tool"]] - site)
    p = rot.T @ (d.site_xpos[ids["tool_tip"]] - site)
    g = float(np.linalg.norm(m.opt.gravity))
    weight = -m.body_subtreemass[ids["tool"]] * g * np.eye(3)  # weight (sensor axes) = weight @ u

    def cross(v: np.ndarray) -> np.ndarray:
        return np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])

    f_map = np.hstack([-np.eye(3), np.zeros((3, 3)), -weight])
    t_site = np.hstack([np.zeros((3, 3)), -np.eye(3), -cross(c) @ weight])
    t_tip = t_site - cross(p) @ f_map
    return np.vstack([f_map, t_tip])


def load_on_sensor(sensordata: np.ndarray) -> np.ndarray:
    """What a real wrist sensor reads from rows of the scene's sensor data:
    the load on its tool side (MuJoCo's flange-on-tool wrench, negated), in
    sensor axes about its origin, the tool's weight in it (rows × 6, N and
    N·m)."""
    return -np.asarray(sensordata)[..., :6]


def pipeline_for(scene: Scene, **extra) -> asmc.WrenchPipeline:
    """The :class:`asmc.WrenchPipeline` of the scene's sensor, from MuJoCo's
    model at the current pose: the mount (sensor site → tool tip), the mass
    and centre of mass of everything below the sensor (tool and pad),
    gravity; `extra` goes to the pipeline (``bias``, ``cutoff_hz``, ``ts``).
    What a perfect calibration would give."""
    m, d = scene.model, scene.data
    site, tip = scene.ids["ft"], scene.ids["tool_tip"]
    rs, ps = d.site_xmat[site].reshape(3, 3), d.site_xpos[site]
    rt, pt = d.site_xmat[tip].reshape(3, 3), d.site_xpos[tip]
    return asmc.WrenchPipeline(
        mount_rotation=rt.T @ rs,
        mount_translation=rt.T @ (ps - pt),
        mass=float(m.body_subtreemass[scene.ids["tool"]]),
        com=rs.T @ (d.subtree_com[scene.ids["tool"]] - ps),
        gravity=m.opt.gravity.copy(),
        **extra,
    )
