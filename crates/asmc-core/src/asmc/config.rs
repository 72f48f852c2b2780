//! The ASMC's configuration: every parameter with its unit, the paper's
//! values ([`Config::paper`]) and the ones that run ([`Config::sawyer`]),
//! and their validation ([`ConfigError`] names the field).

use nalgebra::SVector;

use crate::constraints::{ContactTargets, LEVEL1_ROWS, MAX_RATE_CONSTANT};
use crate::error::{ConfigError, check, non_negative, positive};
use crate::gains::{AdaptiveWeight, ConstraintKind, GainError, GainMode};
use crate::posture::Posture;
use crate::safety::Safety;

/// Level-2 tracking, eq. (37).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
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
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, rename_all = "snake_case")
)]
pub enum NormalRows {
    /// The paper's full `A₂ = J` with zero error on z, α, β (their `pref`
    /// taken from the measured pose, so `e = ė = p̈ref = 0` there).
    ZeroError,
    /// Level 2 keeps only the rows x, y, γ.
    Masked,
}

/// The approach phase: before contact the tool moves along its z axis at
/// a bounded speed, orientation held, until the contact force reaches
/// `switch_force`; then the sliding-mode level 1 takes over.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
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
    /// Contact counts as lost while `Fz > lost_force`, N (≤ 0, weaker
    /// than `switch_force`).
    pub lost_force: f64,
    /// Ticks of lost contact after which the controller goes back to the
    /// approach (re-approach, whether or not it started with one); 0:
    /// never, the sliding mode keeps pressing towards a surface that left.
    pub lost_ticks: u32,
}

/// Every parameter of [`Asmc`](super::Asmc), SI units. [`Config::paper`] holds the values
/// of §6.1 as printed; [`Config::sawyer`] the ones that work in simulation.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Config<const N: usize> {
    /// Control period `Ts`, s, in [`MIN_PERIOD`](crate::tick::MIN_PERIOD),
    /// [`MAX_PERIOD`](crate::tick::MAX_PERIOD).
    pub ts: f64,
    /// Level-1 targets and rate constants `K` (rows z, α, β, x, y).
    pub targets: ContactTargets,
    /// Switching gain `u⁺` of level 1 (34).
    pub u_plus: f64,
    /// Initial weights `W̄` per level-1 row (z, α, β, x, y), ≥ 0.
    pub weights: [f64; LEVEL1_ROWS],
    /// Per-row factors `c` multiplying level 1's rows of `A₁` (z, α, β, x,
    /// y), finite and > 0; `b₁` is not scaled, so a row moves at
    /// `W̄ u⁺ / c` and its weight is in the units of `c`: 1 is eq. (34) as
    /// printed ([`Config::paper`], [`Config::sawyer`]);
    /// [`AUTHORS_LEVEL1_SCALE`] the authors' robot code's
    /// ([`Config::authors`]). The reaching floor is scaled with it, so it
    /// keeps its speed.
    pub level1_scale: [f64; LEVEL1_ROWS],
    /// Adaptation per level-1 row: ASG (`μ`, window) or FSG.
    pub gain_modes: [GainMode; LEVEL1_ROWS],
    /// Upper bounds on the adaptive weights per row (`None`: unbounded, the
    /// paper's laws (21)–(22)), ≥ the initial weight. [`Config::sawyer`]
    /// bounds `W̄z` at 1.0, where the chattering band of eq. (20),
    /// `Ts u⁺ W̄ k`, is 10 N on the 8600 N/m plate — the peak chattering
    /// the paper reports in `σeq,z` (§7.5). Without it `W̄z` drifts up
    /// under command latency (0.33 → 2.4 over 2400 s;
    /// `docs/lateral-force-bound.md`).
    pub max_weights: [Option<f64>; LEVEL1_ROWS],
    /// Level 2.
    pub tracking: Tracking,
    /// Level 3.
    pub posture: Posture<N>,
    /// Absolute tolerance on singular values in the hierarchy.
    pub tolerance: f64,
    /// A relative tolerance as well (NumPy's `rcond`): each level drops
    /// the singular values at or below `rcond · σ_max` of its block
    /// ([`Hierarchy::with_relative_tolerance`](crate::hierarchy::Hierarchy::with_relative_tolerance)).
    /// `None` (the presets): the absolute tolerance only; the authors'
    /// scripts use `Some(0.01)`. In `[0, 1)`.
    pub relative_tolerance: Option<f64>,
    /// Cut-off of a first-order low-pass on the rate `Ḟ`, Hz; `None`
    /// reproduces the paper (plain backward difference, which amplifies
    /// tick-to-tick noise about 1 + 2K/Ts ≈ 16 times).
    pub rate_filter_hz: Option<f64>,
    /// Relative Jacobian error `je` of eq. (45) (0: none), for §7.4.
    pub jacobian_error: f64,
    /// Which `S` of eq. (45) the Jacobian error uses, rows 4–6 being
    /// illegible in the print: 0 asmc's (the presets), 1 and 2 the print
    /// read two ways, 3 and above drawn at random
    /// ([`signs`](crate::jacobian_error::signs)).
    pub jacobian_error_signs: u32,
    /// A floor on the weight of an active lateral-force row from the
    /// reaching condition (15), not in the paper (`None` in
    /// [`Config::paper`], 1.5 in [`Config::sawyer`]): while the row is active it yields at least at
    /// `margin · ḋ + φ / (k T)` — `ḋ` the tool's speed into the obstacle
    /// along the row (from `Jn q̇`), the second term the speed that brings
    /// `φ` back to 0 within about `T` (`reaching_time`) on a contact of
    /// stiffness `k` (`reaching_stiffness`) — so its `W̄` is at least that
    /// speed over `u⁺`; see [`reaching_floor`](crate::gains::reaching_floor).
    /// The adaptive weight itself still follows (22). `Some(margin)`,
    /// `margin ≥ 1`.
    pub reaching_floor: Option<f64>,
    /// The lateral contact stiffness the reaching floor assumes, N/m (> 0):
    /// a stiffer obstacle than assumed is yielded to faster than `T` says,
    /// a softer one more slowly.
    pub reaching_stiffness: f64,
    /// `T` of the reaching floor, s (> 0): how fast a violation `φ > 0` is
    /// taken back. Several ticks, not one: a loop with latency overshoots a
    /// dead-beat yield and bounces the tool off the obstacle.
    pub reaching_time: f64,
    /// The approach phase.
    pub approach: Approach,
    /// Safety stops.
    pub safety: Safety,
}

