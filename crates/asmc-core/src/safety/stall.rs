//! A stalled stream: the same reading, bit for bit, tick after tick
//! ([`Fault::Frozen`]). The controllers' monitor counts it on the wrench
//! they read; the [`Driver`](crate::driver::Driver) on the sensor's raw
//! reading, before its pipeline (a frozen raw reading compensated at a
//! moving orientation is not frozen any more).

use nalgebra::Vector6;

use super::Fault;

/// Ticks in a row a reading repeated its previous value.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Stall {
    last: Option<Vector6<f64>>,
    pub(crate) repeats: u32,
}

impl Stall {
    /// The count after `reading`, or [`Fault::Frozen`] once it reaches
    /// `frozen_ticks` (0: never). An all-zero reading is what a
    /// noise-free plant reads out of contact; it is not counted (a live
    /// sensor never reads it).
    pub(crate) fn next(&self, reading: &Vector6<f64>, frozen_ticks: u32) -> Result<Self, Fault> {
        let zero = reading.iter().all(|&v| v == 0.0);
        let repeats = match self.last {
            Some(last) if last == *reading && !zero => self.repeats.saturating_add(1),
            _ => 0,
        };
        if frozen_ticks > 0 && repeats >= frozen_ticks {
            return Err(Fault::Frozen { ticks: repeats });
        }
        Ok(Self {
            last: Some(*reading),
            repeats,
        })
    }
}
