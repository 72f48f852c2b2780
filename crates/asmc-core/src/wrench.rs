//! From a force/torque sensor's raw reading to the wrench the controllers
//! read: the environment's wrench on the tool, in tool axes, about the tool
//! frame's origin (the crate's convention, see the [crate docs](crate)).
//!
//! A wrist sensor reports the **load on its tool side**: the tool's weight
//! plus what the environment does to the tool, in the sensor's own axes,
//! about the sensor's origin, plus an offset that drifts (the bias). The
//! [`WrenchPipeline`] turns that into the controller's wrench, in this
//! order, each tick:
//!
//! 1. **Bias**: `w = raw − bias` (sensor axes; the bias is what the sensor
//!    reads with nothing on it, see [`WrenchPipeline::set_bias`]).
//! 2. **Tool weight**: the weight `m g` of everything between the sensor and
//!    the contact, seen in sensor axes at the current orientation
//!    (`ˢR₀ g`, `g` the gravity in the base frame), acting at the centre of
//!    mass `c` (sensor frame): `f −= m ˢR₀ g`, `τ −= c × (m ˢR₀ g)`.
//! 3. **Frame**: to tool axes and about the tool frame's origin with the
//!    fixed mount `ᵗTₛ = (ᵗRₛ, ᵗpₛ)`: `f_t = ᵗRₛ f`,
//!    `τ_t = ᵗRₛ τ + ᵗpₛ × f_t`.
//! 4. **Low-pass**: a first-order filter at `cutoff_hz` (none by default),
//!    `y ← y + α (x − y)`, `α = 1 − e^(−2π f_c Ts)`.
//!
//! A wrench given in the base frame at a point instead (a Franka's
//! estimated external wrench, a UR's TCP force) is moved to the tool frame by
//! [`from_base`].
//!
//! Everything here is plain arithmetic: no allocation, `no_std`.
//!
//! ```
//! use asmc_core::wrench::{PipelineConfig, STANDARD_GRAVITY, ToolLoad, WrenchPipeline};
//! use nalgebra::{Rotation3, Vector3, Vector6};
//! // A 0.2 kg tool whose centre of mass is 30 mm below the sensor, the
//! // tool tip 50 mm below it, sensor and tool axes aligned.
//! let mut config = PipelineConfig::default();
//! config.load = ToolLoad { mass: 0.2, com: Vector3::new(0.0, 0.0, 0.03) };
//! config.mount_translation = Vector3::new(0.0, 0.0, -0.05);
//! let mut pipeline = WrenchPipeline::new(config)?;
//! // Tool pointing down (tool z = −base z): its weight pulls along tool +z.
//! let down = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
//! let raw = Vector6::new(0.0, 0.0, 0.2 * STANDARD_GRAVITY, 0.0, 0.0, 0.0); // the weight only
//! let w = pipeline.update(&raw, &down)?;
//! assert!(w.norm() < 1e-12); // no contact: nothing left
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};

use crate::error::{ConfigError, check};
use crate::safety::{Fault, check_finite};
use crate::tick::Phase;

/// Standard gravity, m/s² (ISO 80000-3).
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// What hangs below the sensor: its mass and centre of mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolLoad {
    /// Mass of everything between the sensor and the contact, kg (≥ 0).
    pub mass: f64,
    /// Its centre of mass in the sensor frame, m.
    pub com: Vector3<f64>,
}

impl Default for ToolLoad {
    /// No tool.
    fn default() -> Self {
        Self {
            mass: 0.0,
            com: Vector3::zeros(),
        }
    }
}

/// How a [`WrenchPipeline`] reads its sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipelineConfig {
    /// `ᵗRₛ`: the sensor's axes in tool axes (columns), a rotation.
    pub mount_rotation: Matrix3<f64>,
    /// `ᵗpₛ`: the sensor frame's origin in the tool frame, m.
    pub mount_translation: Vector3<f64>,
    /// The tool below the sensor.
    pub load: ToolLoad,
    /// Gravity in the base frame, m/s² (default `[0, 0, −g]`).
    pub gravity: Vector3<f64>,
    /// The sensor's offset, sensor axes, N and N·m.
    pub bias: Vector6<f64>,
    /// Low-pass cut-off, Hz (`None`: no filter).
    pub cutoff_hz: Option<f64>,
    /// Period of the readings the filter sees, s (the controller's `Ts` if
    /// the pipeline runs once a tick).
    pub ts: f64,
}

impl Default for PipelineConfig {
    /// Sensor and tool frames the same, no tool, no bias, no filter, 50 Hz.
    fn default() -> Self {
        Self {
            mount_rotation: Matrix3::identity(),
            mount_translation: Vector3::zeros(),
            load: ToolLoad::default(),
            gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY),
            bias: Vector6::zeros(),
            cutoff_hz: None,
            ts: 0.02,
        }
    }
}

