//! `cargo fuzz run urdf`: [`asmc_fuzz::urdf`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| asmc_fuzz::urdf(data));
