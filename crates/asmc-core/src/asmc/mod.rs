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

mod approach;
mod config;
mod tracking;

use nalgebra::{SMatrix, SVector, Vector6};

pub use config::{
    AUTHORS_LEVEL1_SCALE, Approach, Config, NormalRows, PRESETS, SAWYER_LEAK, Tracking,
};
// The shared tick types, safety and errors, where they were before 0.4.
pub use crate::error::ConfigError;
pub use crate::posture::Posture;
pub use crate::safety::{Fault, Safety};
pub use crate::tick::{Diagnostics, Input, Output, Phase, Reference};

use approach::approach_task;
use config::kind;
use tracking::{bound_error, tracking_target};

use crate::constraints::{ConstraintValues, LEVEL1_ROWS, constraint_values, level1_task};
use crate::controller::controller_basics;
use crate::gains::{AdaptiveWeight, ConstraintKind, GainMode, reaching_floor, sign};
use crate::hierarchy::{Hierarchy, RowMask, hierarchy_for};
use crate::jacobian_error::{signs, with_jacobian_error_signs};
use crate::safety::{Monitor, check_finite, check_state, check_wrench};
use crate::tick::{ForceTargets, wrap_pose_difference};
use crate::{Chain, Controller, Kinematics, Pose};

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
    /// Input checks that look back over ticks.
    monitor: Monitor,
    /// Ticks in a row in contact with `Fz` above `approach.lost_force`.
    lost: u32,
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
        let hierarchy = hierarchy_for(config.tolerance, config.relative_tolerance)?;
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
            monitor: Monitor::new(&config.safety, config.ts),
            lost: 0,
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
        self.monitor = Monitor::new(&self.config.safety, self.config.ts);
        self.lost = 0;
        self.phase = if self.config.approach.enabled {
            Phase::Approach
        } else {
            Phase::Contact
        };
    }

    /// One tick: `q̈c` from the state, the wrench and the reference. On a
    /// [`Fault`] the internal state is left as it was before the call.
    pub fn step(&mut self, input: &Input<N>) -> Result<Output<N>, Fault> {
        self.step_with(input, |_| Ok(input.wrench))
    }

    /// [`Controller::step_with`]: one tick whose wrench `sense` gives from
    /// this tick's tool pose (`input.wrench` is not read).
    pub fn step_with(
        &mut self,
        input: &Input<N>,
        sense: impl FnOnce(&Pose) -> Result<Vector6<f64>, Fault>,
    ) -> Result<Output<N>, Fault> {
        let c = &self.config;
        check_state(input)?;

        // Kinematics (lines 2–3), with the Jacobian error of (45) if asked.
        // (J̇ q̇ is not used by the ASMC: level 2 is eq. (37) as printed.)
        self.chain.jacobians_into(&input.q, &mut self.kinematics)?;
        let f = sense(&self.kinematics.pose)?;
        check_wrench(&f, &c.safety)?;
        let input = &Input {
            wrench: f,
            ..*input
        };
        let k = &self.kinematics;
        let monitor = self
            .monitor
            .check(&self.chain, input, &k.jacobian_tool, &c.safety, c.ts)?;
        let p = k.pose_vector();
        let jn_with_error;
        let (jn, j) = if c.jacobian_error == 0.0 {
            k.analytic_jacobian_into(&mut self.jacobian)?;
            (&k.jacobian_tool, &self.jacobian)
        } else {
            jn_with_error = with_jacobian_error_signs(
                &k.jacobian_tool,
                c.jacobian_error,
                &signs(c.jacobian_error_signs),
            );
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
            p_ref: input.reference.pose(),
            pd_ref: Vector6::zeros(),
            wrench: f,
            wrench_rate: Vector6::zeros(),
        });
        let (mut p_ref, pd_ref, pdd_ref) =
            input.reference.derivatives(&prev.p_ref, &prev.pd_ref, c.ts);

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
        // Contact lost (the surface dropped away): back to the approach.
        let mut lost = if phase == Phase::Contact && f[2] > c.approach.lost_force {
            self.lost.saturating_add(1)
        } else {
            0
        };
        if c.approach.lost_ticks > 0 && lost >= c.approach.lost_ticks {
            phase = Phase::Approach;
            lost = 0;
        }

        // Level 1.
        let values = constraint_values(&f, &f_dot, &c.targets);
        let mut weights = self.weights;
        let mut used = SVector::<f64, LEVEL1_ROWS>::zeros(); // W̄ in b₁ (floored)
        let (a1, b1, mask1) = match phase {
            Phase::Contact => {
                if self.phase == Phase::Approach {
                    for w in &mut weights {
                        w.reset_history();
                    }
                }
                for (i, w) in weights.iter_mut().enumerate() {
                    w.update(values.phi[i], c.ts);
                    if let Some(max) = c.max_weights[i] {
                        w.cap(max);
                    }
                }
                let mut wv = SVector::<f64, LEVEL1_ROWS>::from_fn(|i, _| weights[i].weight());
                if let Some(margin) = c.reaching_floor {
                    floor_lateral_weights(&mut wv, &values, margin, jn, &input.qd, &f, c);
                }
                used = wv;
                let (mut a, b, mask) = level1_task(jn, &f, &values, &c.targets, &wv, c.u_plus);
                // The authors' units (`Config::level1_scale`): rows of A₁
                // scaled, b₁ not.
                for (row, &s) in c.level1_scale.iter().enumerate() {
                    if s != 1.0 {
                        a.row_mut(row).scale_mut(s);
                    }
                }
                (a, b, mask)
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
                NormalRows::ZeroError => p_ref[row] = p[row],
                NormalRows::Masked => mask2 = mask2.with(row, false),
            }
            // Level 1's rows carry no error either way: a masked z error
            // must not shrink the x, y bound below (found by the NumPy
            // reference; it did until 0.2.1).
            e[row] = 0.0;
            e_dot[row] = 0.0;
            pdd[row] = 0.0;
        }
        bound_error(
            &mut e,
            c.tracking.max_position_error,
            c.tracking.max_angle_error,
        );
        let b2 = tracking_target(&c.tracking, &e, &e_dot, &pdd);

        // Level 3, eq. (38).
        let b3 = c.posture.target(&input.q, &input.qd);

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
        // What a driver reads of the tick is finite too, or the tick is a
        // fault (found by fuzzing: W̄x = u⁺ = 1e300, each finite, made the
        // effective gain W̄x u⁺ infinite on an accepted tick).
        let wv = SVector::<f64, LEVEL1_ROWS>::from_fn(|i, _| weights[i].weight());
        if phase == Phase::Approach {
            used = wv;
        }
        let gains = used * c.u_plus;
        check_finite(values.phi.as_slice(), "phi")?;
        check_finite(gains.as_slice(), "gains")?;

        // Commit the state only now (a fault leaves it untouched).
        self.weights = weights;
        self.phase = phase;
        self.monitor = monitor;
        self.lost = lost;
        self.history = Some(History {
            p_ref,
            pd_ref,
            wrench: f,
            wrench_rate: f_dot,
        });

        Ok(Output {
            qdd,
            diagnostics: Diagnostics {
                phase,
                sigma: values.sigma,
                phi: values.phi,
                active: mask1,
                weights: wv,
                gains,
                band_per_stiffness: used * (c.u_plus * c.ts),
                rank_level1: l1.rank,
                residual_level1: l1.residual,
                residual_level2: l2.residual,
                residual_level3: l3.residual,
                contributions: [l1.contribution, l2.contribution, l3.contribution],
                pose: p,
                pose_error: e,
                active_work: self.monitor.work(),
            },
        })
    }
}

