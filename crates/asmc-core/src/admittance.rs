//! The classical admittance controller (CAC), the paper's baseline (§5),
//! eqs. (39)–(44), with the home posture (38) below it.
//!
//! ```text
//! Md ën + Cd ėn + Kd en = −ΔF                                       (39)
//! Md Jn q̈c = ΔF + Kd en − (Cd Jn + Md J̇n) q̇ + Cd ṗn,ref + Md p̈n,ref  (44)
//! ```
//!
//! in the tool frame: position control in x, y, γ (`Kd ≠ 0`), force control
//! in z, α, β with equilibrium `Fz = Fz,ref`, `Fα = Fβ = 0`. `F` is the
//! wrench of the environment on the tool (crate conventions), under which
//! (39) is compliant as printed. Torques are in N·m: with the §7.1
//! rotational gains that gives `ωn ≈ 5 rad/s`; in N·mm it diverges.
//!
//! ```
//! # #[cfg(feature = "std")] {
//! use asmc_core::admittance::{Admittance, AdmittanceConfig};
//! use asmc_core::asmc::Input;
//! use asmc_core::Chain;
//! use nalgebra::{SVector, Vector6};
//! let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
//! let chain = Chain::<7>::from_urdf_file(urdf, "right_arm_base_link", "tool_tip")?;
//! let config = AdmittanceConfig::paper();
//! let q = config.posture.q0;
//! let mut ctl = Admittance::new(chain, config)?;
//! let pose = ctl.chain().kinematics(&q, &SVector::zeros())?.pose_vector();
//! let out = ctl.step(&Input::new(q, SVector::zeros(), Vector6::new(0.0, 0.0, -10.0, 0.0, 0.0, 0.0), pose))?;
//! assert!(out.qdd.iter().all(|v| v.is_finite()));
//! # }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use nalgebra::{Matrix3, SMatrix, SVector, Vector3, Vector6};

use crate::constraints::{ContactTargets, LEVEL1_ROWS, constraint_values};
use crate::controller::controller_basics;
use crate::error::ConfigError;
use crate::hierarchy::{Hierarchy, RowMask, hierarchy_for};
use crate::jacobian_error::{signs, with_jacobian_error_signs};
use crate::kinematics::{rpy_rate_matrix, rpy_rate_matrix_inverse};
use crate::posture::Posture;
use crate::safety::{Fault, Monitor, Safety, check_finite, check_state, check_wrench};
use crate::tick::{Diagnostics, ForceTargets, Input, Output, Phase, wrap_pose_difference};
use crate::{Chain, Controller, Kinematics, Pose};

/// Parameters of [`Admittance`], SI units; [`AdmittanceConfig::paper`] holds
/// §7.1.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct AdmittanceConfig<const N: usize> {
    /// Control period, s, in [`MIN_PERIOD`](crate::tick::MIN_PERIOD),
    /// [`MAX_PERIOD`](crate::tick::MAX_PERIOD).
    pub ts: f64,
    /// `Fz,ref`, N (< 0: pressing).
    pub fz_ref: f64,
    /// `Md` (diagonal; kg and kg·m²), > 0.
    pub md: [f64; 6],
    /// `Cd` (diagonal; N·s/m and N·m·s/rad), ≥ 0.
    pub cd: [f64; 6],
    /// `Kd` (diagonal; N/m and N·m/rad), ≥ 0; z, α, β must be 0 (40).
    pub kd: [f64; 6],
    /// §7.3: ignore the x and y forces (pure position control there).
    pub ignore_lateral_forces: bool,
    /// Level 3, eq. (38).
    pub posture: Posture<N>,
    /// Absolute tolerance on singular values in the hierarchy.
    pub tolerance: f64,
    /// A relative tolerance as well (NumPy's `rcond`): each level drops
    /// the singular values at or below `rcond · σ_max` of its block
    /// ([`Hierarchy::with_relative_tolerance`](crate::hierarchy::Hierarchy::with_relative_tolerance)).
    /// `None` (the presets): the absolute tolerance only; the authors'
    /// scripts use `Some(0.01)`. In `[0, 1)`.
    pub relative_tolerance: Option<f64>,
    /// Relative Jacobian error `je` of eq. (45).
    pub jacobian_error: f64,
    /// Which `S` of eq. (45) the Jacobian error uses, rows 4–6 being
    /// illegible in the print: 0 asmc's (the presets), 1 and 2 the print
    /// read two ways, 3 and above drawn at random
    /// ([`signs`]).
    pub jacobian_error_signs: u32,
    /// Safety stops.
    pub safety: Safety,
    /// Only for the reported `σ` (same definitions as the ASMC's, so that
    /// runs compare): `Fx,max`, `Fy,max`.
    pub lateral_limits: [f64; 2],
}