/// The leak `λ` of the equality rows' weights (z, α, β) in
/// [`Config::sawyer`] ([`Config::with_leak`]), 1/s: with the paper's `μ = 0.02` the adaptation moves a
/// weight by at most `μ/λ = 0.5` from its initial value, so `W̄z ≤ 0.83`,
/// below its cap of 1.0 (which stays as a safety net); the leak's time
/// constant `1/λ = 25 s` is long against the adaptation's own seconds. From
/// the map of `docs/gain-drift.md` (72 runs of 2400 s): with it `W̄z`
/// settles (second-half trend within ±5 %) in 21 of 24 loops (0–20 ms of
/// latency, two servo bandwidths, 0–0.2 N of noise; the others at 0.2 N),
/// where the paper's law runs away or collapses in all but the fastest. On
/// the Sawyer's loop with 0.05 N of noise: `W̄z` 0.33, Fz error 1.96 N RMS.
/// A loop of 10 ms or more does better with 0.1 there.
pub const SAWYER_LEAK: f64 = 0.04;

/// The per-axis factors by which the authors' public robot code for this
/// controller multiplies level 1 inside `A₁`, rows z, α, β, x, y: about 2
/// for z, 15 for α and β, 4 for x and y (as read from that code; the
/// project's transcription of the paper, `EQUATIONS.md`, "Measured in a
/// simulation prototype"). In these units the printed `W̄α = W̄β = 16`
/// move a row as `16/15 ≈ 1.07` does in eq. (34)'s, and `W̄z = 0.33` as
/// `0.165` ([`Config::level1_scale`], [`Config::authors`]).
pub const AUTHORS_LEVEL1_SCALE: [f64; LEVEL1_ROWS] = [2.0, 15.0, 15.0, 4.0, 4.0];

