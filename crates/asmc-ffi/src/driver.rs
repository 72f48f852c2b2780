//! A controller (ASMC or admittance, 6 or 7 joints) and the driver's tick
//! around it (`asmc_core::driver`): the ages of the state and the wrench,
//! a tare at rest, the wrench pipeline, the controller, the joint velocity
//! command within the limits and its ramp to rest on any stop.

use std::ffi::c_char;

use asmc_core::admittance::Admittance;
use asmc_core::asmc::Asmc;
use asmc_core::command::CommandLimits;
use asmc_core::driver::{Driver, DriverConfig, Reading, Status, Tick, WrenchReading};
use asmc_core::tick::{Phase, Reference};
use asmc_core::wrench::{PipelineConfig, STANDARD_GRAVITY, ToolLoad};
use asmc_core::{Chain, Controller};
use nalgebra::{Matrix3, SVector, Vector3, Vector6};

use crate::chain::{AsmcChain, check_dof};
use crate::config::AsmcConfig;
use crate::status::{AsmcStatus, Error, Result, guard};
use crate::{boxed, finite, handle, handle_mut, out, slice, text_out};

/// The most joints a handle has: the length of the joint arrays of
/// [`AsmcTick`] (a handle of fewer joints uses the first `dof`).
pub const ASMC_MAX_DOF: usize = 7;
/// Level 1's constraint rows, in this order: Fz, Fα, Fβ (equalities), Fx,
/// Fy (inequalities).
pub const ASMC_ROWS: usize = 5;

/// A controller (opaque).
// The variants differ by one joint's worth of data; boxing them would
// put a pointer chase in every tick (the handle is boxed once already).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AsmcController {
    /// ASMC, 6 joints.
    Asmc6(Asmc<6>),
    /// ASMC, 7 joints.
    Asmc7(Asmc<7>),
    /// Admittance, 6 joints.
    Admittance6(Admittance<6>),
    /// Admittance, 7 joints.
    Admittance7(Admittance<7>),
}

/// The driver's tick around a controller (opaque).
// The variants differ by one joint's worth of data; boxing them would
// put a pointer chase in every tick (the handle is boxed once already).
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AsmcDriver {
    /// ASMC, 6 joints.
    Asmc6(Driver<Asmc<6>, 6>),
    /// ASMC, 7 joints.
    Asmc7(Driver<Asmc<7>, 7>),
    /// Admittance, 6 joints.
    Admittance6(Driver<Admittance<6>, 6>),
    /// Admittance, 7 joints.
    Admittance7(Driver<Admittance<7>, 7>),
}

/// `$body` with `$x` the value inside, whatever its controller and `N`.
macro_rules! each {
    ($kind:ident, $e:expr, $x:ident => $body:expr) => {
        match $e {
            $kind::Asmc6($x) => $body,
            $kind::Asmc7($x) => $body,
            $kind::Admittance6($x) => $body,
            $kind::Admittance7($x) => $body,
        }
    };
}

/// A wrist sensor's mount and tool, and its low-pass: what turns its raw
/// reading into the controller's wrench (`asmc_core::wrench`). Fill it
/// with [`asmc_pipeline_default`] first.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AsmcPipeline {
    /// The sensor's axes in tool axes (ᵗRₛ), row-major 3 × 3.
    pub mount_rotation: [f64; 9],
    /// The sensor frame's origin in the tool frame, m.
    pub mount_translation: [f64; 3],
    /// The tool below the sensor: its mass, kg, and centre of mass in the
    /// sensor frame, m.
    pub tool_mass: f64,
    /// The tool's centre of mass, sensor frame, m.
    pub tool_com: [f64; 3],
    /// Gravity in the base frame, m/s².
    pub gravity: [f64; 3],
    /// The sensor's offset, sensor axes, N and N·m (a tare measures it).
    pub bias: [f64; 6],
    /// Low-pass cut-off, Hz (0: no filter).
    pub cutoff_hz: f64,
}

