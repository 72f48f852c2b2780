//! The C and C++ programs of `c/`, built here with the system's gcc and
//! g++ against the static and the shared library (and the C one with
//! `-fsanitize=address,undefined`), run, and checked:
//!
//! - `c/circle.c`: the Sawyer on the circle against the Rust tests' plant;
//!   its 1000 ticks (inputs and commands, written by the C program) replayed
//!   through the core's `Driver` from Rust: the same commands to 1e-12;
//! - `c/errors.c`: every bad argument's code, under the sanitizers;
//! - `c/circle.cpp`: the same circle through `include/asmc.hpp`.
//!
//! The libraries are `cargo build -p asmc-ffi`'s (cargo test builds only
//! the rlib; `./scripts/test` builds them first).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::Command;

use asmc_core::Chain;
use asmc_core::asmc::{Asmc, Config};
use asmc_core::command::CommandLimits;
use asmc_core::driver::{Driver, DriverConfig, Reading, WrenchReading};
use asmc_core::tick::Reference;
use asmc_core::wrench::PipelineConfig;
use nalgebra::{SVector, Vector3, Vector6};

const CRATE: &str = env!("CARGO_MANIFEST_DIR");

fn urdf() -> String {
    format!("{CRATE}/../../urdf/sawyer.urdf")
}

/// The directory cargo put this build's libraries in (`target/<profile>`).
fn libraries() -> PathBuf {
    let exe = std::env::current_exe().expect("the test's path");
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps/..");
    assert!(
        dir.join("libasmc_ffi.a").is_file(),
        "no libasmc_ffi.a in {}: `cargo build -p asmc-ffi` first (cargo test builds only the rlib; ./scripts/test does both)",
        dir.display()
    );
    dir.to_path_buf()
}

fn out_dir() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("asmc-ffi-c");
    std::fs::create_dir_all(&dir).expect("a build directory");
    dir
}

