//! One reading through the wrench pipeline (`asmc_core::wrench`): bias,
//! tool weight at the current orientation, sensor → tool frame, low-pass.
//! The issue's budget: 100 ns a tick.
//!
//! ```text
//! cargo bench -p asmc-benches --bench wrench
//! ```

#![allow(clippy::panic)] // a bench may stop on bad set-up

use std::hint::black_box;

use asmc_core::wrench::{PipelineConfig, ToolLoad, WrenchPipeline};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Rotation3, Vector3, Vector6};

fn pipeline(c: &mut Criterion) {
    let config = PipelineConfig {
        mount_rotation: *Rotation3::from_euler_angles(0.0, 0.0, 0.3).matrix(),
        mount_translation: Vector3::new(0.0, 0.0, -0.0716),
        load: ToolLoad {
            mass: 0.052,
            com: Vector3::new(0.0, 0.0, 0.02),
        },
        bias: Vector6::new(0.3, -0.2, 0.5, 0.01, -0.02, 0.005),
        cutoff_hz: Some(10.0),
        ..PipelineConfig::default()
    };
    let mut p = WrenchPipeline::new(config).unwrap_or_else(|e| panic!("{e}"));
    let pose = Rotation3::from_euler_angles(3.1, 0.05, -0.02);
    let raw = Vector6::new(0.4, -1.2, 15.3, 0.02, -0.01, 0.003);
    c.bench_function("wrench pipeline: one reading", |b| {
        b.iter(|| p.update(black_box(&raw), black_box(&pose)))
    });
}

criterion_group!(benches, pipeline);
criterion_main!(benches);
