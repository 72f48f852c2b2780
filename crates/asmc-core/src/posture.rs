//! Level 3, the home posture of eq. (38): the task both controllers put
//! below their own, which keeps a redundant arm near `q0`.

use nalgebra::SVector;

use crate::error::{ConfigError, non_negative};

/// Level-3 home posture, eq. (38).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Posture<const N: usize> {
    /// `K3,v`, 1/s.
    pub kv: f64,
    /// `K3,p`, 1/s².
    pub kp: f64,
    /// `q0`, rad.
    pub q0: SVector<f64, N>,
}

impl<const N: usize> Posture<N> {
    /// `b₃ = −K3,v q̇ + K3,p (q0 − q)` of eq. (38), rad/s².
    #[inline]
    pub fn target(&self, q: &SVector<f64, N>, qd: &SVector<f64, N>) -> SVector<f64, N> {
        -qd * self.kv + (self.q0 - q) * self.kp
    }

    /// Gains finite and ≥ 0, `q0` finite.
    pub fn validate(&self) -> Result<(), ConfigError> {
        non_negative("posture.kv", self.kv)?;
        non_negative("posture.kp", self.kp)?;
        match self.q0.iter().find(|v| !v.is_finite()) {
            Some(v) => Err(ConfigError {
                field: "posture.q0",
                expected: "finite",
                value: *v,
            }),
            None => Ok(()),
        }
    }

    /// The same gains for `M` joints, `q0` all zeros (to be set).
    pub fn resized<const M: usize>(&self) -> Posture<M> {
        Posture {
            kv: self.kv,
            kp: self.kp,
            q0: SVector::zeros(),
        }
    }
}
