//! Adaptive switching gains, eqs. (21)–(22), with the relaxed crossing
//! window of §3.6.2.
//!
//! As in the paper's pseudo-code (lines 9–10), what adapts is the weight
//! `W̄ᵢᵢ` of each constraint, with the switching gain `u⁺` fixed; the
//! effective gain of the constraint is `W̄ᵢᵢ u⁺` (Fig. 3 plots
//! `u⁺ₓ = W̄in,x u⁺`). One tick adds `± Ts μ` to the weight, so it moves at
//! most `μ` per second.
//!
//! **Window.** With a window of `w` ticks (`w = 1` is the paper's rule),
//! §3.6.2's relaxed rule: the system gets `w` ticks to cross before a
//! violation counts as not crossed, and each crossing counts once:
//!
//! - equality (21): the weight grows while `φ` has kept one sign over the
//!   last `w + 1` samples (the surface `φ = 0` was not reached within `w`
//!   ticks), shrinks once at the tick where the sign changes (crossed), and
//!   holds otherwise (including `φ = 0`);
//! - inequality (22): it grows while the constraint has been violated
//!   (`φ > 0`) over the last `w + 1` samples, shrinks once at the tick where
//!   `φ < 0` follows a violation (the boundary was crossed back), and holds
//!   otherwise (inactive, or within the `w` ticks it has to cross).
//!
//! (Until this version a crossing shrank the weight on each of the `w`
//! ticks after it while growth needed `w + 1` violated ticks, so a wider
//! window biased the weight downwards: from 1.15 with `w = 3` it fell to
//! 0.60 in 600 s of the §6.2 scene. The paper evaluates "whether the
//! boundary has been successfully crossed or not" over the window: one
//! decision per crossing.)
//!
//! **Leak.** With a leakage `λ > 0` (not in the paper) each tick also pulls
//! the weight back toward its initial value `W̄(0)`:
//!
//! ```text
//! W̄(k) = | W̄(k−1) + Ts μ d(k) − Ts λ (W̄(k−1) − W̄(0)) |
//! ```
//!
//! with `d(k) ∈ {−1, 0, +1}` the window's decision above. This is the
//! σ-modification of robust adaptive control (Ioannou & Kokotović,
//! *Automatica* 20(5), 1984; Ioannou & Sun, *Robust Adaptive Control*,
//! 1996, §8.5), the standard cure for parameter drift: an adaptive law
//! whose grow and shrink decisions balance at any gain (as (21)'s do on a
//! loop whose latency makes the chattering's period about four ticks, the
//! drift of `docs/gain-drift.md`) wanders without bound; with the leak it
//! settles where the mean decision balances the pull, `W̄ = W̄(0) + (μ/λ)
//! E[d]`, and never leaves `W̄(0) ± μ/λ` once inside it (for `λ Ts ≤ 1`).
//! So `μ/λ` is the most the adaptation can move the weight, a bound the
//! designer picks below [`max_weights`](crate::asmc::Config::max_weights).
//!
//! For `w = 1` these are exactly `sign(φ(k)) sign(φ(k−1))` and
//! `fASG(φ(k), φ(k−1))`. (The pseudo-code's line 10 reads
//! `fASG(φin, φeq,prev)`; it must be `φin,prev`, as here: see the errata.)

use core::fmt;

/// Longest crossing window, in ticks.
pub const MAX_WINDOW: usize = 8;

/// Which switching law a constraint follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConstraintKind {
    /// `φ = 0`, conventional SMC; adapts by eq. (21).
    Equality,
    /// `φ ≤ 0`, the paper's non-conventional SMC; adapts by eq. (22).
    Inequality,
}

/// How the weight of a constraint evolves.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields, tag = "mode", rename_all = "snake_case")
)]
pub enum GainMode {
    /// Fixed switching gain (FSG): the weight never changes.
    Fixed,
    /// Adaptive switching gain (ASG) with adaptation rate `mu` (weight units
    /// per second, ≥ 0) and a crossing window of `window` ticks
    /// (1 ..= [`MAX_WINDOW`]; 1 is the paper's rule).
    Adaptive {
        /// `μ` of eqs. (21)–(22), 1/s.
        #[cfg_attr(feature = "serde", serde(default = "default_mu"))]
        mu: f64,
        /// Ticks over which a crossing counts (§3.6.2).
        #[cfg_attr(feature = "serde", serde(default = "default_window"))]
        window: usize,
        /// Leakage `λ` toward the initial weight, 1/s (≥ 0; 0 is the
        /// paper's law): the σ-modification of robust adaptive control,
        /// see [the module docs](self).
        #[cfg_attr(feature = "serde", serde(default))]
        leak: f64,
    },
}