impl PipelineConfig {
    /// Every field usable: a proper rotation (orthonormal to 1e-6,
    /// determinant +1), finite vectors, mass ≥ 0, cut-off > 0 and below
    /// Nyquist, a period in [`MIN_PERIOD`](crate::tick::MIN_PERIOD),
    /// [`MAX_PERIOD`](crate::tick::MAX_PERIOD).
    pub fn validate(&self) -> Result<(), ConfigError> {
        let r = &self.mount_rotation;
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        check(finite(r.as_slice()), "mount_rotation", "finite", f64::NAN)?;
        let off = (r.transpose() * r - Matrix3::identity()).amax();
        check(off < 1e-6, "mount_rotation", "orthonormal (RᵀR = I)", off)?;
        let det = r.determinant();
        check(det > 0.0, "mount_rotation", "a rotation (det +1)", det)?;
        check(
            finite(self.mount_translation.as_slice()),
            "mount_translation",
            "finite",
            f64::NAN,
        )?;
        check(
            self.load.mass.is_finite() && self.load.mass >= 0.0,
            "load.mass",
            "finite and >= 0 kg",
            self.load.mass,
        )?;
        check(
            finite(self.load.com.as_slice()),
            "load.com",
            "finite",
            f64::NAN,
        )?;
        check(
            finite(self.gravity.as_slice()),
            "gravity",
            "finite",
            f64::NAN,
        )?;
        check(finite(self.bias.as_slice()), "bias", "finite", f64::NAN)?;
        crate::tick::check_period(self.ts)?;
        if let Some(fc) = self.cutoff_hz {
            check(
                fc.is_finite() && fc > 0.0 && fc < 0.5 / self.ts,
                "cutoff_hz",
                "> 0 and below the Nyquist frequency 1 / (2 ts)",
                fc,
            )?;
        }
        Ok(())
    }
}

/// The wrench pipeline of a wrist sensor (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchPipeline {
    config: PipelineConfig,
    rotation: Rotation3<f64>,
    /// `1 − e^(−2π f_c Ts)`, 1 without a filter.
    alpha: f64,
    filtered: Option<Vector6<f64>>,
}

impl WrenchPipeline {
    /// A pipeline for `config` (checked, [`PipelineConfig::validate`]).
    pub fn new(config: PipelineConfig) -> Result<Self, ConfigError> {
        config.validate()?;
        let alpha = match config.cutoff_hz {
            Some(fc) => 1.0 - libm::exp(-2.0 * core::f64::consts::PI * fc * config.ts),
            None => 1.0,
        };
        Ok(Self {
            rotation: Rotation3::from_matrix_unchecked(config.mount_rotation),
            config,
            alpha,
            filtered: None,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &PipelineConfig {
        &self.config
    }

    /// Replace the bias (sensor axes); the filter keeps its state.
    pub fn set_bias(&mut self, bias: &Vector6<f64>) -> Result<(), ConfigError> {
        check(
            bias.iter().all(|v| v.is_finite()),
            "bias",
            "finite",
            f64::NAN,
        )?;
        self.config.bias = *bias;
        Ok(())
    }

    /// Forget the filter's state: the next reading passes unfiltered.
    pub fn reset(&mut self) {
        self.filtered = None;
    }

    /// Re-tare: take `bias` (from a [`Tare`]) as the sensor's offset, unless
    /// the controller is in contact. A new bias shifts the wrench the
    /// controller reads by the change; in contact that is a step in the
    /// force error, and so in the command: refused with
    /// [`TareError::InContact`]. Out of contact (the approach) the controller
    /// does not act on the force beyond its switch to contact.
    pub fn retare(&mut self, bias: &Vector6<f64>, phase: Phase) -> Result<(), TareError> {
        if phase == Phase::Contact {
            return Err(TareError::InContact);
        }
        self.set_bias(bias).map_err(|_| TareError::NonFinite)
    }

    /// The tool's weight as the sensor reads it (sensor axes, about the
    /// sensor origin) with the tool at `base_from_tool` (`⁰Rₙ`):
    /// `f = m ˢR₀ g`, `τ = c × f`, `ˢR₀ = (⁰Rₙ ᵗRₛ)ᵀ`.
    pub fn weight(&self, base_from_tool: &Rotation3<f64>) -> Vector6<f64> {
        let l = &self.config.load;
        let sensor_from_base = (base_from_tool * self.rotation).inverse();
        let f = sensor_from_base * (l.mass * self.config.gravity);
        let t = l.com.cross(&f);
        Vector6::new(f[0], f[1], f[2], t[0], t[1], t[2])
    }

    /// Steps 1–3 without the filter: the environment's wrench on the tool
    /// from a `raw` reading (sensor axes, about the sensor origin) with the
    /// tool at orientation `base_from_tool` (`⁰Rₙ`, e.g.
    /// [`Kinematics::pose`](crate::Kinematics)'s rotation).
    pub fn compensate(
        &self,
        raw: &Vector6<f64>,
        base_from_tool: &Rotation3<f64>,
    ) -> Result<Vector6<f64>, Fault> {
        check_finite(raw.as_slice(), "raw")?;
        check_finite(base_from_tool.matrix().as_slice(), "base_from_tool")?;
        let w = raw - self.config.bias - self.weight(base_from_tool);
        Ok(self.to_tool(&w))
    }

    /// Step 3: a wrench in sensor axes about the sensor origin → tool axes,
    /// about the tool frame's origin.
    pub fn to_tool(&self, w: &Vector6<f64>) -> Vector6<f64> {
        let f = self.rotation * Vector3::new(w[0], w[1], w[2]);
        let t = self.rotation * Vector3::new(w[3], w[4], w[5])
            + self.config.mount_translation.cross(&f);
        Vector6::new(f[0], f[1], f[2], t[0], t[1], t[2])
    }

    /// One reading through the whole pipeline (steps 1–4): the wrench the
    /// controller reads. A non-finite reading or pose is a
    /// [`Fault::NonFinite`] and leaves the filter untouched.
    pub fn update(
        &mut self,
        raw: &Vector6<f64>,
        base_from_tool: &Rotation3<f64>,
    ) -> Result<Vector6<f64>, Fault> {
        let x = self.compensate(raw, base_from_tool)?;
        Ok(self.filter(&x))
    }

    /// Step 4 alone: the low-pass of a wrench already in tool axes (e.g.
    /// one from [`from_base`]); the first one passes unfiltered.
    pub fn filter(&mut self, x: &Vector6<f64>) -> Vector6<f64> {
        let y = match self.filtered {
            // Without a filter the wrench passes exactly (y + 1·(x − y)
            // would round).
            Some(y) if self.config.cutoff_hz.is_some() => y + self.alpha * (x - y),
            _ => *x,
        };
        self.filtered = Some(y);
        y
    }
}

/// Why a re-tare was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TareError {
    /// The controller is in contact: the new bias would step the command.
    InContact,
    /// The bias has a NaN or an infinity.
    NonFinite,
}

impl core::fmt::Display for TareError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::InContact => write!(
                f,
                "re-taring in contact is refused: the new bias would step the force error and the command; lift off (approach phase) first"
            ),
            Self::NonFinite => write!(f, "the bias has a NaN or an infinity"),
        }
    }
}