impl From<&AsmcPipeline> for PipelineConfig {
    fn from(p: &AsmcPipeline) -> Self {
        Self {
            mount_rotation: Matrix3::from_row_slice(&p.mount_rotation),
            mount_translation: Vector3::from(p.mount_translation),
            load: ToolLoad {
                mass: p.tool_mass,
                com: Vector3::from(p.tool_com),
            },
            gravity: Vector3::from(p.gravity),
            bias: Vector6::from(p.bias),
            cutoff_hz: (p.cutoff_hz != 0.0).then_some(p.cutoff_hz),
            ..Self::default()
        }
    }
}

/// What a driver is made with besides its controller. Fill it with
/// [`asmc_driver_options_default`] first, then set the acceleration limits.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct AsmcDriverOptions {
    /// The joints' acceleration limits, rad/s² (`dof` of them; required:
    /// an arm's are not in its URDF). The velocity limits are the URDF's.
    pub max_acceleration: *const f64,
    /// The joints' jerk limits, rad/s³ (`dof` of them), or null: none.
    pub max_jerk: *const f64,
    /// The length of both.
    pub dof: usize,
    /// The sensor.
    pub pipeline: AsmcPipeline,
    /// Oldest joint state a tick may use, s (0: two control periods).
    pub max_state_age: f64,
    /// Oldest wrench a tick may use, s (0: two control periods).
    pub max_wrench_age: f64,
    /// Readings at rest to tare over before the controller's first tick (0: none).
    pub tare_ticks: u32,
}

/// What a driver read this cycle. Arrays are the caller's.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct AsmcReading {
    /// Joint positions, rad (`dof`).
    pub q: *const f64,
    /// Joint velocities, rad/s (`dof`).
    pub qd: *const f64,
    /// The joint count of `q` and `qd` (the driver's).
    pub dof: usize,
    /// How old `q` and `qd` are, s (≥ 0, the driver's clock).
    pub state_age: f64,
    /// The wrench (6, N and N·m): the sensor's raw reading (sensor axes,
    /// the tool's weight and the bias in it) when `wrench_at` is null, else
    /// the environment's wrench on the robot in the base frame about the
    /// point `wrench_at` (a Franka's or a UR's estimate).
    pub wrench: *const f64,
    /// Null, or the point (3, base frame, m) a base-frame `wrench` is about.
    pub wrench_at: *const f64,
    /// How old the wrench is, s (≥ 0).
    pub wrench_age: f64,
    /// The reference pose of the tool (6: `[x y z roll pitch yaw]`, base frame).
    pub reference: *const f64,
}

/// Where a driver is.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AsmcDriverStatus {
    /// Holding the arm at rest while a tare takes readings.
    Taring = 0,
    /// The controller ran and its command is to be sent.
    Running = 1,
    /// Ramping the command to rest after a stop ([`asmc_driver_stop_reason`]).
    Stopping = 2,
    /// At rest after a stop, until [`asmc_driver_restart`].
    Stopped = 3,
}

/// The controller's phase.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AsmcPhase {
    /// Moving along the tool axis towards the surface.
    Approach = 0,
    /// In contact: level 1 on.
    Contact = 1,
}

/// One cycle's result. Send `command`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AsmcTick {
    /// The joint velocity command, rad/s (the first `dof`): within the
    /// limits, never NaN.
    pub command: [f64; ASMC_MAX_DOF],
    /// The joint count.
    pub dof: usize,
    /// Where the driver is after this cycle.
    pub status: AsmcDriverStatus,
    /// Whether the controller ran this cycle (the fields below are its).
    pub ran: bool,
    /// The controller's phase.
    pub phase: AsmcPhase,
    /// Commanded joint accelerations q̈c, rad/s² (the first `dof`).
    pub qdd: [f64; ASMC_MAX_DOF],
    /// The wrench the controller read: tool frame, `[Fx Fy Fz Tx Ty Tz]`.
    pub wrench: [f64; 6],
    /// σ of each level-1 row (Fz, Fα, Fβ, Fx, Fy).
    pub sigma: [f64; ASMC_ROWS],
    /// The chattering band φ of each row.
    pub phi: [f64; ASMC_ROWS],
    /// The rows' weights W̄.
    pub weights: [f64; ASMC_ROWS],
    /// The rows' effective switching gains.
    pub gains: [f64; ASMC_ROWS],
    /// Which rows are active.
    pub active: [bool; ASMC_ROWS],
}