impl AdmittanceConfig<7> {
    /// §7.1 with the Sawyer's home posture.
    pub fn paper() -> Self {
        let s = crate::asmc::Config::paper();
        Self {
            ts: 0.02,
            fz_ref: -15.0,
            md: [37.0, 37.0, 48.0, 1.0, 1.0, 1.0],
            cd: [187.0, 187.0, 240.0, 5.0, 5.0, 5.0],
            kd: [250.0, 250.0, 0.0, 0.0, 0.0, 0.5],
            ignore_lateral_forces: false,
            posture: s.posture,
            tolerance: s.tolerance,
            relative_tolerance: None,
            jacobian_error: 0.0,
            jacobian_error_signs: 0,
            safety: s.safety,
            lateral_limits: [s.targets.fx_max, s.targets.fy_max],
        }
    }
}

impl<const N: usize> AdmittanceConfig<N> {
    /// The same parameters for an arm of `M` joints with home posture
    /// `posture` (38), the only part that depends on the joint count; see
    /// [`Config::with_posture`](crate::asmc::Config::with_posture).
    pub fn with_posture<const M: usize>(self, posture: Posture<M>) -> AdmittanceConfig<M> {
        AdmittanceConfig {
            ts: self.ts,
            fz_ref: self.fz_ref,
            md: self.md,
            cd: self.cd,
            kd: self.kd,
            ignore_lateral_forces: self.ignore_lateral_forces,
            posture,
            tolerance: self.tolerance,
            relative_tolerance: self.relative_tolerance,
            jacobian_error: self.jacobian_error,
            jacobian_error_signs: self.jacobian_error_signs,
            safety: self.safety,
            lateral_limits: self.lateral_limits,
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let err = |field, expected, value| {
            Err(ConfigError {
                field,
                expected,
                value,
            })
        };
        crate::tick::check_period(self.ts)?;
        if !(self.fz_ref.is_finite() && self.fz_ref < 0.0) {
            return err("fz_ref", "finite and < 0 (pressing)", self.fz_ref);
        }
        for i in 0..6 {
            if !(self.md[i].is_finite() && self.md[i] > 0.0) {
                return err("md", "finite and > 0", self.md[i]);
            }
            if !(self.cd[i].is_finite() && self.cd[i] >= 0.0) {
                return err("cd", "finite and >= 0", self.cd[i]);
            }
            if !(self.kd[i].is_finite() && self.kd[i] >= 0.0) {
                return err("kd", "finite and >= 0", self.kd[i]);
            }
        }
        for i in [2, 3, 4] {
            if self.kd[i] != 0.0 {
                return err(
                    "kd",
                    "0 on z, alpha, beta (force-controlled, eq. 40)",
                    self.kd[i],
                );
            }
        }
        self.posture.validate()?;
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return err("tolerance", "finite and > 0", self.tolerance);
        }
        if let Some(r) = self.relative_tolerance
            && !(r.is_finite() && (0.0..1.0).contains(&r))
        {
            return err("relative_tolerance", "finite and in [0, 1)", r);
        }
        if !(self.jacobian_error.is_finite() && self.jacobian_error.abs() < 1.0) {
            return err("jacobian_error", "finite, |je| < 1", self.jacobian_error);
        }
        // (Unchecked until 0.2.1: a NaN limit never stopped the CAC.)
        self.safety.validate(self.fz_ref)
    }
}

