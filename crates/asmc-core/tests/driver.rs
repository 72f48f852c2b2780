//! The driver's tick (`asmc_core::driver`): the same commands as the loop
//! written by hand, a raw sensor reading (tool weight, bias, a rotated
//! mount, a tilted tool) through its pipeline and tare, the stops (stale
//! streams, NaN, clock errors, requested) ramping to rest without a jump,
//! the tare's refusal in contact, base-frame wrenches, the config's errors,
//! and the trait's default `step_with` against the controllers' own.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

mod common;

use asmc_core::admittance::{Admittance, AdmittanceConfig};
use asmc_core::asmc::{Asmc, Config};
use asmc_core::command::{CommandLimits, VelocityCommand};
use asmc_core::driver::{Driver, DriverConfig, Reading, Status, Stop, Stream, WrenchReading};
use asmc_core::safety::{Fault, Safety};
use asmc_core::tick::{ForceTargets, Input, Output, Phase};
use asmc_core::wrench::{PipelineConfig, TareError, ToolLoad, from_base};
use asmc_core::{Chain, ConfigError, Controller};
use common::plant::{SURFACE_STIFFNESS, TILT_STIFFNESS, surface_wrench};
use common::sensor::sensor_reading;
use nalgebra::{Rotation3, SVector, Vector3, Vector6};

const TS: f64 = 0.02;

fn limits(chain: &Chain<7>) -> CommandLimits<7> {
    CommandLimits::from_chain(chain, SVector::repeat(8.0), None)
}

/// A velocity-commanded arm (the command integrates exactly) with its tool
/// above a spring surface, and a wrist sensor with a mount, a tool and a
/// bias: what a real driver would read.
struct Arm {
    chain: Chain<7>,
    q: SVector<f64, 7>,
    qd: SVector<f64, 7>,
    /// A point of the surface and its normal (out of it, towards the
    /// tool), base frame: the plane the tool starts perpendicular to.
    point: Vector3<f64>,
    normal: Vector3<f64>,
    sensor: PipelineConfig,
}

impl Arm {
    fn new(q: SVector<f64, 7>, gap: f64, sensor: PipelineConfig) -> Self {
        let chain = common::sawyer();
        let pose = chain.pose(&q).unwrap();
        let normal = -pose.rotation.matrix().column(2).into_owned();
        Self {
            chain,
            q,
            qd: SVector::zeros(),
            point: pose.position - gap * normal,
            normal,
            sensor,
        }
    }

    /// The environment's wrench on the tool (tool axes, the crate's
    /// convention), the truth: the plant's surface (`surface_wrench`),
    /// turned to this plane.
    fn environment(&self) -> Vector6<f64> {
        let k = self.chain.kinematics(&self.q, &self.qd).unwrap();
        // In a frame whose z is the plane's normal, the plane is level.
        let level = Rotation3::rotation_between(&self.normal, &Vector3::z()).unwrap();
        let mut k_level = k;
        k_level.pose.rotation = level * k.pose.rotation;
        k_level.pose.position = level * (k.pose.position - self.point);
        surface_wrench(&k_level, 0.0, SURFACE_STIFFNESS, TILT_STIFFNESS)
    }

    /// The sensor's raw reading (sensor axes, about its origin, the tool's
    /// weight and the bias in it).
    fn raw(&self) -> Vector6<f64> {
        let pose = self.chain.pose(&self.q).unwrap();
        let s = &self.sensor;
        sensor_reading(
            &pose.rotation,
            &pose.position,
            &Rotation3::from_matrix_unchecked(s.mount_rotation),
            &s.mount_translation,
            &s.load,
            &s.gravity,
            &self.environment(),
            &s.bias,
        )
    }

    fn reading(&self, hold: &Vector6<f64>) -> Reading<7> {
        Reading::new(self.q, self.qd, WrenchReading::Sensor(self.raw()), *hold)
    }

    /// A reading from a sensor that reports the environment's wrench on
    /// the tool exactly (no tool, no bias, in tool axes).
    fn ideal_reading(&self, hold: &Vector6<f64>) -> Reading<7> {
        let w = self.environment();
        Reading::new(self.q, self.qd, WrenchReading::Sensor(w), *hold)
    }

