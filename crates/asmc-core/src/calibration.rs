//! Calibration of a wrist sensor's tool from static poses: the tool's mass,
//! its centre of mass and the sensor's bias, by linear least squares (as
//! mc_rtc's force-sensor calibration does), for the
//! [`WrenchPipeline`](crate::wrench::WrenchPipeline).
//!
//! Out of contact and at rest, a sensor at orientation `⁰Rₛ` reads its
//! tool's weight plus its bias (the pipeline's model, steps 1–2):
//!
//! ```text
//! f = m u + b_f                      u = ˢR₀ g (gravity in sensor axes)
//! τ = c × (m u) + b_τ = −[u]× (m c) + b_τ
//! ```
//!
//! which is linear in the ten parameters `x = [m, m c, b_f, b_τ]`: each pose
//! adds six rows `[u 0 I 0; 0 −[u]× 0 I] x = [f; τ]`. [`Calibration`]
//! keeps the normal equations (10 × 10, no allocation) and
//! [`Calibration::solve`] returns the estimate with its residuals and how
//! well the poses excite the parameters: the poses must turn gravity in at
//! least two directions relative to the sensor (orientations about the
//! vertical alone cannot tell the weight from the bias).
//!
//! ```
//! use asmc_core::calibration::Calibration;
//! use asmc_core::wrench::STANDARD_GRAVITY;
//! use nalgebra::{Rotation3, Vector3, Vector6};
//! let g = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
//! let (m, c, bias) = (0.5, Vector3::new(0.01, 0.0, 0.04), Vector6::new(0.2, -0.1, 0.3, 0.01, 0.0, -0.02));
//! let mut cal = Calibration::new(g);
//! for (roll, pitch) in [(0.0, 0.0), (1.2, 0.0), (0.0, 1.2), (-1.2, 0.4), (2.5, -0.8), (3.1, 0.0)] {
//!     let r = Rotation3::from_euler_angles(roll, pitch, 0.3); // ⁰Rₛ
//!     let u = r.inverse() * g;
//!     let (f, t) = (m * u, c.cross(&(m * u)));
//!     cal.add(&(Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z) + bias), &r)?;
//! }
//! let est = cal.solve()?;
//! assert!((est.load.mass - m).abs() < 1e-9 && (est.load.com - c).norm() < 1e-9);
//! assert!((est.bias - bias).amax() < 1e-9 && est.warning().is_none());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use core::fmt;

use nalgebra::{Matrix3, Rotation3, SMatrix, SVector, Vector3, Vector6};

use crate::safety::{Fault, check_finite};
use crate::wrench::ToolLoad;

/// The parameters, in the order of the least-squares unknowns.
pub const PARAMETERS: [&str; 10] = [
    "mass",
    "mass·com.x",
    "mass·com.y",
    "mass·com.z",
    "bias.fx",
    "bias.fy",
    "bias.fz",
    "bias.tx",
    "bias.ty",
    "bias.tz",
];

/// Below this excitation ([`ToolCalibration::excitation`]) the estimate is
/// flagged ([`ToolCalibration::warning`]): some combination of parameters
/// is barely seen by the poses. Poses spread over gravity's directions give
/// about 0.1; six poses 10° apart about 0.005.
pub const WEAK_EXCITATION: f64 = 1e-3;

/// Below this the normal equations are singular: [`CalibrationError::NotExcited`].
pub const SINGULAR_EXCITATION: f64 = 1e-10;

type Normal = SMatrix<f64, 10, 10>;

/// The normal equations of a tool calibration, filled one static pose at a
/// time (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    gravity: Vector3<f64>,
    /// `Aᵀ A` and `Aᵀ y` of the force rows and of the torque rows.
    normal: [Normal; 2],
    rhs: [SVector<f64, 10>; 2],
    /// `yᵀ y` of the force rows and of the torque rows.
    squares: [f64; 2],
    poses: u32,
}