/// The admittance controller for an arm of `N` joints: [`Admittance::new`],
/// then [`Admittance::step`] every `Ts`. Same input and output as
/// [`Asmc`](crate::asmc::Asmc).
#[derive(Debug, Clone)]
pub struct Admittance<const N: usize> {
    chain: Chain<N>,
    config: AdmittanceConfig<N>,
    hierarchy: Hierarchy<N>,
    /// `pref`, `ṗref` of the previous tick.
    history: Option<(Vector6<f64>, Vector6<f64>)>,
    /// Input checks that look back over ticks.
    monitor: Monitor,
    /// Per-tick kinematics storage (filled in place, not moved).
    kinematics: Kinematics<N>,
}

impl<const N: usize> Admittance<N> {
    /// A controller for `chain` with `config`, validated.
    pub fn new(chain: Chain<N>, config: AdmittanceConfig<N>) -> Result<Self, ConfigError> {
        config.validate()?;
        let hierarchy = hierarchy_for(config.tolerance, config.relative_tolerance)?;
        Ok(Self {
            chain,
            config,
            hierarchy,
            history: None,
            monitor: Monitor::new(&config.safety, config.ts),
            kinematics: Kinematics::default(),
        })
    }

    /// The kinematic chain.
    pub fn chain(&self) -> &Chain<N> {
        &self.chain
    }

    /// The configuration.
    pub fn config(&self) -> &AdmittanceConfig<N> {
        &self.config
    }

    /// Forget the reference history and what the input checks remember.
    pub fn reset(&mut self) {
        self.history = None;
        self.monitor = Monitor::new(&self.config.safety, self.config.ts);
    }

    /// One tick of (44) over level 3. On a [`Fault`] the state is unchanged.
    ///
    /// In the [`Diagnostics`], `sigma` uses the ASMC's definitions (so that
    /// runs compare), `residual_level2` is the residual of (44) in tool axes
    /// `x y z α β γ`, and `residual_level1` its rows z, α, β, x, y; the
    /// sliding-mode fields (`phi`, weights, gains, band) are zero.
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
        self.chain
            .kinematics_into(&input.q, &input.qd, &mut self.kinematics)?;
        let wrench = sense(&self.kinematics.pose)?;
        check_wrench(&wrench, &c.safety)?;
        let input = &Input { wrench, ..*input };
        let k = &self.kinematics;
        let monitor = self
            .monitor
            .check(&self.chain, input, &k.jacobian_tool, &c.safety, c.ts)?;
        let p = k.pose_vector();
        let jn = if c.jacobian_error == 0.0 {
            k.jacobian_tool
        } else {
            with_jacobian_error_signs(
                &k.jacobian_tool,
                c.jacobian_error,
                &signs(c.jacobian_error_signs),
            )
        };

        let (prev_p, prev_pd) = self
            .history
            .unwrap_or((input.reference.pose(), Vector6::zeros()));
        let (p_ref, pd_ref, pdd_ref) = input.reference.derivatives(&prev_p, &prev_pd, c.ts);