    fn send(&mut self, command: &SVector<f64, 7>) {
        self.qd = *command;
        self.q += command * TS;
    }

    fn hold(&self) -> Vector6<f64> {
        self.chain.pose(&self.q).unwrap().to_vector()
    }
}

/// A sensor mounted 30° about tool z, 60 mm above the tool frame, with a
/// 0.35 kg tool whose centre of mass is off its axis, and a bias.
fn real_sensor() -> PipelineConfig {
    PipelineConfig {
        mount_rotation: *Rotation3::from_axis_angle(
            &Vector3::z_axis(),
            std::f64::consts::FRAC_PI_6,
        )
        .matrix(),
        mount_translation: Vector3::new(0.0, 0.0, -0.06),
        load: ToolLoad {
            mass: 0.35,
            com: Vector3::new(0.004, -0.002, 0.03),
        },
        bias: Vector6::new(1.2, -0.8, 2.5, 0.03, -0.02, 0.01),
        ..PipelineConfig::default()
    }
}

fn sawyer_driver(pipeline: PipelineConfig) -> Driver<Asmc<7>, 7> {
    sawyer_driver_within(pipeline, 8.0)
}

/// With the acceleration limit `amax`, rad/s².
fn sawyer_driver_within(pipeline: PipelineConfig, amax: f64) -> Driver<Asmc<7>, 7> {
    let chain = common::sawyer();
    let ctl = Asmc::new(chain.clone(), Config::sawyer()).unwrap();
    let limits = CommandLimits::from_chain(&chain, SVector::repeat(amax), None);
    Driver::new(ctl, DriverConfig::new(limits, pipeline, TS)).unwrap()
}

/// The slow acceleration limit of the stop tests, rad/s² (a stop takes a
/// few ticks).
const SLOW: f64 = 0.2;

#[test]
fn the_driver_sends_what_the_loop_written_by_hand_sends() {
    let chain = common::sawyer();
    let config = Config::sawyer();
    let mut by_hand = Asmc::new(chain.clone(), config).unwrap();
    let mut command = VelocityCommand::new(limits(&chain), TS).unwrap();
    let mut driver = sawyer_driver(PipelineConfig::default());
    // A sensor in the tool frame with nothing on it: the raw reading is the
    // environment's wrench.
    let mut arm = Arm::new(config.posture.q0, 0.01, PipelineConfig::default());
    let hold = arm.hold();
    let mut contact = 0;
    for tick in 0..400 {
        let t = driver.tick(&arm.ideal_reading(&hold));
        assert_eq!(t.status, Status::Running, "tick {tick}");
        let w = arm.environment();
        let out = by_hand.step(&Input::new(arm.q, arm.qd, w, hold)).unwrap();
        let expected = *command.update(&out.qdd).unwrap();
        assert_eq!(t.command, expected, "tick {tick}");
        assert_eq!(t.wrench, Some(w));
        assert_eq!(t.output, Some(out));
        contact += usize::from(out.diagnostics.phase == Phase::Contact);
        arm.send(&t.command);
    }
    assert!(contact > 200, "{contact} ticks in contact");
}