/// The paper's `μ` (§6.1), where a config leaves it out.
#[cfg(feature = "serde")]
fn default_mu() -> f64 {
    0.02
}

/// The paper's rule, one tick, where a config leaves the window out.
#[cfg(feature = "serde")]
fn default_window() -> usize {
    1
}

/// Why a gain could not be built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GainError {
    /// The initial weight is negative or not finite.
    Weight(f64),
    /// `μ` is negative or not finite.
    Mu(f64),
    /// The window is 0 or above [`MAX_WINDOW`].
    Window(usize),
    /// The leakage `λ` is negative or not finite.
    Leak(f64),
}

impl fmt::Display for GainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Weight(w) => write!(f, "weight must be finite and >= 0, not {w}"),
            Self::Mu(m) => write!(f, "adaptation rate mu must be finite and >= 0, not {m}"),
            Self::Window(w) => write!(f, "window must be 1..={MAX_WINDOW} ticks, not {w}"),
            Self::Leak(l) => write!(f, "leak must be finite and >= 0, not {l}"),
        }
    }
}

impl core::error::Error for GainError {}

/// The weight `W̄ᵢᵢ` of one constraint and the history its adaptation needs.
///
/// ```
/// use asmc_core::gains::{AdaptiveWeight, ConstraintKind, GainMode};
/// let mode = GainMode::Adaptive { mu: 0.02, window: 1, leak: 0.0 };
/// let mut w = AdaptiveWeight::new(ConstraintKind::Inequality, 0.069, mode).unwrap();
/// w.update(1.0, 0.02); // first sample: no history, holds
/// w.update(1.0, 0.02); // still violated: grows by Ts μ
/// assert!((w.weight() - (0.069 + 0.02 * 0.02)).abs() < 1e-15);
/// w.update(-1.0, 0.02); // crossed back: shrinks
/// assert!((w.weight() - 0.069).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveWeight {
    kind: ConstraintKind,
    mode: GainMode,
    /// `W̄(0)`, where the leak pulls back to.
    initial: f64,
    weight: f64,
    /// The last `len` values of `φ`, newest at `history[0]`.
    history: [f64; MAX_WINDOW],
    len: usize,
}

impl AdaptiveWeight {
    /// A weight starting at `initial` (≥ 0).
    pub fn new(kind: ConstraintKind, initial: f64, mode: GainMode) -> Result<Self, GainError> {
        if !(initial.is_finite() && initial >= 0.0) {
            return Err(GainError::Weight(initial));
        }
        if let GainMode::Adaptive { mu, window, leak } = mode {
            if !(mu.is_finite() && mu >= 0.0) {
                return Err(GainError::Mu(mu));
            }
            if window == 0 || window > MAX_WINDOW {
                return Err(GainError::Window(window));
            }
            if !(leak.is_finite() && leak >= 0.0) {
                return Err(GainError::Leak(leak));
            }
        }
        Ok(Self {
            kind,
            mode,
            initial,
            weight: initial,
            history: [0.0; MAX_WINDOW],
            len: 0,
        })
    }

    /// The current weight `W̄ᵢᵢ`.
    pub fn weight(&self) -> f64 {
        self.weight
    }

    /// The law this weight follows.
    pub fn kind(&self) -> ConstraintKind {
        self.kind
    }

    /// The adaptation mode.
    pub fn mode(&self) -> GainMode {
        self.mode
    }

    /// Bound the weight from above: `W̄ ← min(W̄, max)` (not in the paper;
    /// [`Config::max_weights`](crate::asmc::Config::max_weights)).
    ///
    /// ```
    /// use asmc_core::gains::{AdaptiveWeight, ConstraintKind, GainMode};
    /// let mut w = AdaptiveWeight::new(ConstraintKind::Equality, 0.9, GainMode::Fixed).unwrap();
    /// w.cap(0.5);
    /// assert_eq!(w.weight(), 0.5);
    /// w.cap(2.0);
    /// assert_eq!(w.weight(), 0.5);
    /// ```
    pub fn cap(&mut self, max: f64) {
        self.weight = self.weight.min(max);
    }

    /// Forget the history (e.g. when the controller re-enters contact); the
    /// weight is kept.
    pub fn reset_history(&mut self) {
        self.len = 0;
    }

