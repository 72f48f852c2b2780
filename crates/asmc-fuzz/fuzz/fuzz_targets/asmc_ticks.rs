//! `cargo fuzz run asmc_ticks`: [`asmc_fuzz::asmc_ticks`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| asmc_fuzz::asmc_ticks(data));