/// The presets by name, the default first: what [`Config::preset`] takes
/// (and the Python bindings, the C ABI and the scenarios' `config.preset`).
pub const PRESETS: [&str; 3] = ["sawyer", "paper", "authors"];

impl Config<7> {
    /// §6.1 as printed, with the Sawyer's home posture `q0`. The printed
    /// orientation weights `W̄eq,α = W̄eq,β = 16` command ±6.4 rad/s²
    /// bang-bang and rock the tool off the surface in simulation; use
    /// [`Config::sawyer`] to run, or [`Config::authors`] for the same
    /// weights in the units of the authors' code.
    pub fn paper() -> Self {
        let asg = GainMode::Adaptive {
            mu: 0.02,
            window: 1,
            leak: 0.0,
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
            level1_scale: [1.0; LEVEL1_ROWS],
            gain_modes: [asg; LEVEL1_ROWS],
            max_weights: [None; LEVEL1_ROWS],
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
            relative_tolerance: None,
            rate_filter_hz: None,
            jacobian_error: 0.0,
            jacobian_error_signs: 0,
            reaching_floor: None,
            reaching_stiffness: 2000.0,
            reaching_time: 0.1,
            approach: Approach {
                enabled: true,
                speed: 0.005,
                switch_force: -15.0,
                gain: 10.0,
                lost_force: -1.0,
                lost_ticks: 10,
            },
            safety: Safety::default_stops(),
        }
    }

    /// The paper's values with orientation weights `W̄α = W̄β = 0.3`, the
    /// values that hold the force in simulation (mean −14.8 N, 1.3 N RMS
    /// error in the prototype) — the start for a real robot too. Why 16
    /// fails: the authors' robot code multiplies level 1 by per-axis factors
    /// inside `A₁` (about 15 for α, β), so its printed weights correspond to
    /// ours divided by those factors (16/15 ≈ 1.1); [`Config::authors`]
    /// runs them in those units (`docs/authors-units.md`).
    ///
    /// Its equality rows' weights (z, α, β) leak back toward their
    /// initial values at [`SAWYER_LEAK`] ([`Config::with_leak`]): on a
    /// loop with latency and sensor noise the paper's law drifts `W̄z` up
    /// to its cap, or collapses it (`docs/gain-drift.md`).
    ///
    /// It bounds `W̄z` at 1.0 ([`Config::max_weights`]), a safety net the
    /// leak keeps it below, and turns on the
    /// [reaching floor](Config::reaching_floor) with
    /// margin 1.5, the library's addition that keeps the lateral force
    /// bound `|Fx| ≤ Fx,max`, `|Fy| ≤ Fy,max` (within the chattering band)
    /// while the tool rides over obstacles: the paper's law (22) alone,
    /// from its `W̄in = 0.069`, lets 30–50 N through in simulation
    /// (`docs/lateral-force-bound.md`). Set `reaching_floor = None` for the
    /// paper's law.
    ///
    /// ```
    /// use asmc_core::asmc::Config;
    /// let c = Config::sawyer();
    /// assert_eq!(c.reaching_floor, Some(1.5));
    /// assert_eq!(Config::paper().reaching_floor, None);
    /// // The leak on z, α, β; none in the paper's law.
    /// use asmc_core::gains::GainMode;
    /// assert!(matches!(c.gain_modes[0], GainMode::Adaptive { leak, .. } if leak > 0.0));
    /// assert!(matches!(Config::paper().gain_modes[0], GainMode::Adaptive { leak: 0.0, .. }));
    /// ```
    pub fn sawyer() -> Self {
        let mut c = Self::paper();
        c.weights[1] = 0.3;
        c.weights[2] = 0.3;
        c.reaching_floor = Some(1.5);
        c.max_weights[0] = Some(1.0);
        c.with_leak(SAWYER_LEAK)
    }