    /// One tick of eq. (21) or (22) with the new constraint value `phi` and
    /// period `ts` (s); returns the new weight. Non-finite `phi` holds the
    /// weight and is not remembered.
    pub fn update(&mut self, phi: f64, ts: f64) -> f64 {
        if !phi.is_finite() {
            return self.weight;
        }
        if let GainMode::Adaptive { mu, window, leak } = self.mode {
            let step = self.direction(phi, window);
            let pull = ts * leak * (self.weight - self.initial);
            self.weight = libm::fabs(self.weight + ts * mu * step - pull);
            // Remember φ (newest first), keeping `window` samples.
            let keep = window.min(MAX_WINDOW);
            let n = self.len.min(keep.saturating_sub(1));
            for i in (0..n).rev() {
                self.history[i + 1] = self.history[i];
            }
            self.history[0] = phi;
            self.len = (n + 1).min(keep);
        }
        self.weight
    }

    /// `+1` grow, `−1` shrink, `0` hold, from `phi` and the last `window`
    /// samples.
    fn direction(&self, phi: f64, window: usize) -> f64 {
        let past = &self.history[..self.len.min(window)];
        if past.is_empty() {
            return 0.0;
        }
        match self.kind {
            ConstraintKind::Equality => {
                let s = sign(phi);
                if s == 0.0 || past.iter().any(|&p| sign(p) == 0.0) {
                    0.0
                } else if past.len() == window && past.iter().all(|&p| sign(p) == s) {
                    1.0
                } else if sign(past[0]) == -s {
                    -1.0 // crossed now: counted once
                } else {
                    0.0 // crossed earlier, or not enough history yet to call it
                }
            }
            ConstraintKind::Inequality => {
                if phi > 0.0 && past.len() == window && past.iter().all(|&p| p > 0.0) {
                    1.0
                } else if phi < 0.0 && past[0] > 0.0 {
                    -1.0 // crossed back now: counted once
                } else {
                    0.0
                }
            }
        }
    }
}

/// The smallest weight `W̄` that keeps an active inequality row reaching,
/// from condition (15): with the wrench restoring (`|F| = Ks d` for a
/// penetration `d` into an obstacle at rest), `φ = σ + K σ̇` of an active
/// row moves as `φ̇ = Ks (ḋ − W̄ u⁺)` under (14), so it falls only while
/// `W̄ u⁺ > ḋ`, the penetration speed: `Lfφ / Ks = ḋ`. Returns
/// `margin · ḋ / u⁺` (0 when the tool moves away or `u⁺ = 0`); `margin > 1`
/// leaves room for what `ḋ` misses (an obstacle moving in, latency).
///
/// ```
/// use asmc_core::gains::reaching_floor;
/// // 50 mm/s into the obstacle with u⁺ = 0.06: W̄ ≥ 1.25 (the paper's 0.069 yields 18× too slowly).
/// assert!((reaching_floor(1.5, 0.05, 0.06) - 1.25).abs() < 1e-12);
/// ```
pub fn reaching_floor(margin: f64, penetration_speed: f64, u_plus: f64) -> f64 {
    if u_plus > 0.0 && penetration_speed > 0.0 {
        margin * penetration_speed / u_plus
    } else {
        0.0
    }
}