        // (L R)⁻¹ = blkdiag(Rᵀ, Rᵀ M): base-frame RPY rates → tool twist.
        let r = *k.pose.rotation.matrix();
        let m = rpy_rate_matrix(p[3], p[4]);
        let to_tool = |x: &Vector6<f64>| -> Vector6<f64> {
            let lin = r.transpose() * x.fixed_rows::<3>(0);
            let ang = r.transpose() * (m * x.fixed_rows::<3>(3));
            stack(&lin, &ang)
        };
        let e_n = to_tool(&wrap_pose_difference(&p_ref, &p));
        // d/dt(L R) Jn q̇ = [ω × v; Ṁ⁻¹ ω] with [v; ω] = R Jn q̇ (base axes).
        let twist = k.jacobian_base * input.qd;
        let (v, w) = (
            twist.fixed_rows::<3>(0).into_owned(),
            twist.fixed_rows::<3>(3).into_owned(),
        );
        let rpy_rates = rpy_rate_matrix_inverse(p[3], p[4])? * w;
        let m_inv_dot = m_inverse_rate(p[3], p[4], rpy_rates[0], rpy_rates[1])?;
        let dlr = stack(&w.cross(&v), &(m_inv_dot * w));
        let mut pd_n = to_tool(&pd_ref);
        let mut pdd_n = to_tool(&(pdd_ref - dlr));
        for i in [2, 3, 4] {
            pd_n[i] = 0.0; // (41)
            pdd_n[i] = 0.0; // (42)
        }
        let mut delta_f = input.wrench; // (43)
        delta_f[2] -= c.fz_ref;
        if c.ignore_lateral_forces {
            delta_f[0] = 0.0;
            delta_f[1] = 0.0;
        }
        let jn_qd = jn * input.qd;
        let b1 = Vector6::from_fn(|i, _| {
            delta_f[i] + c.kd[i] * e_n[i] - c.cd[i] * jn_qd[i] - c.md[i] * k.jdot_qdot_tool[i]
                + c.cd[i] * pd_n[i]
                + c.md[i] * pdd_n[i]
        });
        let a1 = SMatrix::<f64, 6, N>::from_fn(|i, j| c.md[i] * jn[(i, j)]);
        let b3 = c.posture.target(&input.q, &input.qd);

        let h = &mut self.hierarchy;
        h.reset();
        let l1 = h.add_task(&a1, &b1, RowMask::ALL)?;
        let l3 = h.add_identity_task(&b3)?;
        let qdd = h.solution();
        check_finite(qdd.as_slice(), "qdd")?;
        self.history = Some((p_ref, pd_ref));
        self.monitor = monitor;

        let targets = ContactTargets {
            fz_ref: c.fz_ref,
            fx_max: c.lateral_limits[0],
            fy_max: c.lateral_limits[1],
            k: [0.0; LEVEL1_ROWS],
        };
        let values = constraint_values(&input.wrench, &Vector6::zeros(), &targets);
        Ok(Output {
            qdd,
            diagnostics: Diagnostics {
                phase: Phase::Contact,
                sigma: values.sigma,
                phi: values.phi,
                active: RowMask::NONE,
                weights: SVector::zeros(),
                gains: SVector::zeros(),
                band_per_stiffness: SVector::zeros(),
                rank_level1: l1.rank,
                residual_level1: SVector::from_fn(|i, _| l1.residual[[2, 3, 4, 0, 1][i]]),
                residual_level2: l1.residual,
                residual_level3: l3.residual,
                contributions: [l1.contribution, SVector::zeros(), l3.contribution],
                pose: p,
                pose_error: wrap_pose_difference(&p_ref, &p),
                active_work: self.monitor.work(),
            },
        })
    }
}

impl<const N: usize> Controller<N> for Admittance<N> {
    controller_basics!(Admittance, AdmittanceConfig);

    /// Always [`Phase::Contact`]: the admittance law has no approach phase.
    fn phase(&self) -> Phase {
        Phase::Contact
    }
    fn force_targets(&self) -> ForceTargets {
        ForceTargets {
            fz_ref: self.config.fz_ref,
            fx_max: self.config.lateral_limits[0],
            fy_max: self.config.lateral_limits[1],
        }
    }
}

/// `d/dt M(α, β)⁻¹` for RPY rates `α̇, β̇`, by a central difference of the
/// closed-form inverse (exact to ~1e-10).
fn m_inverse_rate(
    alpha: f64,
    beta: f64,
    alpha_dot: f64,
    beta_dot: f64,
) -> Result<Matrix3<f64>, Fault> {
    let h = 1e-6;
    let plus = rpy_rate_matrix_inverse(alpha + h * alpha_dot, beta + h * beta_dot)?;
    let minus = rpy_rate_matrix_inverse(alpha - h * alpha_dot, beta - h * beta_dot)?;
    Ok((plus - minus) / (2.0 * h))
}

fn stack(a: &Vector3<f64>, b: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(a[0], a[1], a[2], b[0], b[1], b[2])
}