impl AsmcTick {
    fn fill<const N: usize>(&mut self, t: &Tick<N>) {
        self.command = [0.0; ASMC_MAX_DOF];
        self.command[..N].copy_from_slice(t.command.as_slice());
        self.dof = N;
        self.status = status(&t.status);
        self.ran = t.output.is_some();
        if let (Some(o), Some(w)) = (&t.output, &t.wrench) {
            let d = &o.diagnostics;
            self.phase = match d.phase {
                Phase::Approach => AsmcPhase::Approach,
                Phase::Contact => AsmcPhase::Contact,
            };
            self.qdd = [0.0; ASMC_MAX_DOF];
            self.qdd[..N].copy_from_slice(o.qdd.as_slice());
            self.wrench = (*w).into();
            self.sigma = d.sigma.into();
            self.phi = d.phi.into();
            self.weights = d.weights.into();
            self.gains = d.gains.into();
            self.active = core::array::from_fn(|i| d.active.contains(i));
        }
    }
}

fn status(s: &Status) -> AsmcDriverStatus {
    match s {
        Status::Taring => AsmcDriverStatus::Taring,
        Status::Running => AsmcDriverStatus::Running,
        Status::Stopping(_) => AsmcDriverStatus::Stopping,
        Status::Stopped(_) => AsmcDriverStatus::Stopped,
    }
}

fn bad_config(e: impl core::fmt::Display) -> Error {
    Error::new(AsmcStatus::BadValue, e.to_string())
}

fn build<C: Controller<N>, const N: usize>(chain: &Chain<N>, config: C::Config) -> Result<C> {
    C::new(chain.clone(), config).map_err(bad_config)
}

/// The controller `config` describes (its kind and joint count, which must
/// be `chain`'s) on `chain` into `*out_controller`.
///
/// # Safety
/// `chain`, `config` are live handles; `out_controller` points to writable
/// storage for a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_controller_new(
    chain: *const AsmcChain,
    config: *const AsmcConfig,
    out_controller: *mut *mut AsmcController,
) -> AsmcStatus {
    guard(|| {
        let chain = unsafe { handle(chain, "chain") }?;
        let config = unsafe { handle(config, "config") }?;
        check_dof(config.dof(), chain.dof(), "config")?;
        let controller = match (chain, config) {
            (AsmcChain::J6(ch), AsmcConfig::Asmc6(c)) => AsmcController::Asmc6(build(ch, *c)?),
            (AsmcChain::J7(ch), AsmcConfig::Asmc7(c)) => AsmcController::Asmc7(build(ch, *c)?),
            (AsmcChain::J6(ch), AsmcConfig::Admittance6(c)) => {
                AsmcController::Admittance6(build(ch, *c)?)
            }
            (AsmcChain::J7(ch), AsmcConfig::Admittance7(c)) => {
                AsmcController::Admittance7(build(ch, *c)?)
            }
            _ => unreachable!("joint counts checked above"),
        };
        unsafe { boxed(out_controller, "out_controller", controller) }
    })
}

/// Free a controller (null: nothing).
///
/// # Safety
/// `controller` came from [`asmc_controller_new`] and is not used after.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_controller_free(controller: *mut AsmcController) {
    if !controller.is_null() {
        drop(unsafe { Box::from_raw(controller) });
    }
}