/// `compiler` (gcc or g++) on `source` with `flags`, linked with the
/// static library (or, `shared`, the shared one); the executable's path.
fn build(compiler: &str, source: &str, name: &str, flags: &[&str], shared: bool) -> PathBuf {
    let lib = libraries();
    let exe = out_dir().join(name);
    let mut cmd = Command::new(compiler);
    cmd.args(flags)
        .args(["-Wall", "-Wextra", "-Werror", "-O1", "-g"])
        .arg(format!("-I{CRATE}/include"))
        .arg(format!("{CRATE}/{source}"))
        .arg("-o")
        .arg(&exe);
    if shared {
        cmd.arg(format!("-L{}", lib.display()))
            .arg("-lasmc_ffi")
            .arg(format!("-Wl,-rpath,{}", lib.display()));
    } else {
        cmd.arg(lib.join("libasmc_ffi.a"));
    }
    cmd.args(["-lm", "-lpthread", "-ldl"]);
    let r = cmd.output().unwrap_or_else(|e| panic!("{compiler}: {e}"));
    assert!(
        r.status.success(),
        "{compiler} {source}:\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    exe
}

fn run(exe: &Path, args: &[&str]) -> String {
    let r = Command::new(exe)
        .args(args)
        .output()
        .expect("the program runs");
    let (out, err) = (
        String::from_utf8_lossy(&r.stdout),
        String::from_utf8_lossy(&r.stderr),
    );
    assert!(
        r.status.success(),
        "{} failed:\n{out}\n{err}",
        exe.display()
    );
    assert!(
        !err.contains("runtime error") && !err.contains("Sanitizer"),
        "{}:\n{err}",
        exe.display()
    );
    out.into_owned()
}

/// The C program's driver, made again in Rust: the Sawyer preset, 8 rad/s²,
/// the default pipeline (the wrench comes in the base frame).
fn rust_driver() -> Driver<Asmc<7>, 7> {
    let chain =
        Chain::<7>::from_urdf_file(urdf(), "right_arm_base_link", "tool_tip").expect("the Sawyer");
    let config = Config::sawyer();
    let limits = CommandLimits::from_chain(&chain, SVector::repeat(8.0), None);
    let driver_config = DriverConfig::new(limits, PipelineConfig::default(), config.ts);
    Driver::new(
        Asmc::new(chain, config).expect("a controller"),
        driver_config,
    )
    .expect("a driver")
}

#[test]
fn the_c_circle_holds_the_force_and_rust_gives_the_same_1000_commands() {
    let exe = build("gcc", "c/circle.c", "circle", &["-std=c11"], false);
    let trace = out_dir().join("circle.trace");
    let out = run(&exe, &[&urdf(), trace.to_str().expect("a path")]);
    print!("{out}");
    // The force held: "error RMS x N"
    let rms: f64 = out
        .split("error RMS ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .expect("the C program's Fz error RMS");
    assert!(rms < 2.0, "{out}");

    let text = std::fs::read_to_string(&trace).expect("the trace");
    let mut driver = rust_driver();
    let mut worst = 0.0_f64;
    let mut ticks = 0;
    for line in text.lines() {
        let v: Vec<f64> = line
            .split_whitespace()
            .map(|x| x.parse().expect("a number"))
            .collect();
        assert_eq!(v.len(), 7 + 7 + 6 + 3 + 6 + 7 + 2);
        let reading = Reading {
            q: SVector::from_column_slice(&v[0..7]),
            qd: SVector::from_column_slice(&v[7..14]),
            state_age: 0.004,
            wrench: WrenchReading::Base {
                wrench: Vector6::from_column_slice(&v[14..20]),
                at: Vector3::from_column_slice(&v[20..23]),
            },
            wrench_age: 0.0,
            reference: Reference::Pose(Vector6::from_column_slice(&v[23..29])),
        };
        let t = driver.tick(&reading);
        for (rust, c) in t.command.iter().zip(&v[29..36]) {
            worst = worst.max((rust - c).abs());
        }
        ticks += 1;
    }
    assert_eq!(ticks, 1000);
    assert!(worst <= 1e-12, "the C and Rust commands differ by {worst}");
    println!("1000 ticks from C and from Rust: commands equal to {worst:e}");
}

#[test]
fn every_bad_argument_has_its_code_under_the_sanitizers() {
    let exe = build(
        "gcc",
        "c/errors.c",
        "errors_asan",
        &[
            "-std=c11",
            "-fsanitize=address,undefined",
            "-fno-omit-frame-pointer",
            "-fno-sanitize-recover=all",
        ],
        false,
    );
    let out = run(&exe, &[&urdf()]);
    print!("{out}");
    assert!(out.contains("every code as documented"), "{out}");
}

#[test]
fn the_cpp_wrapper_and_the_shared_library() {
    let exe = build("g++", "c/circle.cpp", "circle_cpp", &["-std=c++17"], true);
    let out = run(&exe, &[&urdf()]);
    print!("{out}");
    assert!(out.contains("Fz error RMS"), "{out}");
    let c_shared = build("gcc", "c/circle.c", "circle_shared", &["-std=c11"], true);
    assert!(run(&c_shared, &[&urdf()]).contains("error RMS"));
}

#[test]
fn pkg_config_finds_the_library() {
    let lib = libraries();
    let dir = out_dir().join("pkgconfig");
    std::fs::create_dir_all(&dir).unwrap();
    let pc = std::fs::read_to_string(format!("{CRATE}/asmc.pc.in"))
        .unwrap()
        .replace("@LIBDIR@", lib.to_str().unwrap())
        .replace("@INCLUDEDIR@", &format!("{CRATE}/include"))
        .replace("@VERSION@", env!("CARGO_PKG_VERSION"));
    std::fs::write(dir.join("asmc.pc"), pc).unwrap();
    let flags = Command::new("pkg-config")
        .args(["--cflags", "--libs", "asmc"])
        .env("PKG_CONFIG_PATH", &dir)
        .output()
        .expect("pkg-config");
    assert!(
        flags.status.success(),
        "{}",
        String::from_utf8_lossy(&flags.stderr)
    );
    let flags = String::from_utf8(flags.stdout).unwrap();
    let exe = out_dir().join("circle_pc");
    let r = Command::new("gcc")
        .args(["-std=c11", &format!("{CRATE}/c/circle.c"), "-o"])
        .arg(&exe)
        .args(flags.split_whitespace())
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .arg("-lm")
        .output()
        .unwrap();
    assert!(
        r.status.success(),
        "gcc with {flags}: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    assert!(run(&exe, &[&urdf()]).contains("error RMS"));
}
