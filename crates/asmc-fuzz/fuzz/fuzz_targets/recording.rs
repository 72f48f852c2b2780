//! `cargo fuzz run recording`: [`asmc_fuzz::recording`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| asmc_fuzz::recording(data));