    /// §6.1 as printed, in the units of the authors' robot code: the
    /// printed weights (`W̄z = 0.33`, `W̄α = W̄β = 16`, `W̄x = W̄y = 0.069`)
    /// with level 1's rows of `A₁` multiplied by [`AUTHORS_LEVEL1_SCALE`]
    /// ([`Config::level1_scale`]). Everything else is [`Config::paper`]'s:
    /// laws (21)–(22) as printed (no leak, no cap, no reaching floor).
    /// `docs/results.md` measures it against [`Config::sawyer`].
    ///
    /// ```
    /// use asmc_core::asmc::{AUTHORS_LEVEL1_SCALE, Config};
    /// let c = Config::authors();
    /// assert_eq!(c.weights, Config::paper().weights);
    /// assert_eq!(c.level1_scale, AUTHORS_LEVEL1_SCALE);
    /// // The printed W̄α = 16 moves the tilt as 16/15 does in eq. (34)'s units.
    /// assert!((c.weights[1] / c.level1_scale[1] - 1.0667).abs() < 1e-3);
    /// assert!(c.validate().is_ok());
    /// ```
    pub fn authors() -> Self {
        Self {
            level1_scale: AUTHORS_LEVEL1_SCALE,
            ..Self::paper()
        }
    }

    /// A preset by its name in [`PRESETS`]; `None` for another name.
    ///
    /// ```
    /// use asmc_core::asmc::{Config, PRESETS};
    /// assert_eq!(Config::preset("sawyer"), Some(Config::sawyer()));
    /// assert!(PRESETS.iter().all(|p| Config::preset(p).is_some()));
    /// assert_eq!(Config::preset("ideal"), None);
    /// ```
    pub fn preset(name: &str) -> Option<Self> {
        match name {
            "sawyer" => Some(Self::sawyer()),
            "paper" => Some(Self::paper()),
            "authors" => Some(Self::authors()),
            _ => None,
        }
    }
}

impl<const N: usize> Config<N> {
    /// [`Config::sawyer`] with its equality rows' weights (z, α, β) leaking
    /// back toward their initial values at `leak` (1/s;
    /// [`SAWYER_LEAK`] is the map's choice): law (21) with the
    /// σ-modification ([`gains`](crate::gains)), the law that settles on a
    /// loop with latency and sensor noise, where the paper's law drifts
    /// `W̄z` up to its cap or collapses it (`docs/gain-drift.md`).
    ///
    /// ```
    /// use asmc_core::asmc::{Config, SAWYER_LEAK};
    /// use asmc_core::gains::GainMode;
    /// let c = Config::sawyer().with_leak(0.1); // a loop of 10 ms or more
    /// assert!(matches!(c.gain_modes[0], GainMode::Adaptive { leak, .. } if leak == 0.1));
    /// assert_eq!(Config::sawyer().with_leak(SAWYER_LEAK).gain_modes, Config::sawyer().gain_modes);
    /// assert!(matches!(c.gain_modes[3], GainMode::Adaptive { leak: 0.0, .. })); // x, y: (22) as printed
    /// assert!(c.validate().is_ok());
    /// ```
    pub fn with_leak(mut self, leak: f64) -> Self {
        for mode in &mut self.gain_modes[..3] {
            if let GainMode::Adaptive { leak: l, .. } = mode {
                *l = leak;
            }
        }
        self
    }