/// The pipeline of a sensor whose frame is the tool's, with no tool, no
/// bias and no filter, into `*pipeline`.
///
/// # Safety
/// `pipeline` points to a writable [`AsmcPipeline`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_pipeline_default(pipeline: *mut AsmcPipeline) -> AsmcStatus {
    guard(|| {
        let d = PipelineConfig::default();
        let mut rotation = [0.0; 9];
        rotation.copy_from_slice(d.mount_rotation.transpose().as_slice()); // row-major
        let value = AsmcPipeline {
            mount_rotation: rotation,
            mount_translation: [0.0; 3],
            tool_mass: 0.0,
            tool_com: [0.0; 3],
            gravity: [0.0, 0.0, -STANDARD_GRAVITY],
            bias: [0.0; 6],
            cutoff_hz: 0.0,
        };
        unsafe { out(pipeline, "pipeline", value) }
    })
}

/// The defaults into `*options`: no limits yet (set `max_acceleration`
/// and `dof`), no jerk limit, the default pipeline, the default ages, no tare.
///
/// # Safety
/// `options` points to a writable [`AsmcDriverOptions`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_driver_options_default(
    options: *mut AsmcDriverOptions,
) -> AsmcStatus {
    guard(|| {
        let mut pipeline = core::mem::MaybeUninit::<AsmcPipeline>::uninit();
        let status = unsafe { asmc_pipeline_default(pipeline.as_mut_ptr()) };
        debug_assert_eq!(status, AsmcStatus::Ok);
        let value = AsmcDriverOptions {
            max_acceleration: core::ptr::null(),
            max_jerk: core::ptr::null(),
            dof: 0,
            pipeline: unsafe { pipeline.assume_init() },
            max_state_age: 0.0,
            max_wrench_age: 0.0,
            tare_ticks: 0,
        };
        unsafe { out(options, "options", value) }
    })
}

fn driver_of<C: Controller<N> + Clone, const N: usize>(
    controller: &C,
    o: &AsmcDriverOptions,
) -> Result<Driver<C, N>> {
    check_dof(o.dof, N, "options.max_acceleration")?;
    let acceleration = unsafe { finite(o.max_acceleration, N, "options.max_acceleration") }?;
    let jerk = if o.max_jerk.is_null() {
        None
    } else {
        Some(SVector::from_column_slice(unsafe {
            finite(o.max_jerk, N, "options.max_jerk")
        }?))
    };
    let limits = CommandLimits::from_chain(
        controller.chain(),
        SVector::from_column_slice(acceleration),
        jerk,
    );
    let ts = controller.period();
    let mut config = DriverConfig::new(limits, PipelineConfig::from(&o.pipeline), ts);
    if o.max_state_age != 0.0 {
        config.max_state_age = o.max_state_age;
    }
    if o.max_wrench_age != 0.0 {
        config.max_wrench_age = o.max_wrench_age;
    }
    config.tare_ticks = o.tare_ticks;
    Driver::new(controller.clone(), config).map_err(bad_config)
}

/// The driver's tick around a copy of `controller` with `options` into
/// `*out_driver`.
///
/// # Safety
/// `controller` is a live handle; `options` a readable
/// [`AsmcDriverOptions`] whose arrays hold `dof` numbers; `out_driver`
/// points to writable storage for a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_driver_new(
    controller: *const AsmcController,
    options: *const AsmcDriverOptions,
    out_driver: *mut *mut AsmcDriver,
) -> AsmcStatus {
    guard(|| {
        let controller = unsafe { handle(controller, "controller") }?;
        let o = unsafe { handle(options, "options") }?;
        let driver = match controller {
            AsmcController::Asmc6(c) => AsmcDriver::Asmc6(driver_of(c, o)?),
            AsmcController::Asmc7(c) => AsmcDriver::Asmc7(driver_of(c, o)?),
            AsmcController::Admittance6(c) => AsmcDriver::Admittance6(driver_of(c, o)?),
            AsmcController::Admittance7(c) => AsmcDriver::Admittance7(driver_of(c, o)?),
        };
        unsafe { boxed(out_driver, "out_driver", driver) }
    })
}

