//! The driver's tick through the C ABI (`asmc_driver_tick` of
//! crates/asmc-ffi, called as C calls it: the reading as pointers, the
//! tick written to a caller's struct) against the same tick in Rust, on
//! the same driver and readings, in one run: the ABI's overhead (the
//! panic guard, the pointer and finiteness checks, the copies in and out).

#![allow(unsafe_code, clippy::expect_used)]

use std::hint::black_box;

use asmc_benches::{bench_config, driver_readings, sawyer, tick_inputs};
use asmc_core::asmc::Asmc;
use asmc_core::command::CommandLimits;
use asmc_core::driver::{Driver, DriverConfig, Status};
use asmc_core::tick::Reference;
use asmc_core::wrench::PipelineConfig;
use asmc_ffi::AsmcDriver;
use asmc_ffi::driver::{AsmcReading, AsmcTick, asmc_driver_tick};
use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::SVector;

fn c_abi(c: &mut Criterion) {
    let mut g = c.benchmark_group("c abi");
    let set = tick_inputs(2.0);
    let chain = sawyer().expect("urdf");
    let limits = CommandLimits::from_chain(&chain, SVector::repeat(8.0), None);
    let config = DriverConfig::new(limits, PipelineConfig::default(), bench_config().ts);
    let mut rust =
        Driver::new(Asmc::new(chain, bench_config()).expect("config"), config).expect("driver");
    let readings = driver_readings(&set);
    for r in readings.iter().chain(&readings) {
        assert_eq!(rust.tick(r).status, Status::Running, "a refused tick");
    }
    let mut ffi = AsmcDriver::Asmc7(rust.clone());
    let refs: Vec<[f64; 6]> = readings
        .iter()
        .map(|r| match r.reference {
            Reference::Pose(p) => p.into(),
            _ => unreachable!("pose references"),
        })
        .collect();
    let wrenches: Vec<[f64; 6]> = set.iter().map(|x| x.wrench.into()).collect();
    let c_readings: Vec<AsmcReading> = readings
        .iter()
        .enumerate()
        .map(|(i, r)| AsmcReading {
            q: r.q.as_ptr(),
            qd: r.qd.as_ptr(),
            dof: 7,
            state_age: r.state_age,
            wrench: wrenches[i].as_ptr(),
            wrench_at: std::ptr::null(),
            wrench_age: r.wrench_age,
            reference: refs[i].as_ptr(),
        })
        .collect();
    let mut tick: AsmcTick = unsafe { std::mem::zeroed() };
    let mut i = 0usize;
    g.bench_function("driver tick (rust)", |b| {
        b.iter(|| {
            i = (i + 1) % readings.len();
            black_box(rust.tick(black_box(&readings[i])))
        })
    });
    g.bench_function("driver tick (c abi)", |b| {
        b.iter(|| {
            i = (i + 1) % c_readings.len();
            black_box(unsafe { asmc_driver_tick(&mut ffi, black_box(&c_readings[i]), &mut tick) })
        })
    });
    assert!(rust.stopped().is_none(), "the Rust driver stopped");
    g.finish();
}

criterion_group!(benches, c_abi);
criterion_main!(benches);
