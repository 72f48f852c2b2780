//! Level 1: the contact constraints of eqs. (18)–(19) and (27)–(34).
//!
//! Rows, in this order everywhere (vectors of 5):
//!
//! | row | constraint | kind | σ |
//! |---|---|---|---|
//! | 0 | pressure | equality (27) | `Fz − Fz,ref` |
//! | 1 | tool perpendicular, about x | equality (28) | `Fα` |
//! | 2 | tool perpendicular, about y | equality (29) | `Fβ` |
//! | 3 | lateral force x | inequality (31) | `|Fx| − Fx,max` |
//! | 4 | lateral force y | inequality (32) | `|Fy| − Fy,max` |
//!
//! with rate terms `φ = σ + K σ̇` (18)–(19), `σ̇` from `Ḟ` (pseudo-code lines
//! 7–8: `σ̇in,x = sign(Fx) Ḟx`).
//!
//! **Sign.** `F` is the wrench of the environment on the tool (crate
//! conventions), so every contact stiffness is restoring, `∂F/∂x = −Ks`,
//! and the reaching law `φ̇ = −W̄ Ks sign(φ) u⁺` needs
//!
//! ```text
//! A₁ = −[Keq Heq; v2dm(pos φin) Kin Hin] Jn,   b₁ = −W̄ [sign φeq; pos φin] u⁺
//! ```
//!
//! — eq. (34) with `A₁` negated (the paper's (30)/(33) assume `+Ks`). With
//! too little force this accelerates the tool into the surface, turns a
//! tilted tool back and makes a tool pushed sideways past `Fx,max` yield
//! (tests below and in the controller).

use nalgebra::{SMatrix, SVector, Vector6};

use crate::gains::{pos, sign};
use crate::hierarchy::RowMask;

/// Rows of level 1.
pub const LEVEL1_ROWS: usize = 5;

/// Wrench components (indices into `F = [Fx Fy Fz Fα Fβ Fγ]`) of the level-1
/// rows, in row order.
pub const LEVEL1_WRENCH_AXES: [usize; LEVEL1_ROWS] = [2, 3, 4, 0, 1];

/// The largest rate constant `K` of `φ = σ + K σ̇`, s: 100 times the
/// longest control period (1 s, `tick::MAX_PERIOD`), far beyond any
/// contact task (the paper's is 0.15 s). It keeps `K σ̇` finite
/// for every reading the safety limits let through, even at the shortest
/// period (found by fuzzing: `K = 1.4e306` turned a finite `σ̇z` into
/// `φz = −∞` on an accepted tick).
pub const MAX_RATE_CONSTANT: f64 = 100.0;

/// The parameters of the level-1 constraints.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct ContactTargets {
    /// `Fz,ref`, N (negative: pressing, see the crate's wrench convention).
    pub fz_ref: f64,
    /// `Fx,max`, N (> 0).
    pub fx_max: f64,
    /// `Fy,max`, N (> 0).
    pub fy_max: f64,
    /// `K` of `φ = σ + K σ̇` for each row, s, in [0, [`MAX_RATE_CONSTANT`]].
    pub k: [f64; LEVEL1_ROWS],
}

/// `σ` and `φ` of the five rows for one tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstraintValues {
    /// `σ`, eqs. (27)–(32) (N, N·m).
    pub sigma: SVector<f64, LEVEL1_ROWS>,
    /// `φ = σ + K σ̇`, eqs. (18)–(19).
    pub phi: SVector<f64, LEVEL1_ROWS>,
}

impl ConstraintValues {
    /// Rows taking part this tick: the equalities always, an inequality while
    /// it is violated (`φ > 0`), eq. (14).
    pub fn active(&self) -> RowMask {
        RowMask::ALL
            .with(3, self.phi[3] > 0.0)
            .with(4, self.phi[4] > 0.0)
    }
}

/// `σ` and `φ` from the wrench `f` and its rate `f_dot` (tool frame,
/// N and N·m, per second for the rate): pseudo-code lines 7–8.
pub fn constraint_values(
    f: &Vector6<f64>,
    f_dot: &Vector6<f64>,
    t: &ContactTargets,
) -> ConstraintValues {
    let sigma = SVector::<f64, LEVEL1_ROWS>::from([
        f[2] - t.fz_ref,
        f[3],
        f[4],
        libm::fabs(f[0]) - t.fx_max,
        libm::fabs(f[1]) - t.fy_max,
    ]);
    let sigma_dot = SVector::<f64, LEVEL1_ROWS>::from([
        f_dot[2],
        f_dot[3],
        f_dot[4],
        sign(f[0]) * f_dot[0],
        sign(f[1]) * f_dot[1],
    ]);
    let phi = SVector::from_fn(|i, _| sigma[i] + t.k[i] * sigma_dot[i]);
    ConstraintValues { sigma, phi }
}

