//! The ASMC controller, paper §3–4: level 1 sliding-mode contact
//! constraints with adaptive gains, level 2 path tracking (37), level 3 home
//! posture (38), resolved by the hierarchy (6)–(8); one call per tick.
//!
//! ```
//! # #[cfg(feature = "std")] {
//! use asmc_core::asmc::{Asmc, Config, Input};
//! use asmc_core::Chain;
//! use nalgebra::{SVector, Vector6};
//! let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
//! let chain = Chain::<7>::from_urdf_file(urdf, "right_arm_base_link", "tool_tip")?;
//! let config = Config::sawyer();
//! let q = config.posture.q0;
//! let mut ctl = Asmc::new(chain, config)?;
//! let pose = ctl.chain().kinematics(&q, &SVector::zeros())?.pose_vector();
//! // In contact, pressing with 10 N (environment on tool: Fz = −10 N).
//! let wrench = Vector6::new(0.0, 0.0, -10.0, 0.0, 0.0, 0.0);
//! let out = ctl.step(&Input::new(q, SVector::zeros(), wrench, pose))?;
//! assert!(out.qdd.iter().all(|v| v.is_finite()));
//! # }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use core::fmt;

use nalgebra::{SMatrix, SVector, Vector6};

use crate::constraints::{ContactTargets, LEVEL1_ROWS, constraint_values, level1_task};
use crate::finite::first_non_finite;
use crate::gains::{AdaptiveWeight, ConstraintKind, GainError, GainMode, sign};
use crate::hierarchy::{Hierarchy, HierarchyError, RowMask};
use crate::jacobian_error::with_jacobian_error;
use crate::kinematics::wrap_angle;
use crate::{Chain, Kinematics, KinematicsError};

/// Level-2 tracking, eq. (37).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracking {
    /// `KT,v`, 1/s.
    pub kv: f64,
    /// `KT,p`, 1/s².
    pub kp: f64,
    /// `u⁺T`, m/s² (rad/s² for the angle rows).
    pub u_plus: f64,
    /// What the z, α, β rows of (37) do; they belong to level 1.
    pub normal_rows: NormalRows,
    /// Largest position error fed to (37), m (the error vector is scaled
    /// down to this length).
    pub max_position_error: f64,
    /// Largest angle error fed to (37), rad, per angle.
    pub max_angle_error: f64,
}

/// The documented choice for the z, α, β rows of level 2 (`EQUATIONS.md`,
/// note to eq. 37): the paper's reference is a path on the surface plus
/// `γref`, while z, α, β are level 1's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NormalRows {
    /// The paper's full `A₂ = J` with zero error on z, α, β (their `pref`
    /// taken from the measured pose, so `e = ė = p̈ref = 0` there).
    ZeroError,
    /// Level 2 keeps only the rows x, y, γ.
    Masked,
}

/// Level-3 home posture, eq. (38).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Posture<const N: usize> {
    /// `K3,v`, 1/s.
    pub kv: f64,
    /// `K3,p`, 1/s².
    pub kp: f64,
    /// `q0`, rad.
    pub q0: SVector<f64, N>,
}

/// The approach phase: before contact the tool moves along its z axis at
/// a bounded speed, orientation held, until the contact force reaches
/// `switch_force`; then the sliding-mode level 1 takes over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Approach {
    /// Start in the approach phase (`false`: start in contact).
    pub enabled: bool,
    /// Tool speed along its z axis, m/s (> 0).
    pub speed: f64,
    /// Switch to contact once `Fz ≤ switch_force`, N (< 0, at most as
    /// strong as `Fz,ref`).
    pub switch_force: f64,
    /// Rate of the velocity loop of the approach, 1/s.
    pub gain: f64,
}

/// Where the controller stops the arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Safety {
    /// Largest `|Fz|`, N.
    pub max_normal_force: f64,
    /// Largest `|Fx|`, `|Fy|`, N.
    pub max_lateral_force: f64,
    /// Smallest singular value of the active level-1 rows below which the
    /// tick is [`Fault::Singular`] (in the units of `A₁`); §4.6.2.
    pub min_singular_value: f64,
}