impl<const N: usize> Controller<N> for Asmc<N> {
    controller_basics!(Asmc, Config);

    fn phase(&self) -> Phase {
        self.phase
    }
    fn force_targets(&self) -> ForceTargets {
        let t = &self.config.targets;
        ForceTargets {
            fz_ref: t.fz_ref,
            fx_max: t.fx_max,
            fy_max: t.fy_max,
        }
    }
}

/// Raise the weights of the active lateral rows (x, y) to the reaching
/// floor ([`Config::reaching_floor`]): the speed the row must yield at is
/// `margin · ḋ + φ / (k T)`, `ḋ = −sign(F) v` the tool's own speed into the
/// obstacle (`v` its velocity in tool axes, `Jn q̇`), and `φ / (k T)` the
/// speed that takes `φ` (which already holds the force rate, `K σ̇`) back
/// to 0 in about `T` on a contact of stiffness `k`
/// ([`Config::reaching_stiffness`], [`Config::reaching_time`]).
fn floor_lateral_weights<const N: usize>(
    weights: &mut SVector<f64, LEVEL1_ROWS>,
    values: &ConstraintValues,
    margin: f64,
    jn: &SMatrix<f64, 6, N>,
    qd: &SVector<f64, N>,
    f: &Vector6<f64>,
    c: &Config<N>,
) {
    let (stiffness, time) = (c.reaching_stiffness, c.reaching_time);
    let active = values.active();
    for (row, axis) in [(3usize, 0usize), (4, 1)] {
        if !active.contains(row) {
            continue;
        }
        let tool = -sign(f[axis]) * jn.row(axis).dot(&qd.transpose());
        let speed = margin * tool.max(0.0) + values.phi[row].max(0.0) / (stiffness * time);
        // A row of A₁ scaled by c moves at W̄ u⁺ / c: the floor scales with it.
        let floor = c.level1_scale[row] * reaching_floor(1.0, speed, c.u_plus);
        weights[row] = weights[row].max(floor);
    }
}