    /// The same parameters for an arm of `M` joints: only level 3's home
    /// posture (38) depends on the joint count, so it is given anew.
    ///
    /// ```
    /// use asmc_core::asmc::{Config, Posture};
    /// use nalgebra::SVector;
    ///
    /// // A 6-joint arm (a UR5e's home, rad) with the Sawyer's defaults.
    /// let home = SVector::from([0.0, -1.571, 1.571, -1.571, -1.571, 0.0]);
    /// let s = Config::sawyer();
    /// let ur = s.with_posture(Posture { q0: home, ..s.posture.resized() });
    /// assert_eq!(ur.u_plus, s.u_plus);
    /// assert!(ur.validate().is_ok());
    /// ```
    pub fn with_posture<const M: usize>(self, posture: Posture<M>) -> Config<M> {
        Config {
            ts: self.ts,
            targets: self.targets,
            u_plus: self.u_plus,
            weights: self.weights,
            level1_scale: self.level1_scale,
            gain_modes: self.gain_modes,
            max_weights: self.max_weights,
            tracking: self.tracking,
            posture,
            tolerance: self.tolerance,
            relative_tolerance: self.relative_tolerance,
            rate_filter_hz: self.rate_filter_hz,
            jacobian_error: self.jacobian_error,
            jacobian_error_signs: self.jacobian_error_signs,
            reaching_floor: self.reaching_floor,
            reaching_stiffness: self.reaching_stiffness,
            reaching_time: self.reaching_time,
            approach: self.approach,
            safety: self.safety,
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), ConfigError> {
        crate::tick::check_period(self.ts)?;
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
            check(
                k.is_finite() && (0.0..=MAX_RATE_CONSTANT).contains(&k),
                "targets.k",
                "in [0, 100] s (constraints::MAX_RATE_CONSTANT)",
                k,
            )?;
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
                GainError::Leak(v) => ConfigError {
                    field: "gain_modes.leak",
                    expected: "finite and >= 0",
                    value: v,
                },
            })?;
            if let GainMode::Adaptive { mu, leak, .. } = self.gain_modes[i] {
                // Per tick, (21) moves a weight by Ts μ and the leak takes
                // Ts λ of its distance to W̄(0): beyond 1 a tick the leak
                // overshoots W̄(0) (and diverges past 2), and a weight grown
                // by more than 1 a tick overflows to ∞ within a run (found
                // by fuzzing: μ = λ = 1e300 gave an infinite W̄x on an
                // accepted tick).
                check(
                    self.ts * mu <= 1.0,
                    "gain_modes.mu",
                    "<= 1 / ts (a weight moves by at most 1 a tick)",
                    mu,
                )?;
                check(
                    self.ts * leak <= 1.0,
                    "gain_modes.leak",
                    "<= 1 / ts (the leak takes at most the whole distance to the initial weight a tick)",
                    leak,
                )?;
            }
        }
        for &w in &self.weights {
            // The effective gain W̄ u⁺, each factor valid by now (found by
            // fuzzing: W̄x = u⁺ = 1e300).
            check(
                (w * self.u_plus).is_finite(),
                "u_plus",
                "finite times every weight (W̄ u⁺ finite)",
                self.u_plus,
            )?;
        }
        for &c in &self.level1_scale {
            positive("level1_scale", c)?;
        }
        for (i, max) in self.max_weights.iter().enumerate() {
            if let Some(m) = *max {
                check(
                    m.is_finite() && m >= self.weights[i],
                    "max_weights",
                    "finite and >= the initial weight of its row",
                    m,
                )?;
            }
        }
        let tr = &self.tracking;
        non_negative("tracking.kv", tr.kv)?;
        non_negative("tracking.kp", tr.kp)?;
        non_negative("tracking.u_plus", tr.u_plus)?;
        positive("tracking.max_position_error", tr.max_position_error)?;
        positive("tracking.max_angle_error", tr.max_angle_error)?;
        self.posture.validate()?;
        positive("tolerance", self.tolerance)?;
        if let Some(r) = self.relative_tolerance {
            check(
                r.is_finite() && (0.0..1.0).contains(&r),
                "relative_tolerance",
                "finite and in [0, 1)",
                r,
            )?;
        }
        if let Some(hz) = self.rate_filter_hz {
            positive("rate_filter_hz", hz)?;
        }
        positive("reaching_stiffness", self.reaching_stiffness)?;
        positive("reaching_time", self.reaching_time)?;
        if let Some(margin) = self.reaching_floor {
            check(
                margin.is_finite() && margin >= 1.0,
                "reaching_floor",
                "finite and >= 1",
                margin,
            )?;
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
        check(
            a.lost_force.is_finite() && a.lost_force <= 0.0 && a.lost_force > a.switch_force,
            "approach.lost_force",
            "finite, <= 0 and above approach.switch_force",
            a.lost_force,
        )?;
        self.safety.validate(t.fz_ref)?;
        Ok(())
    }
}

pub(crate) fn kind(row: usize) -> ConstraintKind {
    if row < 3 {
        ConstraintKind::Equality
    } else {
        ConstraintKind::Inequality
    }
}