/// Every parameter of [`Asmc`], SI units. [`Config::paper`] holds the values
/// of §6.1 as printed; [`Config::sawyer`] the ones that work in simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config<const N: usize> {
    /// Control period `Ts`, s.
    pub ts: f64,
    /// Level-1 targets and rate constants `K` (rows z, α, β, x, y).
    pub targets: ContactTargets,
    /// Switching gain `u⁺` of level 1 (34).
    pub u_plus: f64,
    /// Initial weights `W̄` per level-1 row (z, α, β, x, y), ≥ 0.
    pub weights: [f64; LEVEL1_ROWS],
    /// Adaptation per level-1 row: ASG (`μ`, window) or FSG.
    pub gain_modes: [GainMode; LEVEL1_ROWS],
    /// Level 2.
    pub tracking: Tracking,
    /// Level 3.
    pub posture: Posture<N>,
    /// Absolute tolerance on singular values in the hierarchy.
    pub tolerance: f64,
    /// Cut-off of a first-order low-pass on the rate `Ḟ`, Hz; `None`
    /// reproduces the paper (plain backward difference, which amplifies
    /// tick-to-tick noise about 1 + 2K/Ts ≈ 16 times).
    pub rate_filter_hz: Option<f64>,
    /// Relative Jacobian error `je` of eq. (45) (0: none), for §7.4.
    pub jacobian_error: f64,
    /// The approach phase.
    pub approach: Approach,
    /// Safety stops.
    pub safety: Safety,
}

impl Config<7> {
    /// §6.1 as printed, with the Sawyer's home posture `q0`. The printed
    /// orientation weights `W̄eq,α = W̄eq,β = 16` command ±6.4 rad/s²
    /// bang-bang and rock the tool off the surface in simulation; use
    /// [`Config::sawyer`] to run.
    pub fn paper() -> Self {
        let asg = GainMode::Adaptive {
            mu: 0.02,
            window: 1,
        };
        Self {
            ts: 0.02,
            targets: ContactTargets {
                fz_ref: -15.0,
                fx_max: 20.0,
                fy_max: 20.0,
                k: [0.15; LEVEL1_ROWS],
            },
            u_plus: 0.06,
            weights: [0.33, 16.0, 16.0, 0.069, 0.069],
            gain_modes: [asg; LEVEL1_ROWS],
            tracking: Tracking {
                kv: 5.0,
                kp: 3.0,
                u_plus: 0.01,
                normal_rows: NormalRows::ZeroError,
                max_position_error: 0.05,
                max_angle_error: 0.5,
            },
            posture: Posture {
                kv: 0.5,
                kp: 1.0,
                q0: SVector::from([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382]),
            },
            tolerance: crate::hierarchy::DEFAULT_TOLERANCE,
            rate_filter_hz: None,
            jacobian_error: 0.0,
            approach: Approach {
                enabled: true,
                speed: 0.005,
                switch_force: -15.0,
                gain: 10.0,
            },
            safety: Safety {
                max_normal_force: 100.0,
                max_lateral_force: 50.0,
                min_singular_value: 1e-6,
            },
        }
    }

    /// The paper's values with orientation weights `W̄α = W̄β = 0.3`, the
    /// values that hold the force in simulation (mean −14.8 N, 1.3 N RMS
    /// error in the prototype) — the start for a real robot too. Why 16
    /// fails: the authors' robot code multiplies level 1 by per-axis factors
    /// inside `A₁` (about 15 for α, β), so its printed weights correspond to
    /// ours divided by those factors (16/15 ≈ 1.1).
    pub fn sawyer() -> Self {
        let mut c = Self::paper();
        c.weights[1] = 0.3;
        c.weights[2] = 0.3;
        c
    }
}