#[test]
fn a_raw_reading_with_a_tilted_tool_is_tared_and_compensated() {
    let config = Config::sawyer();
    let mut q0 = config.posture.q0;
    q0[5] += 20f64.to_radians(); // the tool 20° off the surface's normal
    let mut arm = Arm::new(q0, 0.01, real_sensor());
    let tilt = arm.chain.pose(&q0).unwrap().rotation.matrix()[(2, 2)];
    assert!((-tilt).acos().to_degrees() > 15.0);
    // The driver knows the tool (mass, centre of mass, mount) but not the
    // bias: it tares over 25 readings at rest first.
    let known = PipelineConfig {
        bias: Vector6::zeros(),
        ..real_sensor()
    };
    let chain = common::sawyer();
    let ctl = Asmc::new(chain.clone(), config).unwrap();
    let mut dc = DriverConfig::new(limits(&chain), known, TS);
    dc.tare_ticks = 25;
    let mut driver = Driver::new(ctl, dc).unwrap();
    let hold = arm.hold();
    let mut worst = 0.0f64;
    let mut fz = Vec::new();
    for tick in 0..600 {
        let t = driver.tick(&arm.reading(&hold));
        if tick < 25 {
            assert_eq!(t.status, Status::Taring, "tick {tick}");
            assert_eq!(t.command, SVector::<f64, 7>::zeros());
            continue;
        }
        assert_eq!(t.status, Status::Running, "tick {tick}: {:?}", t.status);
        let w = t.wrench.unwrap();
        worst = worst.max((w - arm.environment()).amax());
        fz.push(w[2]);
        arm.send(&t.command);
    }
    assert!(
        (driver.pipeline().config().bias - real_sensor().bias).amax() < 1e-9,
        "the tare's bias {}",
        driver.pipeline().config().bias
    );
    assert!(worst < 1e-9, "the wrench it read is {worst} off the truth");
    let last = &fz[fz.len() - 100..];
    let mean = last.iter().sum::<f64>() / last.len() as f64;
    assert!((mean - config.targets.fz_ref).abs() < 0.5, "Fz {mean}");

    // The same readings taken as the tool wrench (no pipeline): the tool's
    // weight pulls along tool z and the controller stops the arm.
    let mut arm = Arm::new(q0, 0.01, real_sensor());
    let mut driver = sawyer_driver(PipelineConfig::default());
    let t = driver.tick(&arm.reading(&hold));
    arm.send(&t.command);
    assert!(
        matches!(
            t.status,
            Status::Stopped(Stop::Fault(Fault::Pull { .. }))
                | Status::Stopping(Stop::Fault(Fault::Pull { .. }))
        ),
        "{:?} (raw Fz {})",
        t.status,
        arm.raw()[2]
    );
}

/// Runs `driver` on `arm` for `ticks`, with `spoil` making a bad reading
/// from tick `from` on; the ticks after it.
fn run_until_bad(
    driver: &mut Driver<Asmc<7>, 7>,
    arm: &mut Arm,
    from: usize,
    spoil: impl Fn(&mut Reading<7>),
) -> Vec<asmc_core::driver::Tick<7>> {
    let hold = arm.hold();
    let mut after = Vec::new();
    for tick in 0..from + 40 {
        let mut r = arm.reading(&hold);
        if tick >= from {
            spoil(&mut r);
        }
        let t = driver.tick(&r);
        if tick >= from {
            after.push(t);
        } else {
            assert_eq!(t.status, Status::Running);
        }
        arm.send(&t.command);
    }
    after
}

/// The commands of a stop ramp to rest within the acceleration limit and
/// stay there; the stop is `expected`.
fn assert_ramp(before: &SVector<f64, 7>, ticks: &[asmc_core::driver::Tick<7>], expected: Stop) {
    let mut prev = *before;
    let mut moving = prev.iter().any(|v| *v != 0.0);
    assert!(moving, "the arm was at rest already");
    let mut ramp = 0;
    for (i, t) in ticks.iter().enumerate() {
        assert!(t.command.iter().all(|v| v.is_finite()));
        let step = (t.command - prev).amax();
        assert!(step <= SLOW * TS * (1.0 + 1e-9), "tick {i}: step {step}");
        assert!(
            t.command
                .abs()
                .iter()
                .zip(prev.abs().iter())
                .all(|(a, b)| a <= b)
        );
        let stop = match t.status {
            Status::Stopping(s) => {
                assert!(moving);
                ramp += 1;
                s
            }
            Status::Stopped(s) => {
                assert_eq!(t.command, SVector::<f64, 7>::zeros());
                moving = false;
                s
            }
            s => panic!("tick {i}: {s:?}"),
        };
        assert_eq!(format!("{stop:?}"), format!("{expected:?}"));
        prev = t.command;
    }
    assert!(!moving, "not at rest after {} ticks", ticks.len());
    assert!(ramp >= 2, "a ramp of {ramp} ticks: no test of its steps");
}