/// `s` (of length `M`, checked by the caller) as a vector: one copy
/// (nalgebra's `from_column_slice` goes element by element through an
/// iterator: measured, half the ABI's cost of a tick).
fn vector<const M: usize>(s: &[f64]) -> SVector<f64, M> {
    let mut v = SVector::<f64, M>::zeros();
    v.as_mut_slice().copy_from_slice(s);
    v
}

/// The reading as the core's.
fn reading_of<const N: usize>(r: &AsmcReading) -> Result<Reading<N>> {
    check_dof(r.dof, N, "reading.q")?;
    let q = unsafe { slice(r.q, N, "reading.q") }?;
    let qd = unsafe { slice(r.qd, N, "reading.qd") }?;
    let wrench = vector::<6>(unsafe { slice(r.wrench, 6, "reading.wrench") }?);
    let reference = unsafe { slice(r.reference, 6, "reading.reference") }?;
    Ok(Reading {
        q: vector(q),
        qd: vector(qd),
        state_age: r.state_age,
        wrench: if r.wrench_at.is_null() {
            WrenchReading::Sensor(wrench)
        } else {
            WrenchReading::Base {
                wrench,
                at: vector::<3>(unsafe { slice(r.wrench_at, 3, "reading.wrench_at") }?),
            }
        },
        wrench_age: r.wrench_age,
        reference: Reference::Pose(vector::<6>(reference)),
    })
}

/// The first non-finite field of a reading, if any (looked for only once
/// the driver has stopped: it checks every number itself).
fn first_not_finite<const N: usize>(r: &Reading<N>) -> Option<&'static str> {
    let finite = |s: &[f64]| s.iter().all(|v| v.is_finite());
    let (wrench, at) = match &r.wrench {
        WrenchReading::Sensor(w) => (w, None),
        WrenchReading::Base { wrench, at } => (wrench, Some(at)),
    };
    let reference = match &r.reference {
        Reference::Pose(p) => finite(p.as_slice()),
        _ => true,
    };
    [
        ("reading.q", finite(r.q.as_slice())),
        ("reading.qd", finite(r.qd.as_slice())),
        ("reading.state_age", r.state_age.is_finite()),
        ("reading.wrench", finite(wrench.as_slice())),
        ("reading.wrench_at", at.is_none_or(|a| finite(a.as_slice()))),
        ("reading.wrench_age", r.wrench_age.is_finite()),
        ("reading.reference", reference),
    ]
    .into_iter()
    .find(|(_, ok)| !ok)
    .map(|(name, _)| name)
}

fn tick_one<C: Controller<N>, const N: usize>(
    d: &mut Driver<C, N>,
    r: &AsmcReading,
    t: &mut AsmcTick,
) -> Result<()> {
    let reading = reading_of::<N>(r)?;
    let tick = d.tick(&reading);
    t.fill(&tick);
    if matches!(tick.status, Status::Running | Status::Taring) {
        return Ok(());
    }
    match first_not_finite(&reading) {
        None => Ok(()),
        Some(name) => Err(Error::new(
            AsmcStatus::NotFinite,
            format!("{name}: not finite; the arm is stopping"),
        )),
    }
}

/// One cycle: the driver's tick on `reading` into `*tick` (send
/// `tick->command`). Allocation-free on `ASMC_STATUS_OK`.
/// `ASMC_STATUS_NOT_FINITE`: a NaN or infinite value in the reading (named
/// in the message); the tick ran and stops the arm (`tick` filled: send
/// it). Any other error: the tick did not run; `tick` holds the current
/// command (send it, or stop).
///
/// # Safety
/// `driver` is a live handle; `reading` a readable [`AsmcReading`] whose
/// arrays hold their lengths; `tick` a writable [`AsmcTick`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_driver_tick(
    driver: *mut AsmcDriver,
    reading: *const AsmcReading,
    tick: *mut AsmcTick,
) -> AsmcStatus {
    guard(|| {
        let driver = unsafe { handle_mut(driver, "driver") }?;
        let t = unsafe { handle_mut(tick, "tick") }?;
        let r = match unsafe { handle(reading, "reading") } {
            Ok(r) => r,
            Err(e) => {
                current(driver, t);
                return Err(e);
            }
        };
        let done = each!(AsmcDriver, driver, d => tick_one(d, r, t));
        if let Err(Error(code, _)) = &done
            && *code != AsmcStatus::NotFinite
        {
            current(driver, t);
        }
        done
    })
}