/// A bad configuration field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConfigError {
    /// The field, as a path (`"tracking.kv"`).
    pub field: &'static str,
    /// What it must be.
    pub expected: &'static str,
    /// The rejected value (the first bad element for vectors).
    pub value: f64,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "config field `{}` must be {}, not {}",
            self.field, self.expected, self.value
        )
    }
}

impl core::error::Error for ConfigError {}

fn check(
    ok: bool,
    field: &'static str,
    expected: &'static str,
    value: f64,
) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError {
            field,
            expected,
            value,
        })
    }
}

fn positive(field: &'static str, v: f64) -> Result<(), ConfigError> {
    check(v.is_finite() && v > 0.0, field, "finite and > 0", v)
}

fn non_negative(field: &'static str, v: f64) -> Result<(), ConfigError> {
    check(v.is_finite() && v >= 0.0, field, "finite and >= 0", v)
}

impl<const N: usize> Config<N> {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        positive("ts", self.ts)?;
        let t = &self.targets;
        check(
            t.fz_ref.is_finite() && t.fz_ref < 0.0,
            "targets.fz_ref",
            "finite and < 0 (pressing)",
            t.fz_ref,
        )?;
        positive("targets.fx_max", t.fx_max)?;
        positive("targets.fy_max", t.fy_max)?;
        for &k in &t.k {
            non_negative("targets.k", k)?;
        }
        non_negative("u_plus", self.u_plus)?;
        for (i, &w) in self.weights.iter().enumerate() {
            AdaptiveWeight::new(kind(i), w, self.gain_modes[i]).map_err(|e| match e {
                GainError::Weight(v) => ConfigError {
                    field: "weights",
                    expected: "finite and >= 0",
                    value: v,
                },
                GainError::Mu(v) => ConfigError {
                    field: "gain_modes.mu",
                    expected: "finite and >= 0",
                    value: v,
                },
                GainError::Window(v) => ConfigError {
                    field: "gain_modes.window",
                    expected: "1..=8 ticks",
                    value: v as f64,
                },
            })?;
        }
        let tr = &self.tracking;
        non_negative("tracking.kv", tr.kv)?;
        non_negative("tracking.kp", tr.kp)?;
        non_negative("tracking.u_plus", tr.u_plus)?;
        positive("tracking.max_position_error", tr.max_position_error)?;
        positive("tracking.max_angle_error", tr.max_angle_error)?;
        non_negative("posture.kv", self.posture.kv)?;
        non_negative("posture.kp", self.posture.kp)?;
        if let Some(v) = self.posture.q0.iter().find(|v| !v.is_finite()) {
            return Err(ConfigError {
                field: "posture.q0",
                expected: "finite",
                value: *v,
            });
        }
        positive("tolerance", self.tolerance)?;
        if let Some(hz) = self.rate_filter_hz {
            positive("rate_filter_hz", hz)?;
        }
        check(
            self.jacobian_error.is_finite() && self.jacobian_error.abs() < 1.0,
            "jacobian_error",
            "finite, |je| < 1",
            self.jacobian_error,
        )?;
        let a = &self.approach;
        positive("approach.speed", a.speed)?;
        positive("approach.gain", a.gain)?;
        check(
            a.switch_force.is_finite() && a.switch_force < 0.0,
            "approach.switch_force",
            "finite and < 0",
            a.switch_force,
        )?;
        let s = &self.safety;
        positive("safety.max_normal_force", s.max_normal_force)?;
        positive("safety.max_lateral_force", s.max_lateral_force)?;
        non_negative("safety.min_singular_value", s.min_singular_value)?;
        check(
            s.max_normal_force > -t.fz_ref,
            "safety.max_normal_force",
            "above |targets.fz_ref|",
            s.max_normal_force,
        )?;
        Ok(())
    }
}

fn kind(row: usize) -> ConstraintKind {
    if row < 3 {
        ConstraintKind::Equality
    } else {
        ConstraintKind::Inequality
    }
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
    /// Effective switching gains `W̄ u⁺` (Fig. 3's `u⁺ₓ`).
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
}