/// The driver and the arm after 150 ticks of pressing (moving: level 1
/// holds the force, level 2 follows a small offset).
fn pressing() -> (Driver<Asmc<7>, 7>, Arm) {
    let config = Config::sawyer();
    let mut arm = Arm::new(config.posture.q0, 0.01, PipelineConfig::default());
    let mut driver = sawyer_driver_within(PipelineConfig::default(), SLOW);
    let mut hold = arm.hold();
    hold[0] += 0.02;
    for _ in 0..150 {
        let t = driver.tick(&Reading::new(
            arm.q,
            arm.qd,
            WrenchReading::Sensor(arm.raw()),
            hold,
        ));
        assert_eq!(t.status, Status::Running);
        arm.send(&t.command);
    }
    (driver, arm)
}

#[test]
fn a_stale_stream_ramps_the_arm_to_rest() {
    for (stream, age) in [
        (Stream::State, 0.5),
        (Stream::Wrench, 0.041),
        (Stream::State, -0.001),
        (Stream::Wrench, f64::NAN),
    ] {
        let (mut driver, mut arm) = pressing();
        let before = *driver.command().command();
        let ticks = run_until_bad(&mut driver, &mut arm, 0, |r| match stream {
            Stream::State => r.state_age = age,
            Stream::Wrench => r.wrench_age = age,
        });
        assert_ramp(
            &before,
            &ticks,
            Stop::Stale {
                stream,
                age,
                limit: 2.0 * TS,
            },
        );
        assert!(driver.stopped().is_some());
    }
    // Within the limit, nothing happens.
    let (mut driver, mut arm) = pressing();
    let after = run_until_bad(&mut driver, &mut arm, 0, |r| {
        r.state_age = 0.039;
        r.wrench_age = 0.0;
    });
    assert!(after.iter().all(|t| t.status == Status::Running));
}

#[test]
fn a_nan_anywhere_is_a_controlled_stop() {
    type Spoil = fn(&mut Reading<7>);
    let cases: [(&str, Spoil); 4] = [
        ("q", |r| r.q[3] = f64::NAN),
        ("qd", |r| r.qd[0] = f64::INFINITY),
        ("wrench", |r| {
            r.wrench = WrenchReading::Sensor(Vector6::repeat(f64::NAN))
        }),
        ("wrench", |r| {
            r.wrench = WrenchReading::Base {
                wrench: Vector6::repeat(f64::NAN),
                at: Vector3::zeros(),
            }
        }),
    ];
    for (field, spoil) in cases {
        let (mut driver, mut arm) = pressing();
        let before = *driver.command().command();
        let ticks = run_until_bad(&mut driver, &mut arm, 0, spoil);
        let index = match field {
            "q" => 3,
            _ => 0,
        };
        assert_ramp(
            &before,
            &ticks,
            Stop::Fault(Fault::NonFinite { field, index }),
        );
    }
}

#[test]
fn a_requested_stop_ramps_down_and_a_restart_waits_for_rest() {
    let (mut driver, mut arm) = pressing();
    let before = *driver.command().command();
    driver.stop();
    let hold = arm.hold();
    let t = driver.tick(&arm.reading(&hold));
    assert_eq!(t.status, Status::Stopping(Stop::Requested));
    assert_eq!(driver.restart(), Err(Stop::Requested));
    arm.send(&t.command);
    let rest = run_until_bad(&mut driver, &mut arm, 0, |_| {});
    assert_ramp(&before, &[&[t][..], &rest[..]].concat(), Stop::Requested);
    driver.restart().unwrap();
    assert_eq!(driver.controller().phase(), Phase::Approach);
    let t = driver.tick(&arm.reading(&hold));
    assert_eq!(t.status, Status::Running);
    // From rest, within the acceleration limit.
    assert!(t.command.amax() <= SLOW * TS * (1.0 + 1e-12));
}

