"""The wrist force/torque sensor: the scene's MuJoCo reading (what the
flange exerts on the tool, in sensor axes, tool weight included) as a real
sensor reports it — **raw** (a scenario's sensor, :meth:`ForceTorqueSensor.from_config`):
the load on the sensor in its own axes, the tool's weight, a bias and its
drift in it, for the controller side's :class:`asmc.WrenchPipeline` and tare
(:func:`pipeline_for`) — or as an ideal sensor at the tool tip
(``frame="tool"``): the library's convention, the wrench of the environment
on the tool in tool axes about the tip, the known tool weight taken off.
Either way with optional seeded noise and the sensor's first-order low-pass
at the physics rate (:class:`SensorConfig`: a scenario's ``[sensor]``
table). The ground truth (:meth:`ForceTorqueSensor.convert`,
:meth:`ForceTorqueSensor.raw`) is always the tool-tip wrench, noise-free.

Speed: the conversion is one constant linear map of the sensor data and the
filter one weighted sum per tick.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

import asmc
from asmc.sim.scene import Scene

#: The default bias of a scenario's sensor: a plausible zero offset of an
#: ATI Nano25 (SI-125-3), N and N·m, sensor axes, about 0.5 % of each of its
#: ranges (125 N for Fx, Fy, 500 N for Fz, 3 N·m: ATI's Nano25 data sheet).
#: ATI's DAQ manual (9620-05, §3.3.2, "Offset Correction") describes the
#: bias vector as what zeroes the tool's weight and room-temperature
#: variation, without a figure for the offset itself: these are a chosen
#: example, not a measured offset. The controller side tares it away.
NANO25_BIAS = (0.62, -0.48, 1.9, 0.012, -0.009, 0.004)


@dataclass(frozen=True)
class SensorConfig:
    """A scenario's ``[sensor]``: the electronics' low-pass cut-off, Hz (the
    ATI Nano25's 73 Hz), noise (N and N·m, standard deviation per physics
    step), the raw reading's constant bias (6 values, N and N·m, sensor
    axes; default :data:`NANO25_BIAS`), its drift (6 values, N/s and
    N·m/s, from the sensor's start, the tare included) and whether the
    controller side compensates it."""

    cutoff_hz: float = 73.0
    noise: float = 0.0
    bias: tuple[float, ...] = NANO25_BIAS
    drift: tuple[float, ...] = field(default=(0.0,) * 6)
    #: Whether the controller side compensates the raw reading (the wrench
    #: pipeline of the sensor's mount and tool, and a tare before the run);
    #: false: the raw reading goes to the controller as if it were the tool
    #: wrench — a driver without the pipeline.
    compensate: bool = True


class ForceTorqueSensor:
    """The wrist sensor.

    Per physics step it takes MuJoCo's sensor reading (flange on tool, in
    sensor axes) and reports, with ``frame="sensor"`` (a scenario's sensor),
    the raw load on the sensor in its own axes (the tool's weight in it); with
    ``frame="tool"`` (the default: an ideal sensor at the tip) the
    environment's wrench on the tool about the tip in tool axes, the tool's
    weight subtracted. It adds `bias` (in the frame it reports in), its
    `drift` per second and optional seeded `noise`, and runs a first-order
    low-pass (default 73 Hz, the Nano25 electronics). With the sensor frame
    fixed in the tool all of this except the filter and the drift is one
    constant linear map of the sensor data (force, torque, the world's z
    axis in sensor axes).

    Call :meth:`update` after each :meth:`Scene.step`, or :meth:`update_block`
    with the sensor data of a :meth:`Scene.advance`.
    """

    @classmethod
    def from_config(cls, scene: Scene, config: SensorConfig, seed: int = 0) -> ForceTorqueSensor:
        """The raw sensor of a scenario's `config`, its noise drawn from `seed`."""
        return cls(
            scene,
            cutoff_hz=config.cutoff_hz,
            noise=config.noise,
            bias=config.bias,
            seed=seed,
            drift=config.drift,
            frame="sensor",
        )

    def __init__(
        self,
        scene: Scene,
        cutoff_hz: float = 73.0,
        noise: float = 0.0,
        bias=None,
        seed: int = 0,
        drift=None,
        frame: str = "tool",
    ):
        if frame not in ("tool", "sensor"):
            raise ValueError(f"frame: expected 'tool' or 'sensor', got {frame!r}")
        self.scene = scene
        self.frame = frame
        self.dt = scene.config.timestep
        self.alpha = 1.0 - np.exp(-2 * np.pi * cutoff_hz * self.dt)
        self.noise = noise
        self._weights: dict[int, tuple[float, np.ndarray]] = {}
        self.bias = np.zeros(6) if bias is None else bias
        self.drift = np.zeros(6) if drift is None else drift
        #: Time since the sensor started, s (its drift's clock).
        self.time = 0.0
        self.rng = np.random.default_rng(seed)
        self.filtered: np.ndarray | None = None
        self._truth = _sensor_map(scene)
        self._map = self._truth if frame == "tool" else np.hstack([-np.eye(6), np.zeros((6, 3))])
        self._truth_t, self._map_t = self._truth.T, self._map.T  # the views each product takes
        self._step_cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    @property
    def bias(self) -> np.ndarray:
        """The reading's bias (6 values, read-only: set it whole)."""
        return self._bias

    @bias.setter
    def bias(self, value) -> None:
        self._bias = _read_only_six(value, "bias")  # so that the kept blocks stay true to it
        # For a block of n steps: its decay, weights and (1 − decay) · bias.
        self._blocks: dict[int, tuple[float, np.ndarray, np.ndarray]] = {}

    @property
    def drift(self) -> np.ndarray:
        """The bias's drift, per second (6 values, read-only: set it whole)."""
        return self._drift

    @drift.setter
    def drift(self, value) -> None:
        v = _read_only_six(value, "drift")  # so that `_drifting` stays true to it
        self._drift, self._drifting = v, bool(v.any())

    def convert(self, sensordata: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """The ground truth: the environment's wrench on the tool (rows × 6,
        library convention, tool axes about the tip, no bias, noise or
        filter) from rows of MuJoCo sensor data, whatever `frame`; written
        to `out` if given."""
        rows = sensordata[..., :9]
        if rows.ndim <= 2 and (out is None or out.flags.c_contiguous):
            # ndarray.dot: the same BLAS call as matmul for one row or a
            # matrix (the same float), at a third of matmul's overhead.
            return rows.dot(self._truth_t, out=out)
        return np.matmul(rows, self._truth_t, out=out)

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
        n = len(sensordata)
        # The bias at each step (with the drift: its clock at the step's end).
        t_end = self.time + self.dt * np.arange(1, n + 1) if self._drifting else None
        self.time += self.dt * n
        if self.filtered is not None and self.noise == 0 and raw_out is None and filtered_out is None:
            # The common block: the filter's weighted sum taken over the raw
            # sensor data before the (linear) map, one small product (the
            # weights sum to 1 − decay). Without drift its term is +0 and
            # left out (the sum is the same float).
            if (block := self._blocks.get(n)) is None:
                decay, weights = self._block_weights(n)
                block = self._blocks[n] = (decay, weights, (1 - decay) * self._bias)
            decay, weights, bias_term = block
            rows = sensordata if sensordata.shape[1] == 9 else sensordata[:, :9]
            mapped = weights.dot(rows).dot(self._map_t)  # matmul's BLAS calls, less overhead
            filtered = decay * self.filtered + mapped + bias_term
            self.filtered = filtered if t_end is None else filtered + (weights @ t_end) * self.drift
            return self.filtered
        w = sensordata[..., :9] @ self._map_t + self.bias
        if t_end is not None:
            w += t_end[:, None] * self.drift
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


def _read_only_six(value, name: str) -> np.ndarray:
    """`value` as a read-only copy of 6 floats; ValueError naming `name`."""
    v = np.array(value, dtype=float)
    if v.shape != (6,):
        raise ValueError(f"{name}: expected 6 values, got shape {v.shape}")
    v.flags.writeable = False
    return v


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