/// A tool calibration's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolCalibration {
    /// Mass and centre of mass (sensor frame); a mass estimated ≤ 0 (no
    /// tool) is 0 with the centre of mass at the origin.
    pub load: ToolLoad,
    /// The sensor's bias, sensor axes, N and N·m.
    pub bias: Vector6<f64>,
    /// RMS of the force residuals over the poses and axes, N (from the
    /// normal equations: below about 1e-7 of the readings' size it is
    /// rounding).
    pub residual_force: f64,
    /// RMS of the torque residuals, N·m.
    pub residual_torque: f64,
    /// Smallest over largest singular value of the (column-scaled) normal
    /// equations, in (0, 1]: how well the poses excite every parameter.
    pub excitation: f64,
    /// The parameter ([`PARAMETERS`]) most involved in the least-excited
    /// direction.
    pub weakest: &'static str,
    /// Poses used.
    pub poses: u32,
}

impl ToolCalibration {
    /// A message when the poses excite some parameter poorly
    /// ([`WEAK_EXCITATION`]): the estimate of that parameter is unreliable.
    pub fn warning(&self) -> Option<Weak> {
        (self.excitation < WEAK_EXCITATION).then_some(Weak {
            excitation: self.excitation,
            parameter: self.weakest,
        })
    }
}

/// A calibration's warning: a parameter the poses barely excite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Weak {
    /// [`ToolCalibration::excitation`].
    pub excitation: f64,
    /// [`ToolCalibration::weakest`].
    pub parameter: &'static str,
}

impl fmt::Display for Weak {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the poses barely excite {} (excitation {:.1e} < {WEAK_EXCITATION:.0e}): turn the tool so that gravity points along more of the sensor's axes",
            self.parameter, self.excitation
        )
    }
}

/// Why a calibration has no estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CalibrationError {
    /// Fewer than two poses (ten unknowns, six equations a pose).
    TooFewPoses {
        /// Poses added.
        poses: u32,
    },
    /// The poses cannot separate the parameters (e.g. all orientations
    /// about the vertical: the weight looks like a bias).
    NotExcited {
        /// [`ToolCalibration::excitation`].
        excitation: f64,
        /// The parameter most involved in the unseen direction.
        parameter: &'static str,
    },
}

impl fmt::Display for CalibrationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::TooFewPoses { poses } => write!(
                f,
                "{poses} pose(s): a calibration needs at least 2, better 6 or more with gravity along different sensor axes"
            ),
            Self::NotExcited {
                excitation,
                parameter,
            } => write!(
                f,
                "the poses cannot separate {parameter} from the other parameters (excitation {excitation:.1e}): turn the tool so that gravity points along more of the sensor's axes"
            ),
        }
    }
}

impl core::error::Error for CalibrationError {}

