//! `cargo fuzz run admittance_ticks`: [`asmc_fuzz::admittance_ticks`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| asmc_fuzz::admittance_ticks(data));