/// `t` holding the driver's current command (a tick that did not run).
fn current(driver: &AsmcDriver, t: &mut AsmcTick) {
    each!(AsmcDriver, driver, d => {
        let n = d.command().command().len();
        t.command = [0.0; ASMC_MAX_DOF];
        t.command[..n].copy_from_slice(d.command().command().as_slice());
        t.dof = n;
        t.status = status(&d.status());
        t.ran = false;
    });
}

/// Stop the arm: from the next tick the command ramps to rest.
///
/// # Safety
/// `driver` is a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_driver_stop(driver: *mut AsmcDriver) -> AsmcStatus {
    guard(|| {
        let driver = unsafe { handle_mut(driver, "driver") }?;
        each!(AsmcDriver, driver, d => d.stop());
        Ok(())
    })
}

/// After a stop, once at rest: clear it and start the controller over
/// (`ASMC_STATUS_REFUSED` while the command still ramps down).
///
/// # Safety
/// `driver` is a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_driver_restart(driver: *mut AsmcDriver) -> AsmcStatus {
    guard(|| {
        let driver = unsafe { handle_mut(driver, "driver") }?;
        each!(AsmcDriver, driver, d => d.restart()).map_err(|e| {
            Error::new(
                AsmcStatus::Refused,
                format!("restart: still ramping to rest (stopped: {e})"),
            )
        })
    })
}

/// Tare over the next `ticks` readings, the arm held at rest
/// (`ASMC_STATUS_REFUSED` in contact: lift off first).
///
/// # Safety
/// `driver` is a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_driver_tare(driver: *mut AsmcDriver, ticks: u32) -> AsmcStatus {
    guard(|| {
        let driver = unsafe { handle_mut(driver, "driver") }?;
        each!(AsmcDriver, driver, d => d.tare(ticks))
            .map_err(|e| Error::new(AsmcStatus::Refused, format!("tare: {e}")))
    })
}

/// Start from the velocity command the arm holds now (`dof` numbers, rad/s).
///
/// # Safety
/// `driver` is a live handle; `qd` `dof` readable numbers.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_driver_hold(
    driver: *mut AsmcDriver,
    qd: *const f64,
    dof: usize,
) -> AsmcStatus {
    guard(|| {
        let driver = unsafe { handle_mut(driver, "driver") }?;
        each!(AsmcDriver, driver, d => {
            check_dof(dof, d.command().command().len(), "qd")?;
            let qd = unsafe { finite(qd, dof, "qd") }?;
            d.hold(&SVector::from_column_slice(qd))
                .map_err(|e| Error::new(AsmcStatus::BadValue, format!("qd: {e}")))
        })
    })
}

/// Why the arm is stopped, as text into `reason` (room for `capacity`
/// bytes with the NUL; empty if it is not), its length into `*len`.
///
/// # Safety
/// `driver` is a live handle; `reason` `capacity` writable bytes; `len` a
/// writable `size_t`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_driver_stop_reason(
    driver: *const AsmcDriver,
    reason: *mut c_char,
    capacity: usize,
    len: *mut usize,
) -> AsmcStatus {
    guard(|| {
        let driver = unsafe { handle(driver, "driver") }?;
        let why =
            each!(AsmcDriver, driver, d => d.stopped()).map_or_else(String::new, |s| s.to_string());
        unsafe { text_out(reason, capacity, len, "reason", &why) }
    })
}

/// Free a driver (null: nothing).
///
/// # Safety
/// `driver` came from [`asmc_driver_new`] and is not used after.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn asmc_driver_free(driver: *mut AsmcDriver) {
    if !driver.is_null() {
        drop(unsafe { Box::from_raw(driver) });
    }
}