/// One tick's result.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output<const N: usize> {
    /// Commanded joint accelerations `q̈c`, rad/s²; never NaN.
    pub qdd: SVector<f64, N>,
    /// What the tick computed.
    pub diagnostics: Diagnostics<N>,
}

/// Why a tick produced no command. The caller must stop the arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fault {
    /// An input element is NaN or infinite.
    NonFinite {
        /// `"q"`, `"qd"`, `"wrench"` or `"reference"`.
        field: &'static str,
        /// Index of the first bad element.
        index: usize,
    },
    /// The active level-1 rows lost rank (§4.6.2): the constraints can no
    /// longer be guaranteed.
    Singular {
        /// Rank found.
        rank: usize,
        /// Active rows.
        rows: usize,
        /// Smallest singular value (or its lower bound).
        sigma_min: f64,
    },
    /// A force beyond the safety limits.
    ForceLimit {
        /// Wrench index (0 = Fx, 1 = Fy, 2 = Fz).
        axis: usize,
        /// The force, N.
        value: f64,
        /// The limit, N.
        limit: f64,
    },
    /// Kinematics failed (e.g. the RPY singularity `cos β = 0`).
    Kinematics(KinematicsError),
    /// The hierarchy failed (overflow).
    Hierarchy(HierarchyError),
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite { field, index } => write!(f, "`{field}[{index}]` is NaN or infinite"),
            Self::Singular {
                rank,
                rows,
                sigma_min,
            } => write!(
                f,
                "level 1 is singular: rank {rank} of {rows} rows (sigma_min {sigma_min:e}); stop the arm"
            ),
            Self::ForceLimit { axis, value, limit } => {
                let name = ["Fx", "Fy", "Fz"][(*axis).min(2)];
                write!(
                    f,
                    "{name} = {value} N is beyond the safety limit {limit} N; stop the arm"
                )
            }
            Self::Kinematics(e) => write!(f, "kinematics: {e}"),
            Self::Hierarchy(e) => write!(f, "hierarchy: {e}"),
        }
    }
}

impl core::error::Error for Fault {}

impl From<KinematicsError> for Fault {
    fn from(e: KinematicsError) -> Self {
        Self::Kinematics(e)
    }
}

impl From<HierarchyError> for Fault {
    fn from(e: HierarchyError) -> Self {
        Self::Hierarchy(e)
    }
}

/// What is kept between ticks.
#[derive(Debug, Clone, Copy, PartialEq)]
struct History {
    p_ref: Vector6<f64>,
    pd_ref: Vector6<f64>,
    wrench: Vector6<f64>,
    wrench_rate: Vector6<f64>,
}

/// The ASMC controller for an arm of `N` joints. A value that owns its state
/// between ticks: [`Asmc::new`], then [`Asmc::step`] every `Ts`.
#[derive(Debug, Clone)]
pub struct Asmc<const N: usize> {
    chain: Chain<N>,
    config: Config<N>,
    hierarchy: Hierarchy<N>,
    weights: [AdaptiveWeight; LEVEL1_ROWS],
    history: Option<History>,
    phase: Phase,
    /// Per-tick kinematics storage (filled in place, not moved).
    kinematics: Kinematics<N>,
    /// Per-tick storage of the analytic Jacobian `J` of level 2.
    jacobian: SMatrix<f64, 6, N>,
}

impl<const N: usize> Asmc<N> {
    /// A controller for `chain` (base link → tool frame) with `config`,
    /// validated.
    pub fn new(chain: Chain<N>, config: Config<N>) -> Result<Self, ConfigError> {
        config.validate()?;
        let hierarchy = hierarchy_for(config.tolerance)?;
        let mut weights = [AdaptiveWeight::new(ConstraintKind::Equality, 0.0, GainMode::Fixed)
            .map_err(|_| ConfigError {
                field: "weights",
                expected: "finite and >= 0",
                value: 0.0,
            })?; LEVEL1_ROWS];
        for (i, w) in weights.iter_mut().enumerate() {
            *w = AdaptiveWeight::new(kind(i), config.weights[i], config.gain_modes[i]).map_err(
                |_| ConfigError {
                    field: "weights",
                    expected: "finite and >= 0 with valid gain modes",
                    value: config.weights[i],
                },
            )?;
        }
        let phase = if config.approach.enabled {
            Phase::Approach
        } else {
            Phase::Contact
        };
        Ok(Self {
            chain,
            config,
            hierarchy,
            weights,
            history: None,
            phase,
            kinematics: Kinematics::default(),
            jacobian: SMatrix::zeros(),
        })
    }