/// `A₁ q̈ = b₁` of eq. (34) with the sign of this crate's wrench convention
/// (module docs). `weights` are `W̄` per row, `u_plus` the switching gain;
/// inactive inequality rows are zero and masked out.
pub fn level1_task<const N: usize>(
    jn: &SMatrix<f64, 6, N>,
    f: &Vector6<f64>,
    values: &ConstraintValues,
    t: &ContactTargets,
    weights: &SVector<f64, LEVEL1_ROWS>,
    u_plus: f64,
) -> (
    SMatrix<f64, LEVEL1_ROWS, N>,
    SVector<f64, LEVEL1_ROWS>,
    RowMask,
) {
    let mask = values.active();
    let mut a = SMatrix::<f64, LEVEL1_ROWS, N>::zeros();
    let mut b = SVector::<f64, LEVEL1_ROWS>::zeros();
    for (row, &axis) in LEVEL1_WRENCH_AXES.iter().enumerate() {
        if !mask.contains(row) {
            continue;
        }
        // H row: e_axis, times sign(F) for the inequalities (33).
        let (h, switch) = if row < 3 {
            (1.0, sign(values.phi[row]))
        } else {
            (sign(f[axis]), pos(values.phi[row]))
        };
        a.row_mut(row).copy_from(&(jn.row(axis) * (-t.k[row] * h)));
        b[row] = -weights[row] * switch * u_plus;
    }
    (a, b, mask)
}

/// The chattering band of eq. (20) for one row, `Δφ = Ts u⁺ W̄ Ks` (N or
/// N·m), given the contact stiffness `Ks` along that row.
pub fn chattering_band(ts: f64, u_plus: f64, weight: f64, stiffness: f64) -> f64 {
    ts * u_plus * weight * stiffness
}

#[cfg(test)]
mod tests {
    use super::*;

    fn targets() -> ContactTargets {
        ContactTargets {
            fz_ref: -15.0,
            fx_max: 20.0,
            fy_max: 20.0,
            k: [0.15; 5],
        }
    }

    /// A tool whose joints map one-to-one onto tool-frame motion (Jn = I):
    /// the level-1 rows then say directly which way the tool is driven.
    fn solve_level1(f: Vector6<f64>) -> Vector6<f64> {
        let jn = SMatrix::<f64, 6, 6>::identity();
        let t = targets();
        let v = constraint_values(&f, &Vector6::zeros(), &t);
        let (a, b, mask) = level1_task(&jn, &f, &v, &t, &SVector::from_element(1.0), 0.06);
        let mut h = crate::Hierarchy::<6>::new(1e-9).unwrap();
        h.add_task(&a, &b, mask).unwrap();
        h.solution()
    }

    #[test]
    fn too_little_force_drives_the_tool_into_the_surface() {
        // Environment on tool: −5 N along z means pressing with only 5 N.
        let acc = solve_level1(Vector6::new(0.0, 0.0, -5.0, 0.0, 0.0, 0.0));
        assert!(acc[2] > 0.0, "tool z acceleration {acc:?}");
        let acc = solve_level1(Vector6::new(0.0, 0.0, -25.0, 0.0, 0.0, 0.0));
        assert!(acc[2] < 0.0, "too much force must back off: {acc:?}");
    }

    #[test]
    fn a_tilt_torque_turns_the_tool_with_it() {
        // A restoring torque Fα > 0 means the tool is tilted −x: turn +x.
        let acc = solve_level1(Vector6::new(0.0, 0.0, -15.0, 0.3, -0.2, 0.0));
        assert!(acc[3] > 0.0 && acc[4] < 0.0, "{acc:?}");
    }

    #[test]
    fn past_the_lateral_limit_the_tool_yields_and_below_it_the_row_is_off() {
        let acc = solve_level1(Vector6::new(25.0, -30.0, -15.0, 0.0, 0.0, 0.0));
        assert!(
            acc[0] > 0.0 && acc[1] < 0.0,
            "must move with the push: {acc:?}"
        );
        let t = targets();
        let f = Vector6::new(5.0, -3.0, -15.0, 0.0, 0.0, 0.0);
        let v = constraint_values(&f, &Vector6::zeros(), &t);
        assert!(!v.active().contains(3) && !v.active().contains(4));
        assert!(v.active().contains(0) && v.active().contains(2));
    }

    #[test]
    fn rate_terms_follow_lines_7_and_8() {
        let t = targets();
        let f = Vector6::new(-21.0, 2.0, -14.0, 0.1, -0.1, 0.0);
        let fd = Vector6::new(10.0, -4.0, 3.0, 1.0, 2.0, 0.0);
        let v = constraint_values(&f, &fd, &t);
        let expect = [
            -14.0 + 15.0 + 0.15 * 3.0,
            0.1 + 0.15,
            -0.1 + 0.3,
            21.0 - 20.0 - 0.15 * 10.0,
            2.0 - 20.0 - 0.6,
        ];
        for (i, e) in expect.iter().enumerate() {
            assert!((v.phi[i] - e).abs() < 1e-12, "row {i}: {} vs {e}", v.phi[i]);
        }
        assert!((v.sigma[3] - 1.0).abs() < 1e-12);
        // Band (20): 0.02 · 0.06 · 0.33 · 8600 ≈ 3.4 N.
        assert!((chattering_band(0.02, 0.06, 0.33, 8600.0) - 3.4056).abs() < 1e-9);
    }
}