#[test]
fn a_tare_is_refused_in_contact_and_holds_the_arm_out_of_it() {
    let (mut driver, mut arm) = pressing();
    assert_eq!(driver.controller().phase(), Phase::Contact);
    assert_eq!(driver.tare(10), Err(TareError::InContact));
    assert!(!driver.taring());
    // Lifted off (the surface gone): back in the approach, a tare is
    // allowed; the arm is held at rest while it reads, then the controller
    // starts over.
    arm.point -= 0.2 * arm.normal;
    let hold = arm.hold();
    let mut ticks = 0;
    while driver.controller().phase() == Phase::Contact {
        arm.send(&driver.tick(&arm.reading(&hold)).command);
        ticks += 1;
        assert!(ticks < 200, "never lifted off");
    }
    driver.tare(10).unwrap();
    let mut prev = *driver.command().command();
    for i in 0..10 {
        let t = driver.tick(&arm.reading(&hold));
        assert_eq!(t.status, Status::Taring, "tick {i}");
        assert!((t.command - prev).amax() <= SLOW * TS * (1.0 + 1e-9));
        prev = t.command;
        arm.send(&t.command);
    }
    assert!(!driver.taring());
    assert!(driver.pipeline().config().bias.amax() < 1e-6);
    assert_eq!(driver.tick(&arm.reading(&hold)).status, Status::Running);
}

#[test]
fn a_base_frame_wrench_is_moved_to_the_tool() {
    let config = Config::sawyer();
    let mut arm = Arm::new(config.posture.q0, 0.01, PipelineConfig::default());
    let mut driver = sawyer_driver(PipelineConfig::default());
    let hold = arm.hold();
    for _ in 0..100 {
        // A Franka-like estimate: the environment's wrench in base axes
        // about a point 0.1 m up the tool axis (the flange).
        let pose = arm.chain.pose(&arm.q).unwrap();
        let w = arm.environment();
        let (f, t) = (
            pose.rotation * Vector3::new(w[0], w[1], w[2]),
            pose.rotation * Vector3::new(w[3], w[4], w[5]),
        );
        let at = pose.position + pose.rotation * Vector3::new(0.0, 0.0, -0.1);
        // About `at`: τ_at = τ_o + (o − at) × f.
        let t_at = t + (pose.position - at).cross(&f);
        let base = Vector6::new(f[0], f[1], f[2], t_at[0], t_at[1], t_at[2]);
        assert!((from_base(&base, &at, &pose.rotation, &pose.position) - w).amax() < 1e-12);
        let r = Reading::new(
            arm.q,
            arm.qd,
            WrenchReading::Base { wrench: base, at },
            hold,
        );
        let tick = driver.tick(&r);
        assert_eq!(tick.status, Status::Running);
        assert!((tick.wrench.unwrap() - w).amax() < 1e-12);
        arm.send(&tick.command);
    }
}

#[test]
fn bad_driver_configs_name_their_field() {
    let chain = common::sawyer();
    let field = |f: &dyn Fn(&mut DriverConfig<7>)| -> &'static str {
        let mut c = DriverConfig::new(limits(&chain), real_sensor(), TS);
        f(&mut c);
        let ctl = Asmc::new(chain.clone(), Config::sawyer()).unwrap();
        let e: ConfigError = Driver::new(ctl, c).expect_err("refused");
        e.field
    };
    assert_eq!(field(&|c| c.pipeline.load.mass = -0.1), "load.mass");
    assert_eq!(
        field(&|c| c.pipeline.mount_rotation[(0, 1)] = 0.2),
        "mount_rotation"
    );
    assert_eq!(
        field(&|c| c.pipeline.mount_rotation = -c.pipeline.mount_rotation),
        "mount_rotation"
    );
    assert_eq!(field(&|c| c.max_state_age = 0.0), "max_state_age");
    assert_eq!(field(&|c| c.max_wrench_age = f64::NAN), "max_wrench_age");
    assert_eq!(
        field(&|c| c.command.acceleration[2] = 0.0),
        "command.acceleration"
    );
    // The pipeline's filter must be below the controller's Nyquist rate
    // (its ts is the controller's, whatever the config said).
    assert_eq!(
        field(&|c| {
            c.pipeline.ts = 0.001;
            c.pipeline.cutoff_hz = Some(100.0);
        }),
        "cutoff_hz"
    );
}

