//! One full tick of each controller (kinematics, level 1–3, hierarchy) on
//! realistic Sawyer states, with and without an active inequality; and the
//! driver's tick around the ASMC (ages, the wrench pipeline on a raw
//! reading, the tick, the velocity command) against the bare tick in the
//! same run (the budget: + 15 %).

#![allow(clippy::expect_used, clippy::unwrap_used, clippy::panic)] // a bench may stop on bad set-up

use asmc_benches::{
    all_run, bench_admittance, bench_config, driver_readings, sawyer, tick_inputs as inputs,
};
use asmc_core::admittance::Admittance;
use asmc_core::asmc::Asmc;
use asmc_core::command::CommandLimits;
use asmc_core::driver::{Driver, DriverConfig, Status};
use asmc_core::wrench::{PipelineConfig, ToolLoad};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Rotation3, SVector, Vector3};
use std::hint::black_box;

fn ticks(c: &mut Criterion) {
    let mut g = c.benchmark_group("tick");
    for (name, lateral) in [("no_inequality", 2.0), ("inequality_active", 24.0)] {
        let set = inputs(lateral);
        let mut asmc = Asmc::new(sawyer().expect("urdf"), bench_config()).expect("config");
        assert!(all_run(&set, |x| asmc.step(x).map(drop)), "a refused tick");
        let mut i = 0usize;
        g.bench_function(format!("asmc/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % set.len();
                black_box(asmc.step(black_box(&set[i])))
            })
        });
        let mut cac = Admittance::new(sawyer().expect("urdf"), bench_admittance()).expect("config");
        assert!(all_run(&set, |x| cac.step(x).map(drop)), "a refused tick");
        g.bench_function(format!("admittance/{name}"), |b| {
            b.iter(|| {
                i = (i + 1) % set.len();
                black_box(cac.step(black_box(&set[i])))
            })
        });
    }
    g.finish();
}

fn driver(c: &mut Criterion) {
    let mut g = c.benchmark_group("driver");
    let set = inputs(2.0);
    let chain = sawyer().expect("urdf");
    let mut asmc = Asmc::new(chain.clone(), bench_config()).expect("config");
    assert!(all_run(&set, |x| asmc.step(x).map(drop)), "a refused tick");
    let pipeline = PipelineConfig {
        mount_rotation: *Rotation3::from_euler_angles(0.0, 0.0, 0.3).matrix(),
        mount_translation: Vector3::new(0.0, 0.0, -0.0716),
        load: ToolLoad {
            mass: 0.052,
            com: Vector3::new(0.0, 0.0, 0.02),
        },
        cutoff_hz: Some(10.0),
        ..PipelineConfig::default()
    };
    let limits = CommandLimits::from_chain(&chain, SVector::repeat(8.0), None);
    let config = DriverConfig::new(limits, pipeline, bench_config().ts);
    let ctl = Asmc::new(chain, bench_config()).expect("config");
    let mut driver = Driver::new(ctl, config).expect("driver");
    let readings = driver_readings(&set);
    for r in readings.iter().chain(&readings) {
        assert_eq!(driver.tick(r).status, Status::Running, "a refused tick");
    }
    let mut i = 0usize;
    g.bench_function("asmc tick", |b| {
        b.iter(|| {
            i = (i + 1) % set.len();
            black_box(asmc.step(black_box(&set[i])))
        })
    });
    g.bench_function("driver tick (asmc)", |b| {
        b.iter(|| {
            i = (i + 1) % readings.len();
            black_box(driver.tick(black_box(&readings[i])))
        })
    });
    assert!(
        driver.stopped().is_none(),
        "the driver stopped: {:?}",
        driver.stopped()
    );
    g.finish();
}

criterion_group!(benches, ticks, driver);
criterion_main!(benches);