/// `sign(x)`: −1, 0 or +1.
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// `pos(x)`: 1 if `x > 0`, else 0.
pub fn pos(x: f64) -> f64 {
    if x > 0.0 { 1.0 } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TS: f64 = 0.02;

    fn adaptive(kind: ConstraintKind, window: usize) -> AdaptiveWeight {
        AdaptiveWeight::new(
            kind,
            1.0,
            GainMode::Adaptive {
                mu: 1.0,
                window,
                leak: 0.0,
            },
        )
        .unwrap()
    }

    /// Eq. (21) with w = 1 is |W + Ts μ sign(φ(k)) sign(φ(k−1))|.
    #[test]
    fn equality_rule_is_eq_21() {
        let phis = [0.5, 0.4, -0.1, -0.2, 0.0, 0.3, 0.3, -0.3, 0.3];
        let mut w = adaptive(ConstraintKind::Equality, 1);
        let mut expect = 1.0f64;
        let mut prev: Option<f64> = None;
        for &phi in &phis {
            if let Some(p) = prev {
                expect = (expect + TS * sign(phi) * sign(p)).abs();
            }
            assert!((w.update(phi, TS) - expect).abs() < 1e-15, "φ = {phi}");
            prev = Some(phi);
        }
    }

    /// Eq. (22) with w = 1 is |W + Ts μ fASG(φ(k), φ(k−1))|.
    #[test]
    fn inequality_rule_is_eq_22() {
        let f_asg = |a: f64, b: f64| {
            if b > 0.0 && a > 0.0 {
                1.0
            } else if b > 0.0 && a < 0.0 {
                -1.0
            } else {
                0.0
            }
        };
        let phis = [-1.0, 0.5, 0.4, -0.1, -0.2, 0.3, 0.0, 0.3, -0.3];
        let mut w = adaptive(ConstraintKind::Inequality, 1);
        let mut expect = 1.0f64;
        let mut prev: Option<f64> = None;
        for &phi in &phis {
            if let Some(p) = prev {
                expect = (expect + TS * f_asg(phi, p)).abs();
            }
            assert!((w.update(phi, TS) - expect).abs() < 1e-15, "φ = {phi}");
            prev = Some(phi);
        }
    }

    #[test]
    fn a_wider_window_waits_before_growing_and_counts_each_crossing_once() {
        for kind in [ConstraintKind::Inequality, ConstraintKind::Equality] {
            let mut w = adaptive(kind, 3);
            // Three violated samples (one sign) are needed before it grows.
            for _ in 0..3 {
                assert_eq!(w.update(1.0, TS), 1.0, "{kind:?}");
            }
            assert!((w.update(1.0, TS) - (1.0 + TS)).abs() < 1e-15);
            // Back inside: one crossing, one step down …
            let before = w.weight();
            w.update(-1.0, TS);
            assert!((w.weight() - (before - TS)).abs() < 1e-12, "{kind:?}");
            // … and then it holds while the other side has not lasted w + 1 samples.
            let held = w.weight();
            w.update(-1.0, TS);
            w.update(-1.0, TS);
            assert_eq!(w.weight(), held, "{kind:?}");
        }
    }

    #[test]
    fn chattering_across_the_boundary_shrinks_once_per_crossing_whatever_the_window() {
        for window in [1, 2, 3] {
            let mut w = adaptive(ConstraintKind::Inequality, window);
            w.update(-1.0, TS);
            for _ in 0..10 {
                w.update(1.0, TS);
                w.update(-1.0, TS);
            }
            assert!(
                (w.weight() - (1.0 - 10.0 * TS)).abs() < 1e-12,
                "w = {window}: {}",
                w.weight()
            );
        }
    }

    fn leaky(initial: f64, mu: f64, leak: f64) -> AdaptiveWeight {
        let mode = GainMode::Adaptive {
            mu,
            window: 1,
            leak,
        };
        AdaptiveWeight::new(ConstraintKind::Equality, initial, mode).unwrap()
    }

    /// One tick of the leaky law, written out: `|W + Ts μ d − Ts λ (W − W0)|`.
    #[test]
    fn the_leak_pulls_toward_the_initial_weight_each_tick() {
        let (w0, mu, leak) = (0.33, 0.5, 0.2);
        let mut w = leaky(w0, mu, leak);
        let mut expect = w0;
        let mut prev: Option<f64> = None;
        for &phi in &[1.0, 1.0, 1.0, -1.0, 1.0, 1.0, 1.0, 1.0, -1.0, -1.0] {
            if let Some(p) = prev {
                let d = sign(phi) * sign(p);
                expect = (expect + TS * mu * d - TS * leak * (expect - w0)).abs();
            }
            assert!((w.update(phi, TS) - expect).abs() < 1e-15, "φ = {phi}");
            prev = Some(phi);
        }
    }

    /// Persistent growth: without the leak the weight grows without bound
    /// (μ per second); with it, it settles at W0 + μ/λ and never passes it.
    #[test]
    fn a_persistent_violation_settles_at_the_bound_mu_over_lambda() {
        let (w0, mu, leak) = (0.33, 0.02, 0.05);
        let (mut paper, mut leaking) = (leaky(w0, mu, 0.0), leaky(w0, mu, leak));
        for _ in 0..(2400.0 / TS) as usize {
            paper.update(1.0, TS);
            leaking.update(1.0, TS);
            assert!(leaking.weight() <= w0 + mu / leak + 1e-12);
        }
        let grown = w0 + (2400.0 - TS) * mu; // the first tick has no history: holds
        assert!((paper.weight() - grown).abs() < 1e-6, "{}", paper.weight());
        assert!(
            (leaking.weight() - (w0 + mu / leak)).abs() < 1e-3,
            "{}",
            leaking.weight()
        );
    }

    /// Grow and shrink balanced (a chattering of period four ticks, the
    /// drift's mechanism) with a slight excess of growth: the paper's law
    /// drifts off, the leaky one settles at W0 + (μ/λ) E[d] and stays inside
    /// W0 ± μ/λ whatever the sequence.
    #[test]
    fn balanced_decisions_drift_without_the_leak_and_settle_with_it() {
        let (w0, mu, leak) = (0.33, 0.02, 0.05);
        let (mut paper, mut leaking) = (leaky(w0, mu, 0.0), leaky(w0, mu, leak));
        // + + − − … with one extra + every 20 ticks: E[d] = (10 − 10 + 2) / 21 …
        let mut signs = Vec::new();
        for k in 0..21 {
            signs.push(if k == 20 || (k / 2) % 2 == 0 {
                1.0
            } else {
                -1.0
            });
        }
        let mut decisions = 0.0;
        let mut n = 0.0;
        let mut prev = signs[signs.len() - 1];
        for &s in &signs {
            decisions += s * prev;
            n += 1.0;
            prev = s;
        }
        let mean_d = decisions / n;
        assert!(mean_d > 0.0);
        let (mut half, mut end) = (0.0, 0.0);
        let ticks = (2400.0 / TS) as usize;
        for k in 0..ticks {
            let phi = signs[k % signs.len()];
            paper.update(phi, TS);
            leaking.update(phi, TS);
            assert!((leaking.weight() - w0).abs() <= mu / leak + 1e-12);
            if k == ticks / 2 {
                half = leaking.weight();
            }
        }
        end += leaking.weight();
        assert!(
            paper.weight() > w0 + 0.5 * 2400.0 * mu * mean_d,
            "{}",
            paper.weight()
        );
        let settled = w0 + mu / leak * mean_d;
        assert!((end - settled).abs() < 0.01, "{end} vs {settled}");
        assert!((end - half).abs() < 0.01 * end, "{half} → {end}");
    }

    /// The reaching condition (15) in weight units: an active row must
    /// outrun the tool's speed into the obstacle.
    #[test]
    fn the_reaching_floor_outruns_the_penetration_speed() {
        assert!((reaching_floor(1.5, 0.05, 0.06) - 1.5 * 0.05 / 0.06).abs() < 1e-15);
        assert_eq!(reaching_floor(1.5, -0.05, 0.06), 0.0); // moving away: no floor
        assert_eq!(reaching_floor(1.5, 0.05, 0.0), 0.0); // no switching gain to scale
    }

    #[test]
    fn fixed_gains_never_move_and_the_weight_stays_non_negative() {
        let mut f = AdaptiveWeight::new(ConstraintKind::Equality, 0.33, GainMode::Fixed).unwrap();
        for phi in [1.0, -1.0, 1.0, 1.0] {
            assert_eq!(f.update(phi, TS), 0.33);
        }
        let mut w = AdaptiveWeight::new(
            ConstraintKind::Equality,
            0.001,
            GainMode::Adaptive {
                mu: 1.0,
                window: 1,
                leak: 0.0,
            },
        )
        .unwrap();
        for phi in [1.0, -1.0, 1.0, -1.0] {
            assert!(w.update(phi, TS) >= 0.0);
        }
        assert!(w.update(f64::NAN, TS).is_finite());
    }

    #[test]
    fn bad_parameters_are_rejected() {
        let k = ConstraintKind::Equality;
        assert_eq!(
            AdaptiveWeight::new(k, -1.0, GainMode::Fixed),
            Err(GainError::Weight(-1.0))
        );
        assert!(AdaptiveWeight::new(k, f64::NAN, GainMode::Fixed).is_err());
        let bad_mu = GainMode::Adaptive {
            mu: -0.1,
            window: 1,
            leak: 0.0,
        };
        assert_eq!(
            AdaptiveWeight::new(k, 1.0, bad_mu),
            Err(GainError::Mu(-0.1))
        );
        let bad_window = GainMode::Adaptive {
            mu: 0.1,
            window: 0,
            leak: 0.0,
        };
        assert_eq!(
            AdaptiveWeight::new(k, 1.0, bad_window),
            Err(GainError::Window(0))
        );
        let bad_window = GainMode::Adaptive {
            mu: 0.1,
            window: MAX_WINDOW + 1,
            leak: 0.0,
        };
        assert!(AdaptiveWeight::new(k, 1.0, bad_window).is_err());
        let bad_leak = GainMode::Adaptive {
            mu: 0.1,
            window: 1,
            leak: f64::NAN,
        };
        assert!(matches!(
            AdaptiveWeight::new(k, 1.0, bad_leak),
            Err(GainError::Leak(_))
        ));
    }
}
