//! The tick contract every controller shares ([`Controller`](crate::Controller)):
//! what a tick reads ([`Input`], its [`Reference`]) and gives ([`Output`]
//! with its [`Diagnostics`]), the controller's [`Phase`], and the
//! reference's derivatives (pseudo-code lines 4–5).

use nalgebra::{SVector, Vector6};

use crate::constraints::LEVEL1_ROWS;
use crate::hierarchy::RowMask;
use crate::kinematics::wrap_angle;

/// The shortest control period a controller or a velocity command accepts,
/// s (10 kHz: beyond any robot's command rate; a shorter period makes the
/// rate estimates `σ̇ = Δσ / Ts` overflow).
pub const MIN_PERIOD: f64 = 1e-4;
/// The longest control period accepted, s (1 Hz: force control at a
/// slower rate is not force control).
pub const MAX_PERIOD: f64 = 1.0;

/// `Ok` if `ts` is a period in [`MIN_PERIOD`], [`MAX_PERIOD`], else a
/// [`ConfigError`] for the field `ts`.
pub(crate) fn check_period(ts: f64) -> Result<(), crate::ConfigError> {
    crate::error::check(
        ts.is_finite() && (MIN_PERIOD..=MAX_PERIOD).contains(&ts),
        "ts",
        "a period in [1e-4, 1] s",
        ts,
    )
}

/// The reference of one tick (base frame, `[x y z α β γ]`, m and rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reference {
    /// A pose only; velocity and acceleration by backward differences
    /// (pseudo-code lines 4–5).
    Pose(Vector6<f64>),
    /// Pose with its velocity and acceleration.
    Trajectory {
        /// `pref`.
        pose: Vector6<f64>,
        /// `ṗref`.
        velocity: Vector6<f64>,
        /// `p̈ref`.
        acceleration: Vector6<f64>,
    },
}

impl Reference {
    /// `pref`, the pose to track.
    pub fn pose(&self) -> Vector6<f64> {
        match self {
            Self::Pose(p) => *p,
            Self::Trajectory { pose, .. } => *pose,
        }
    }

    /// `pref, ṗref, p̈ref`: given, or by backward differences from the
    /// previous tick's `pref` and `ṗref` (pseudo-code lines 4–5; angles
    /// wrapped).
    pub(crate) fn derivatives(
        &self,
        prev_pose: &Vector6<f64>,
        prev_velocity: &Vector6<f64>,
        ts: f64,
    ) -> (Vector6<f64>, Vector6<f64>, Vector6<f64>) {
        match self {
            Self::Pose(p) => {
                let pd = wrap_pose_difference(p, prev_pose) / ts;
                (*p, pd, (pd - prev_velocity) / ts)
            }
            Self::Trajectory {
                pose,
                velocity,
                acceleration,
            } => (*pose, *velocity, *acceleration),
        }
    }
}

/// `a − b` with the angle components wrapped into (−π, π].
pub(crate) fn wrap_pose_difference(a: &Vector6<f64>, b: &Vector6<f64>) -> Vector6<f64> {
    let mut d = a - b;
    for i in 3..6 {
        d[i] = wrap_angle(d[i]);
    }
    d
}

/// What the controller reads each tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Input<const N: usize> {
    /// Joint positions, rad.
    pub q: SVector<f64, N>,
    /// Joint velocities, rad/s.
    pub qd: SVector<f64, N>,
    /// Filtered wrench of the environment on the tool, tool frame (crate
    /// conventions), N and N·m.
    pub wrench: Vector6<f64>,
    /// The reference.
    pub reference: Reference,
}

impl<const N: usize> Input<N> {
    /// An input with a pose reference.
    pub fn new(
        q: SVector<f64, N>,
        qd: SVector<f64, N>,
        wrench: Vector6<f64>,
        pose: Vector6<f64>,
    ) -> Self {
        Self {
            q,
            qd,
            wrench,
            reference: Reference::Pose(pose),
        }
    }
}

/// The controller's phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Moving along the tool axis towards the surface.
    Approach,
    /// In contact: the sliding-mode level 1 is on.
    Contact,
}

/// Everything a tick computed besides `q̈c`, for plots and logs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diagnostics<const N: usize> {
    /// Phase of this tick.
    pub phase: Phase,
    /// `σ` of the level-1 rows (z, α, β, x, y), N and N·m.
    pub sigma: SVector<f64, LEVEL1_ROWS>,
    /// `φ` of the level-1 rows.
    pub phi: SVector<f64, LEVEL1_ROWS>,
    /// Rows of level 1 in use (inequalities while violated).
    pub active: RowMask,
    /// Weights `W̄` after this tick's adaptation.
    pub weights: SVector<f64, LEVEL1_ROWS>,
    /// Effective switching gains `W̄ u⁺` of this tick's `b₁` (Fig. 3's
    /// `u⁺ₓ`; with [`Config::reaching_floor`](crate::asmc::Config::reaching_floor)
    /// the floored weights).
    pub gains: SVector<f64, LEVEL1_ROWS>,
    /// Chattering band per unit contact stiffness, `Ts u⁺ W̄` (eq. 20):
    /// multiply by the stiffness (N/m, N·m/rad) for the band in N, N·m.
    pub band_per_stiffness: SVector<f64, LEVEL1_ROWS>,
    /// Rank of the level-1 rows.
    pub rank_level1: usize,
    /// Level-1 residual `A₁ q̈c − b₁`.
    pub residual_level1: SVector<f64, LEVEL1_ROWS>,
    /// Level-2 residual `A₂ q̈c − b₂`.
    pub residual_level2: Vector6<f64>,
    /// Level-3 residual `q̈c − b₃`.
    pub residual_level3: SVector<f64, N>,
    /// Each level's term of `q̈c` (7).
    pub contributions: [SVector<f64, N>; 3],
    /// Measured pose `p`, m and rad.
    pub pose: Vector6<f64>,
    /// Pose error fed to level 2 (wrapped, bounded), m and rad.
    pub pose_error: Vector6<f64>,
    /// The safety monitor's one-sided sums of the contact's work on the
    /// tool after this tick, J: along tool x, y and about tool x, y
    /// ([`Safety::max_active_work`](crate::safety::Safety::max_active_work)
    /// stops the arm past its limit; a passive surface keeps them small).
    pub active_work: [f64; 4],
}

/// One tick's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output<const N: usize> {
    /// Commanded joint accelerations `q̈c`, rad/s²; never NaN.
    pub qdd: SVector<f64, N>,
    /// What the tick computed.
    pub diagnostics: Diagnostics<N>,
}

/// The forces a controller holds the contact to (the wrench's crate
/// conventions): `Fz → Fz,ref`, `|Fx| ≤ Fx,max`, `|Fy| ≤ Fy,max`, N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceTargets {
    /// `Fz,ref`, N (< 0: pressing).
    pub fz_ref: f64,
    /// `Fx,max`, N.
    pub fx_max: f64,
    /// `Fy,max`, N.
    pub fy_max: f64,
}
