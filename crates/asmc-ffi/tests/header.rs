//! `include/asmc.h` is what cbindgen makes of the crate now: a header
//! that is stale (a function added, a field changed) fails here.
//! `ASMC_BLESS=1 cargo test -p asmc-ffi --test header` writes it anew.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;

#[test]
fn the_checked_in_header_is_the_generated_one() {
    let crate_dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config =
        cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).expect("cbindgen.toml");
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header")
        .write(&mut generated);
    let generated = String::from_utf8(generated).expect("UTF-8");
    let path = crate_dir.join("include/asmc.h");
    if std::env::var_os("ASMC_BLESS").is_some() {
        std::fs::write(&path, &generated).expect("write include/asmc.h");
    }
    let checked_in = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        checked_in == generated,
        "include/asmc.h is stale: regenerate it with `ASMC_BLESS=1 cargo test -p asmc-ffi --test header`"
    );
}
