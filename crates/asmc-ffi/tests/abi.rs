//! The C ABI called from Rust, as C calls it: a tick allocates nothing,
//! a 6-joint arm works as a 7-joint one does, the admittance controller
//! too, keys read back what was set.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
#![allow(unsafe_code)]

#[path = "../../asmc-core/tests/common/counting_alloc.rs"]
mod counting_alloc;

use std::ffi::{CStr, CString};
use std::ptr;

use asmc_ffi::chain::{asmc_chain_free, asmc_chain_from_urdf_file, asmc_chain_pose};
use asmc_ffi::config::{asmc_config_free, asmc_config_get, asmc_config_new, asmc_config_set};
use asmc_ffi::driver::{
    AsmcDriverOptions, AsmcDriverStatus, AsmcReading, AsmcTick, asmc_controller_free,
    asmc_controller_new, asmc_driver_free, asmc_driver_new, asmc_driver_options_default,
    asmc_driver_tick,
};
use asmc_ffi::{
    AsmcChain, AsmcConfig, AsmcController, AsmcControllerKind, AsmcDriver, AsmcStatus,
    asmc_last_error,
};
use counting_alloc::{CountingAlloc, allocations_in};

#[global_allocator]
static A: CountingAlloc = CountingAlloc;

fn ok(s: AsmcStatus) {
    assert_eq!(
        s,
        AsmcStatus::Ok,
        "{}",
        unsafe { CStr::from_ptr(asmc_last_error()) }.to_string_lossy()
    );
}

fn c(s: &str) -> CString {
    CString::new(s).expect("no NUL")
}

struct Arm {
    chain: *mut AsmcChain,
    config: *mut AsmcConfig,
    controller: *mut AsmcController,
    driver: *mut AsmcDriver,
    q: Vec<f64>,
    qd: Vec<f64>,
}

impl Arm {
    fn new(
        urdf: &str,
        base: &str,
        tip: &str,
        kind: AsmcControllerKind,
        preset: &str,
        home: Option<&[f64]>,
    ) -> Self {
        let path = c(&format!("{}/../../urdf/{urdf}", env!("CARGO_MANIFEST_DIR")));
        let mut arm = Arm {
            chain: ptr::null_mut(),
            config: ptr::null_mut(),
            controller: ptr::null_mut(),
            driver: ptr::null_mut(),
            q: Vec::new(),
            qd: Vec::new(),
        };
        unsafe {
            ok(asmc_chain_from_urdf_file(
                path.as_ptr(),
                c(base).as_ptr(),
                c(tip).as_ptr(),
                &mut arm.chain,
            ));
            let mut dof = 0;
            ok(asmc_ffi::chain::asmc_chain_dof(arm.chain, &mut dof));
            ok(asmc_config_new(
                kind,
                c(preset).as_ptr(),
                dof,
                &mut arm.config,
            ));
            if let Some(home) = home {
                ok(asmc_config_set(
                    arm.config,
                    c("posture.q0").as_ptr(),
                    home.as_ptr(),
                    home.len(),
                ));
            }
            arm.q = vec![0.0; dof];
            arm.qd = vec![0.0; dof];
            let mut len = 0;
            ok(asmc_config_get(
                arm.config,
                c("posture.q0").as_ptr(),
                arm.q.as_mut_ptr(),
                dof,
                &mut len,
            ));
            ok(asmc_controller_new(
                arm.chain,
                arm.config,
                &mut arm.controller,
            ));
            let mut options = std::mem::MaybeUninit::<AsmcDriverOptions>::uninit();
            ok(asmc_driver_options_default(options.as_mut_ptr()));
            let mut options = options.assume_init();
            let acc = vec![8.0; dof];
            options.max_acceleration = acc.as_ptr();
            options.dof = dof;
            ok(asmc_driver_new(arm.controller, &options, &mut arm.driver));
        }
        arm
    }

    /// `ticks` ticks pressing on a surface 4 mm below the tool (the C
    /// program's plant); the last tick. (Allocates nothing itself.)
    fn run(&mut self, ticks: usize) -> AsmcTick {
        let dof = self.q.len();
        let qd = &mut self.qd;
        let mut p0 = [0.0; 6];
        ok(unsafe { asmc_chain_pose(self.chain, self.q.as_ptr(), dof, p0.as_mut_ptr()) });
        let height = p0[2] - 0.004;
        let mut tick = unsafe { std::mem::zeroed::<AsmcTick>() };
        let mut p = [0.0; 6];
        let mut w = [0.0; 6];
        for _ in 0..ticks {
            ok(unsafe { asmc_chain_pose(self.chain, self.q.as_ptr(), dof, p.as_mut_ptr()) });
            w[2] = (8600.0 * (height - p[2])).max(0.0);
            let reading = AsmcReading {
                q: self.q.as_ptr(),
                qd: qd.as_ptr(),
                dof,
                state_age: 0.0,
                wrench: w.as_ptr(),
                wrench_at: p.as_ptr(),
                wrench_age: 0.0,
                reference: p0.as_ptr(),
            };
            ok(unsafe { asmc_driver_tick(self.driver, &reading, &mut tick) });
            qd[..dof].copy_from_slice(&tick.command[..dof]);
            for (q, v) in self.q.iter_mut().zip(qd.iter()) {
                *q += 0.02 * v;
            }
        }
        tick
    }
}