impl core::error::Error for TareError {}

/// A bias estimate out of contact: the mean, over `window` readings, of
/// the raw reading minus the tool's weight at that reading's orientation
/// (so the arm may move while taring). Feed it readings while nothing
/// touches the tool (before the approach, or lifted off); once the window
/// is full [`Tare::add`] gives the bias for [`WrenchPipeline::retare`] and
/// starts again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tare {
    window: u32,
    count: u32,
    sum: Vector6<f64>,
}

impl Tare {
    /// A tare over `window` readings (≥ 1; e.g. 0.5 s of readings).
    pub fn new(window: u32) -> Result<Self, ConfigError> {
        check(window >= 1, "window", ">= 1 reading", f64::from(window))?;
        Ok(Self {
            window,
            count: 0,
            sum: Vector6::zeros(),
        })
    }

    /// Readings taken so far in this window.
    pub fn count(&self) -> u32 {
        self.count
    }

    /// Add one reading (`raw`, sensor axes, with the tool at
    /// `base_from_tool`); the bias once `window` readings are in. A
    /// non-finite reading is a fault and is not counted.
    pub fn add(
        &mut self,
        pipeline: &WrenchPipeline,
        raw: &Vector6<f64>,
        base_from_tool: &Rotation3<f64>,
    ) -> Result<Option<Vector6<f64>>, Fault> {
        check_finite(raw.as_slice(), "raw")?;
        check_finite(base_from_tool.matrix().as_slice(), "base_from_tool")?;
        self.sum += raw - pipeline.weight(base_from_tool);
        self.count += 1;
        if self.count < self.window {
            return Ok(None);
        }
        let bias = self.sum / f64::from(self.count);
        (self.count, self.sum) = (0, Vector6::zeros());
        Ok(Some(bias))
    }
}

/// A wrench given in the **base frame** about a point `at` (base frame, m)
/// — the environment's wrench on the robot, as a Franka's estimated
/// external wrench or a UR's TCP force is given — moved to the crate's
/// convention: tool axes, about the tool frame's origin, with the tool at
/// `base_from_tool` (`⁰Rₙ`) and its origin at `tool_origin` (base frame).
///
/// `f_t = ⁿR₀ f`, `τ_t = ⁿR₀ (τ + (at − tool_origin) × f)`. Whether a
/// driver's wrench is the environment's on the robot or the robot's on the
/// environment is the driver's to know; negate the latter first.
pub fn from_base(
    wrench: &Vector6<f64>,
    at: &Vector3<f64>,
    base_from_tool: &Rotation3<f64>,
    tool_origin: &Vector3<f64>,
) -> Vector6<f64> {
    let f = Vector3::new(wrench[0], wrench[1], wrench[2]);
    let t = Vector3::new(wrench[3], wrench[4], wrench[5]) + (at - tool_origin).cross(&f);
    let tool_from_base = base_from_tool.inverse();
    let (f, t) = (tool_from_base * f, tool_from_base * t);
    Vector6::new(f[0], f[1], f[2], t[0], t[1], t[2])
}
