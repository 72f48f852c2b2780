//! Level 2, path tracking (37): bounded pose errors and the target `b₂`
//! (the reference's derivatives come with the reference, in `crate::tick`).

use nalgebra::Vector6;

use super::config::Tracking;
use crate::gains::sign;

/// Scale the position error down to `max_pos` and clamp each angle error
/// to `±max_angle`.
pub(crate) fn bound_error(e: &mut Vector6<f64>, max_pos: f64, max_angle: f64) {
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

/// `b₂` of eq. (37): `p̈ref + KT,v ė + KT,p e + sign(ė + KT,p KT,v⁻¹ e) u⁺T`
/// (with `KT,v = 0` the switching surface is `e`).
pub(crate) fn tracking_target(
    tr: &Tracking,
    e: &Vector6<f64>,
    e_dot: &Vector6<f64>,
    pdd: &Vector6<f64>,
) -> Vector6<f64> {
    Vector6::from_fn(|i, _| {
        let s = if tr.kv > 0.0 {
            e_dot[i] + tr.kp / tr.kv * e[i]
        } else {
            e[i]
        };
        pdd[i] + tr.kv * e_dot[i] + tr.kp * e[i] + sign(s) * tr.u_plus
    })
}