/// `[v]×`, the cross-product matrix.
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Calibration {
    /// An empty calibration under `gravity` (base frame, m/s²; e.g.
    /// `[0, 0, −STANDARD_GRAVITY]`).
    pub fn new(gravity: Vector3<f64>) -> Self {
        Self {
            gravity,
            normal: [Normal::zeros(); 2],
            rhs: [SVector::zeros(); 2],
            squares: [0.0; 2],
            poses: 0,
        }
    }

    /// Poses added so far.
    pub fn poses(&self) -> u32 {
        self.poses
    }

    /// One static pose out of contact: the sensor's raw reading (sensor
    /// axes, about its origin; best a mean over the pose's stillness) with
    /// the sensor at `base_from_sensor` (`⁰Rₛ = ⁰Rₙ ᵗRₛ`). A non-finite
    /// value is a [`Fault::NonFinite`] and adds nothing.
    pub fn add(
        &mut self,
        raw: &Vector6<f64>,
        base_from_sensor: &Rotation3<f64>,
    ) -> Result<(), Fault> {
        check_finite(raw.as_slice(), "raw")?;
        check_finite(base_from_sensor.matrix().as_slice(), "base_from_sensor")?;
        let u = base_from_sensor.inverse() * self.gravity;
        // Force rows: f = u m + b_f; torque rows: τ = −[u]× (m c) + b_τ.
        let mut a_f = SMatrix::<f64, 3, 10>::zeros();
        a_f.fixed_view_mut::<3, 1>(0, 0).copy_from(&u);
        a_f.fixed_view_mut::<3, 3>(0, 4).fill_with_identity();
        let mut a_t = SMatrix::<f64, 3, 10>::zeros();
        a_t.fixed_view_mut::<3, 3>(0, 1).copy_from(&(-skew(&u)));
        a_t.fixed_view_mut::<3, 3>(0, 7).fill_with_identity();
        let (f, t) = (raw.fixed_rows::<3>(0), raw.fixed_rows::<3>(3));
        self.normal[0] += a_f.transpose() * a_f;
        self.normal[1] += a_t.transpose() * a_t;
        self.rhs[0] += a_f.transpose() * f;
        self.rhs[1] += a_t.transpose() * t;
        self.squares[0] += f.norm_squared();
        self.squares[1] += t.norm_squared();
        self.poses += 1;
        Ok(())
    }

    /// The least-squares estimate (see [`ToolCalibration`]).
    pub fn solve(&self) -> Result<ToolCalibration, CalibrationError> {
        if self.poses < 2 {
            return Err(CalibrationError::TooFewPoses { poses: self.poses });
        }
        let n = self.normal[0] + self.normal[1];
        let rhs = self.rhs[0] + self.rhs[1];
        // Scale the columns to unit diagonal (the unknowns have different
        // units), then solve by SVD: its singular values say how well each
        // direction of the parameters is seen.
        let d = SVector::<f64, 10>::from_fn(|i, _| {
            let v = n[(i, i)];
            if v > 0.0 { 1.0 / libm::sqrt(v) } else { 0.0 }
        });
        let scaled = Normal::from_fn(|i, j| d[i] * n[(i, j)] * d[j]);
        let svd = scaled.svd(true, true);
        // (nalgebra computes both when asked to.)
        let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
            return Err(CalibrationError::NotExcited {
                excitation: 0.0,
                parameter: PARAMETERS[0],
            });
        };
        let s = svd.singular_values;
        let (max, (k_min, min)) = (
            s.max(),
            s.iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::INFINITY),
                    |a, (i, v)| if v < a.1 { (i, v) } else { a },
                ),
        );
        let excitation = if max > 0.0 { min / max } else { 0.0 };
        let weakest_dir = v_t.row(k_min);
        let weakest = PARAMETERS[weakest_dir.transpose().iamax()];
        if excitation < SINGULAR_EXCITATION {
            return Err(CalibrationError::NotExcited {
                excitation,
                parameter: weakest,
            });
        }
        let b = rhs.component_mul(&d);
        let inv_s = SVector::<f64, 10>::from_fn(|i, _| 1.0 / s[i]);
        let y = v_t.transpose() * (inv_s.component_mul(&(u.transpose() * b)));
        let x = y.component_mul(&d);
        let rms = |k: usize, rows: u32| {
            let r2 = self.squares[k] - 2.0 * x.dot(&self.rhs[k])
                + (x.transpose() * self.normal[k] * x)[0];
            libm::sqrt(r2.max(0.0) / f64::from(rows))
        };
        let mass = x[0];
        let load = if mass > 0.0 {
            ToolLoad {
                mass,
                com: Vector3::new(x[1], x[2], x[3]) / mass,
            }
        } else {
            ToolLoad::default()
        };
        Ok(ToolCalibration {
            load,
            bias: Vector6::new(x[4], x[5], x[6], x[7], x[8], x[9]),
            residual_force: rms(0, 3 * self.poses),
            residual_torque: rms(1, 3 * self.poses),
            excitation,
            weakest,
            poses: self.poses,
        })
    }
}