    /// The kinematic chain.
    pub fn chain(&self) -> &Chain<N> {
        &self.chain
    }

    /// The configuration.
    pub fn config(&self) -> &Config<N> {
        &self.config
    }

    /// The current phase.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Start over: history cleared, weights back to their initial values,
    /// phase back to approach (if enabled).
    pub fn reset(&mut self) {
        for (i, w) in self.weights.iter_mut().enumerate() {
            if let Ok(fresh) =
                AdaptiveWeight::new(kind(i), self.config.weights[i], self.config.gain_modes[i])
            {
                *w = fresh;
            }
        }
        self.history = None;
        self.phase = if self.config.approach.enabled {
            Phase::Approach
        } else {
            Phase::Contact
        };
    }

    /// One tick: `q̈c` from the state, the wrench and the reference. On a
    /// [`Fault`] the internal state is left as it was before the call.
    pub fn step(&mut self, input: &Input<N>) -> Result<Output<N>, Fault> {
        let c = &self.config;
        check_input(input, &c.safety)?;
        let f = input.wrench;

        // Kinematics (lines 2–3), with the Jacobian error of (45) if asked.
        // (J̇ q̇ is not used by the ASMC: level 2 is eq. (37) as printed.)
        self.chain.jacobians_into(&input.q, &mut self.kinematics)?;
        let k = &self.kinematics;
        let p = k.pose_vector();
        let jn_with_error;
        let (jn, j) = if c.jacobian_error == 0.0 {
            k.analytic_jacobian_into(&mut self.jacobian)?;
            (&k.jacobian_tool, &self.jacobian)
        } else {
            jn_with_error = with_jacobian_error(&k.jacobian_tool, c.jacobian_error);
            let jn = &jn_with_error;
            let r = k.pose.rotation.matrix();
            let mut jb = SMatrix::<f64, 6, N>::zeros();
            jb.fixed_rows_mut::<3>(0)
                .copy_from(&(r * jn.fixed_rows::<3>(0)));
            jb.fixed_rows_mut::<3>(3)
                .copy_from(&(r * jn.fixed_rows::<3>(3)));
            self.jacobian = k.rpy_map()? * jb; // J = L R Jn,e, eqs. (4), (45)
            (jn, &self.jacobian)
        };

        // Reference history (lines 4–5), started from the first reference.
        let prev = self.history.unwrap_or(History {
            p_ref: reference_pose(&input.reference),
            pd_ref: Vector6::zeros(),
            wrench: f,
            wrench_rate: Vector6::zeros(),
        });
        let (mut p_ref, pd_ref, pdd_ref) =
            reference_derivatives(&input.reference, &prev.p_ref, &prev.pd_ref, c.ts);

        // Ḟ (line 6), optionally low-passed.
        let raw_rate = (f - prev.wrench) / c.ts;
        let f_dot = match c.rate_filter_hz {
            None => raw_rate,
            Some(hz) => {
                let tau = 1.0 / (2.0 * core::f64::consts::PI * hz);
                let a = c.ts / (tau + c.ts);
                prev.wrench_rate + (raw_rate - prev.wrench_rate) * a
            }
        };

        // Phase switch: contact once the force has built up.
        let mut phase = self.phase;
        if phase == Phase::Approach && f[2] <= c.approach.switch_force {
            phase = Phase::Contact;
        }

        // Level 1.
        let values = constraint_values(&f, &f_dot, &c.targets);
        let mut weights = self.weights;
        let (a1, b1, mask1) = match phase {
            Phase::Contact => {
                if self.phase == Phase::Approach {
                    for w in &mut weights {
                        w.reset_history();
                    }
                }
                for (i, w) in weights.iter_mut().enumerate() {
                    w.update(values.phi[i], c.ts);
                }
                let wv = SVector::<f64, LEVEL1_ROWS>::from_fn(|i, _| weights[i].weight());
                level1_task(jn, &f, &values, &c.targets, &wv, c.u_plus)
            }
            Phase::Approach => approach_task(jn, &input.qd, &c.approach),
        };

        // Level 2, eq. (37), with wrapped and bounded errors.
        let pd = j * input.qd;
        let mut e = wrap_pose_difference(&p_ref, &p);
        let mut e_dot = pd_ref - pd;
        let mut pdd = pdd_ref;
        let mut mask2 = RowMask::ALL;
        for row in [2usize, 3, 4] {
            match c.tracking.normal_rows {
                NormalRows::ZeroError => {
                    p_ref[row] = p[row];
                    e[row] = 0.0;
                    e_dot[row] = 0.0;
                    pdd[row] = 0.0;
                }
                NormalRows::Masked => mask2 = mask2.with(row, false),
            }
        }
        bound_error(
            &mut e,
            c.tracking.max_position_error,
            c.tracking.max_angle_error,
        );
        let tr = c.tracking;
        let b2 = Vector6::from_fn(|i, _| {
            let s = if tr.kv > 0.0 {
                e_dot[i] + tr.kp / tr.kv * e[i]
            } else {
                e[i]
            };
            pdd[i] + tr.kv * e_dot[i] + tr.kp * e[i] + sign(s) * tr.u_plus
        });

        // Level 3, eq. (38).
        let b3 = -input.qd * c.posture.kv + (c.posture.q0 - input.q) * c.posture.kp;

        // Hierarchy (7)–(8).
        let h = &mut self.hierarchy;
        h.reset();
        let l1 = h.add_task(&a1, &b1, mask1)?;
        let rows1 = mask1.count(LEVEL1_ROWS);
        if l1.rank < rows1 || (rows1 > 0 && l1.sigma_min < c.safety.min_singular_value) {
            return Err(Fault::Singular {
                rank: l1.rank,
                rows: rows1,
                sigma_min: l1.sigma_min,
            });
        }
        let l2 = h.add_task(j, &b2, mask2)?;
        let l3 = h.add_identity_task(&b3)?;
        let qdd = h.solution();
        check_finite(qdd.as_slice(), "qdd")?;

        // Commit the state only now (a fault leaves it untouched).
        self.weights = weights;
        self.phase = phase;
        self.history = Some(History {
            p_ref,
            pd_ref,
            wrench: f,
            wrench_rate: f_dot,
        });

        let wv = SVector::<f64, LEVEL1_ROWS>::from_fn(|i, _| self.weights[i].weight());
        Ok(Output {
            qdd,
            diagnostics: Diagnostics {
                phase,
                sigma: values.sigma,
                phi: values.phi,
                active: mask1,
                weights: wv,
                gains: wv * c.u_plus,
                band_per_stiffness: wv * (c.u_plus * c.ts),
                rank_level1: l1.rank,
                residual_level1: l1.residual,
                residual_level2: l2.residual,
                residual_level3: l3.residual,
                contributions: [l1.contribution, l2.contribution, l3.contribution],
                pose: p,
                pose_error: e,
            },
        })
    }
}