impl Drop for Arm {
    fn drop(&mut self) {
        unsafe {
            asmc_driver_free(self.driver);
            asmc_controller_free(self.controller);
            asmc_config_free(self.config);
            asmc_chain_free(self.chain);
        }
    }
}

#[test]
fn a_tick_through_the_c_abi_allocates_nothing() {
    let mut arm = Arm::new(
        "sawyer.urdf",
        "right_arm_base_link",
        "tool_tip",
        AsmcControllerKind::Asmc,
        "sawyer",
        None,
    );
    arm.run(10); // warm
    let (allocations, tick) = allocations_in(|| arm.run(1000));
    assert_eq!(allocations, 0);
    assert_eq!(tick.status, AsmcDriverStatus::Running);
    assert!(tick.wrench[2] < -5.0, "pressing: {:?}", tick.wrench);
}

#[test]
fn six_joints_and_the_admittance_controller_work_as_seven_and_the_asmc() {
    let ur_home = [0.0, -1.571, 1.571, -1.571, -1.571, 0.0];
    for (urdf, base, tip, home) in [
        ("ur5e.urdf", "base", "tool_tip", Some(&ur_home[..])),
        ("sawyer.urdf", "right_arm_base_link", "tool_tip", None),
    ] {
        for (kind, preset) in [
            (AsmcControllerKind::Asmc, "paper"),
            (AsmcControllerKind::Admittance, "paper"),
        ] {
            let mut arm = Arm::new(urdf, base, tip, kind, preset, home);
            let tick = arm.run(250);
            assert_eq!(tick.status, AsmcDriverStatus::Running, "{urdf} {kind:?}");
            assert!(
                tick.ran && tick.wrench[2] < -5.0,
                "{urdf} {kind:?}: {:?}",
                tick.wrench
            );
            assert!(tick.command[..arm.q.len()].iter().all(|v| v.is_finite()));
        }
    }
}

#[test]
fn every_preset_of_the_core_is_one_of_the_abi_and_a_wrong_name_lists_them() {
    for preset in asmc_core::asmc::PRESETS {
        let mut config = ptr::null_mut();
        unsafe {
            ok(asmc_config_new(
                AsmcControllerKind::Asmc,
                c(preset).as_ptr(),
                7,
                &mut config,
            ));
            let (mut scale, mut len) = ([0.0; 5], 0);
            ok(asmc_config_get(
                config,
                c("level1_scale").as_ptr(),
                scale.as_mut_ptr(),
                5,
                &mut len,
            ));
            let expected = asmc_core::asmc::Config::preset(preset)
                .unwrap()
                .level1_scale;
            assert_eq!((len, scale), (5, expected), "{preset}");
            asmc_config_free(config);
        }
    }
    let mut config = ptr::null_mut();
    let status = unsafe {
        asmc_config_new(
            AsmcControllerKind::Asmc,
            c("author").as_ptr(),
            7,
            &mut config,
        )
    };
    assert_eq!(status, AsmcStatus::BadValue);
    let message = unsafe { CStr::from_ptr(asmc_last_error()) }
        .to_string_lossy()
        .into_owned();
    assert!(
        message.contains(r#""sawyer", "paper", "authors", not "author""#),
        "{message}"
    );
}

#[test]
fn integer_keys_take_a_whole_number_and_refuse_a_fraction() {
    // Until 0.4.0 every number went in as a float, which serde refuses for
    // an integer field: `approach.lost_ticks` could not be set from C.
    for kind in [AsmcControllerKind::Asmc, AsmcControllerKind::Admittance] {
        let mut config = ptr::null_mut();
        unsafe {
            ok(asmc_config_new(kind, c("paper").as_ptr(), 7, &mut config));
            let mut keys = vec![("jacobian_error_signs", 5.0), ("jacobian_error", 0.25)];
            if kind == AsmcControllerKind::Asmc {
                keys.push(("approach.lost_ticks", 12.0));
            }
            for (key, value) in keys {
                ok(asmc_config_set(config, c(key).as_ptr(), &value, 1));
                let (mut got, mut len) = (0.0, 0);
                ok(asmc_config_get(
                    config,
                    c(key).as_ptr(),
                    &mut got,
                    1,
                    &mut len,
                ));
                assert_eq!((len, got), (1, value), "{key}");
            }
            let status = asmc_config_set(config, c("jacobian_error_signs").as_ptr(), &2.5, 1);
            assert_eq!(status, AsmcStatus::BadValue);
            let message = CStr::from_ptr(asmc_last_error())
                .to_string_lossy()
                .into_owned();
            assert!(message.starts_with("jacobian_error_signs: "), "{message}");
            asmc_config_free(config);
        }
    }
}