/// A controller that implements only what the trait requires (so it gets
/// the trait's default `step_with`).
struct Plain<C>(C);

impl<C: Controller<7>> Controller<7> for Plain<C> {
    type Config = C::Config;
    fn new(chain: Chain<7>, config: C::Config) -> Result<Self, ConfigError> {
        C::new(chain, config).map(Plain)
    }
    fn step(&mut self, input: &Input<7>) -> Result<Output<7>, Fault> {
        self.0.step(input)
    }
    fn reset(&mut self) {
        self.0.reset();
    }
    fn phase(&self) -> Phase {
        self.0.phase()
    }
    fn chain(&self) -> &Chain<7> {
        self.0.chain()
    }
    fn config(&self) -> &C::Config {
        self.0.config()
    }
    fn period(&self) -> f64 {
        self.0.period()
    }
    fn safety(&self) -> &Safety {
        self.0.safety()
    }
    fn force_targets(&self) -> ForceTargets {
        self.0.force_targets()
    }
}

/// The commands of `ticks` ticks of a driver around `ctl` on the tilted
/// arm with the real sensor.
fn commands<C: Controller<7>>(ctl: C, ticks: usize) -> Vec<SVector<f64, 7>> {
    let chain = common::sawyer();
    let mut q0 = Config::sawyer().posture.q0;
    q0[5] += 0.2;
    let mut arm = Arm::new(q0, 0.01, real_sensor());
    let mut driver =
        Driver::new(ctl, DriverConfig::new(limits(&chain), real_sensor(), TS)).unwrap();
    let hold = arm.hold();
    (0..ticks)
        .map(|_| {
            let t = driver.tick(&arm.reading(&hold));
            assert_eq!(t.status, Status::Running);
            arm.send(&t.command);
            t.command
        })
        .collect()
}

#[test]
fn the_traits_default_step_with_gives_the_controllers_own_ticks() {
    let chain = common::sawyer();
    let asmc = || Asmc::new(chain.clone(), Config::sawyer()).unwrap();
    assert_eq!(commands(asmc(), 300), commands(Plain(asmc()), 300));
    let mut cac_config = AdmittanceConfig::paper();
    cac_config.posture = Config::sawyer().posture;
    let cac = || Admittance::new(chain.clone(), cac_config).unwrap();
    assert_eq!(commands(cac(), 300), commands(Plain(cac()), 300));
}

#[test]
fn a_frozen_raw_reading_is_caught_before_the_pipeline_hides_it() {
    // The tool's weight compensated at a moving orientation: a stalled raw
    // stream would come out of the pipeline changing every tick.
    let config = Config::sawyer();
    let mut arm = Arm::new(config.posture.q0, 0.01, real_sensor());
    let mut driver = sawyer_driver_within(real_sensor(), SLOW);
    let mut hold = arm.hold();
    hold[0] += 0.02;
    for _ in 0..150 {
        let t = driver.tick(&arm.reading(&hold));
        assert_eq!(t.status, Status::Running);
        arm.send(&t.command);
    }
    let frozen = arm.raw();
    let frozen_ticks = config.safety.frozen_ticks as usize;
    let mut wrenches = Vec::new();
    for tick in 0..=frozen_ticks {
        let r = Reading::new(arm.q, arm.qd, WrenchReading::Sensor(frozen), hold);
        let t = driver.tick(&r);
        arm.send(&t.command);
        if tick < frozen_ticks {
            assert_eq!(t.status, Status::Running, "tick {tick}");
            wrenches.push(t.wrench.unwrap());
        } else {
            assert!(
                matches!(
                    t.status,
                    Status::Stopping(Stop::Fault(Fault::Frozen { ticks: 10 }))
                        | Status::Stopped(Stop::Fault(Fault::Frozen { ticks: 10 }))
                ),
                "{:?}",
                t.status
            );
        }
    }
    // What the controller read did change: its own check could not see it.
    assert!(wrenches.windows(2).any(|w| w[0] != w[1]));
}