/// Level 1 of the approach phase: tool-frame velocity `[0 0 v 0 0 0]` on the
/// rows z, α, β of `Jn` (a first-order velocity loop), x and y left to
/// level 2.
fn approach_task<const N: usize>(
    jn: &SMatrix<f64, 6, N>,
    qd: &SVector<f64, N>,
    a: &Approach,
) -> (
    SMatrix<f64, LEVEL1_ROWS, N>,
    SVector<f64, LEVEL1_ROWS>,
    RowMask,
) {
    let twist = jn * qd;
    let mut m = SMatrix::<f64, LEVEL1_ROWS, N>::zeros();
    let mut b = SVector::<f64, LEVEL1_ROWS>::zeros();
    for (row, axis) in [2usize, 3, 4].into_iter().enumerate() {
        m.row_mut(row).copy_from(&jn.row(axis));
        let target = if axis == 2 { a.speed } else { 0.0 };
        b[row] = a.gain * (target - twist[axis]);
    }
    (m, b, RowMask::ALL.with(3, false).with(4, false))
}

/// `a − b` with the angle components wrapped into (−π, π].
pub(crate) fn wrap_pose_difference(a: &Vector6<f64>, b: &Vector6<f64>) -> Vector6<f64> {
    let mut d = a - b;
    for i in 3..6 {
        d[i] = wrap_angle(d[i]);
    }
    d
}

/// Scale the position error down to `max_pos` and clamp each angle error
/// to `±max_angle`.
fn bound_error(e: &mut Vector6<f64>, max_pos: f64, max_angle: f64) {
    let n = libm::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    if n > max_pos {
        let s = max_pos / n;
        for i in 0..3 {
            e[i] *= s;
        }
    }
    for i in 3..6 {
        e[i] = e[i].clamp(-max_angle, max_angle);
    }
}

/// The hierarchy solver of a controller, with the config's tolerance.
pub(crate) fn hierarchy_for<const N: usize>(tolerance: f64) -> Result<Hierarchy<N>, ConfigError> {
    Hierarchy::new(tolerance).map_err(|_| ConfigError {
        field: "tolerance",
        expected: "finite and > 0",
        value: tolerance,
    })
}

/// `pref` of a reference.
pub(crate) fn reference_pose(r: &Reference) -> Vector6<f64> {
    match r {
        Reference::Pose(p) => *p,
        Reference::Trajectory { pose, .. } => *pose,
    }
}

/// `pref, ṗref, p̈ref`: given, or by backward differences from the previous
/// tick's `pref` and `ṗref` (pseudo-code lines 4–5; angles wrapped).
pub(crate) fn reference_derivatives(
    r: &Reference,
    prev_pose: &Vector6<f64>,
    prev_velocity: &Vector6<f64>,
    ts: f64,
) -> (Vector6<f64>, Vector6<f64>, Vector6<f64>) {
    match r {
        Reference::Pose(p) => {
            let pd = wrap_pose_difference(p, prev_pose) / ts;
            (*p, pd, (pd - prev_velocity) / ts)
        }
        Reference::Trajectory {
            pose,
            velocity,
            acceleration,
        } => (*pose, *velocity, *acceleration),
    }
}

/// Finite inputs and forces within the safety limits.
pub(crate) fn check_input<const N: usize>(input: &Input<N>, safety: &Safety) -> Result<(), Fault> {
    check_finite(input.q.as_slice(), "q")?;
    check_finite(input.qd.as_slice(), "qd")?;
    check_finite(input.wrench.as_slice(), "wrench")?;
    match &input.reference {
        Reference::Pose(p) => check_finite(p.as_slice(), "reference")?,
        Reference::Trajectory {
            pose,
            velocity,
            acceleration,
        } => {
            for v in [pose, velocity, acceleration] {
                check_finite(v.as_slice(), "reference")?;
            }
        }
    }
    let f = &input.wrench;
    for (axis, limit) in [
        (0, safety.max_lateral_force),
        (1, safety.max_lateral_force),
        (2, safety.max_normal_force),
    ] {
        if libm::fabs(f[axis]) > limit {
            return Err(Fault::ForceLimit {
                axis,
                value: f[axis],
                limit,
            });
        }
    }
    Ok(())
}

/// `Fault::NonFinite` naming `field` and the first bad index, if any.
#[inline(always)]
pub(crate) fn check_finite(x: &[f64], field: &'static str) -> Result<(), Fault> {
    match first_non_finite(x) {
        Some(index) => Err(Fault::NonFinite { field, index }),
        None => Ok(()),
    }
}
