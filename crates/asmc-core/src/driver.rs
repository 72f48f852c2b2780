//! The driver's tick: what every robot driver does each cycle, in one type.
//! A [`Driver`] owns a controller (any [`Controller`]), the
//! [`WrenchPipeline`] of its sensor and the arm's [`VelocityCommand`]; the
//! driver program keeps its own clock and I/O and calls
//! [`Driver::tick`] once a control period with what it read:
//!
//! 1. **Ages.** The joint state and the wrench each come with their age
//!    (s since they were measured, on the driver's clock). One older than
//!    [`DriverConfig::max_state_age`] or [`DriverConfig::max_wrench_age`]
//!    — or negative, or NaN: a clock error — stops the arm
//!    ([`Stop::Stale`]): a command built from an old state is a command for
//!    where the arm was.
//! 2. **Tare** (if one is under way, [`Driver::tare`]): the arm is held at
//!    rest while the readings fill a [`Tare`]; its bias goes into the
//!    pipeline and the controller starts over.
//! 3. **Wrench.** A sensor's raw reading ([`WrenchReading::Sensor`]) goes
//!    through the pipeline (bias, the tool's weight at this tick's
//!    orientation, sensor → tool frame, low-pass); a base-frame wrench
//!    ([`WrenchReading::Base`], a Franka's or a UR's estimate) is moved to
//!    the tool frame ([`from_base`]) and low-passed. The orientation is the
//!    one the controller's tick computes ([`Controller::step_with`]), so
//!    the kinematics run once.
//! 4. **Controller** step: `q̈c`, or a [`Fault`]. Before it, the reading
//!    itself is checked for a stalled stream ([`Fault::Frozen`] after the
//!    controller's [`Safety::frozen_ticks`](crate::safety::Safety::frozen_ticks)
//!    repeats): through the pipeline a frozen raw reading changes with the
//!    orientation, so the controller's own check would miss it.
//! 5. **Command**: `q̈c` integrated into the joint velocity command within
//!    the joints' limits; on any stop ([`Stop`]: a fault, a stale stream,
//!    [`Driver::stop`]) the command ramps to rest within the same limits,
//!    tick by tick, and stays there until [`Driver::restart`]. The command
//!    never jumps and is never NaN.
//!
//! No allocation, no system call, `no_std`.
//!
//! ```
//! # #[cfg(feature = "std")] {
//! use asmc_core::Chain;
//! use asmc_core::asmc::{Asmc, Config};
//! use asmc_core::command::CommandLimits;
//! use asmc_core::driver::{Driver, DriverConfig, Reading, Status, Stop, WrenchReading};
//! use asmc_core::wrench::PipelineConfig;
//! use nalgebra::{SVector, Vector6};
//!
//! let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
//! let chain = Chain::<7>::from_urdf_file(urdf, "right_arm_base_link", "tool_tip")?;
//! let config = Config::sawyer();
//! let limits = CommandLimits::from_chain(&chain, SVector::repeat(8.0), None);
//! let ctl = Asmc::new(chain.clone(), config)?;
//! let mut driver = Driver::new(ctl, DriverConfig::new(limits, PipelineConfig::default(), config.ts))?;
//! let q = config.posture.q0;
//! let pose = chain.pose(&q)?;
//! let mut reading = Reading::new(q, SVector::zeros(), WrenchReading::Sensor(Vector6::zeros()), pose.to_vector());
//! let tick = driver.tick(&reading);
//! assert_eq!(tick.status, Status::Running);
//! // The joint state stopped coming: 0.5 s old.
//! reading.state_age = 0.5;
//! let tick = driver.tick(&reading);
//! assert!(matches!(tick.status, Status::Stopping(Stop::Stale { .. }) | Status::Stopped(Stop::Stale { .. })));
//! assert!(tick.command.iter().all(|v| v.is_finite()));
//! # }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use core::fmt;

use nalgebra::{SVector, Vector3, Vector6};

use crate::Controller;
use crate::command::{CommandLimits, VelocityCommand};
use crate::error::{ConfigError, check};
use crate::safety::{Fault, Stall, check_finite};
use crate::tick::{Input, Output, Phase, Reference};
use crate::wrench::{PipelineConfig, Tare, TareError, WrenchPipeline, from_base};

/// What a [`Driver`] is built with (besides its controller).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriverConfig<const N: usize> {
    /// The velocity command's limits.
    pub command: CommandLimits<N>,
    /// The sensor's pipeline; its period `ts` is set to the controller's.
    pub pipeline: PipelineConfig,
    /// Oldest joint state a tick may use, s (> 0).
    pub max_state_age: f64,
    /// Oldest wrench a tick may use, s (> 0).
    pub max_wrench_age: f64,
    /// Readings at rest to tare over before the controller's first tick
    /// (0: no tare, the pipeline's bias as given).
    pub tare_ticks: u32,
}

impl<const N: usize> DriverConfig<N> {
    /// `command` and `pipeline` with the default ages for a controller of
    /// period `ts` (two periods each: a state two ticks old means the
    /// command is built for where the arm was a tick ago, and the
    /// simulation's stale-state loop already breaks the lateral bound,
    /// `docs/lateral-force-bound.md`) and no tare.
    pub fn new(command: CommandLimits<N>, pipeline: PipelineConfig, ts: f64) -> Self {
        Self {
            command,
            pipeline,
            max_state_age: 2.0 * ts,
            max_wrench_age: 2.0 * ts,
            tare_ticks: 0,
        }
    }

    /// Every field usable (the pipeline's and the command's own checks, ages
    /// finite and > 0).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.command.validate()?;
        self.pipeline.validate()?;
        for (name, age) in [
            ("max_state_age", self.max_state_age),
            ("max_wrench_age", self.max_wrench_age),
        ] {
            check(age.is_finite() && age > 0.0, name, "finite and > 0 s", age)?;
        }
        Ok(())
    }
}

/// The wrench a driver read this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WrenchReading {
    /// A wrist sensor's raw reading: sensor axes, about the sensor's
    /// origin, with the tool's weight and the bias in it (N, N·m). It goes
    /// through the whole [`WrenchPipeline`].
    Sensor(Vector6<f64>),
    /// The environment's wrench on the robot in the base frame, about the
    /// point `at` (base frame, m): a Franka's `O_F_ext_hat_K` (about the
    /// flange or the stiffness frame's origin), a UR's TCP force (about
    /// the TCP). Already free of the tool's weight and of a bias (the robot
    /// estimated them): moved to the tool frame ([`from_base`]) and
    /// low-passed only.
    Base {
        /// `[f; τ]`, base axes, N and N·m.
        wrench: Vector6<f64>,
        /// The point τ is about, base frame, m.
        at: Vector3<f64>,
    },
}

/// What a driver read this cycle, with the ages of its two streams.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading<const N: usize> {
    /// Joint positions, rad.
    pub q: SVector<f64, N>,
    /// Joint velocities, rad/s.
    pub qd: SVector<f64, N>,
    /// How old `q`, `qd` are, s (≥ 0; the driver's clock).
    pub state_age: f64,
    /// The wrench.
    pub wrench: WrenchReading,
    /// How old the wrench is, s (≥ 0).
    pub wrench_age: f64,
    /// The reference.
    pub reference: Reference,
}

impl<const N: usize> Reading<N> {
    /// A fresh reading (both ages 0) with a pose reference.
    pub fn new(
        q: SVector<f64, N>,
        qd: SVector<f64, N>,
        wrench: WrenchReading,
        pose: Vector6<f64>,
    ) -> Self {
        Self {
            q,
            qd,
            state_age: 0.0,
            wrench,
            wrench_age: 0.0,
            reference: Reference::Pose(pose),
        }
    }
}

/// A stream a driver reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// The joint state.
    State,
    /// The wrench.
    Wrench,
}

/// Why the driver stopped the arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// The controller's tick gave no command.
    Fault(Fault),
    /// A reading older than its limit, or with an age that is negative or
    /// NaN (a clock error).
    Stale {
        /// Which one.
        stream: Stream,
        /// Its age, s.
        age: f64,
        /// The limit, s.
        limit: f64,
    },
    /// [`Driver::stop`] was called.
    Requested,
}

impl fmt::Display for Stop {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Fault(fault) => write!(f, "{fault}"),
            Self::Stale { stream, age, limit } => {
                let name = match stream {
                    Stream::State => "joint state",
                    Stream::Wrench => "wrench",
                };
                write!(
                    f,
                    "the {name} is {age} s old, outside [0, {limit}] s: the stream is stale (or the clock is wrong); stop the arm"
                )
            }
            Self::Requested => write!(f, "stop requested"),
        }
    }
}

impl core::error::Error for Stop {}

/// Where a driver is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Status {
    /// Holding the arm at rest while a tare takes readings.
    Taring,
    /// The controller ran and its command was sent.
    Running,
    /// Ramping the command to rest after a stop.
    Stopping(Stop),
    /// At rest after a stop, until [`Driver::restart`].
    Stopped(Stop),
}

/// One cycle's result: send `command` to the arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick<const N: usize> {
    /// The joint velocity command, rad/s: within the limits, never NaN.
    pub command: SVector<f64, N>,
    /// Where the driver is after this cycle.
    pub status: Status,
    /// The controller's output, when it ran.
    pub output: Option<Output<N>>,
    /// The wrench the controller read (tool frame, crate conventions), when
    /// it ran.
    pub wrench: Option<Vector6<f64>>,
}

/// The driver's tick around a controller `C` of an arm of `N` joints (see
/// the [module docs](self)).
#[derive(Debug, Clone)]
pub struct Driver<C: Controller<N>, const N: usize> {
    controller: C,
    pipeline: WrenchPipeline,
    command: VelocityCommand<N>,
    max_state_age: f64,
    max_wrench_age: f64,
    tare: Option<Tare>,
    stop: Option<Stop>,
    /// Whether the controller has run since it was (re)started.
    started: bool,
    /// Repeats of the wrench as read (before the pipeline).
    stall: Stall,
}

impl<C: Controller<N>, const N: usize> Driver<C, N> {
    /// A driver for `controller`, at rest; the pipeline runs at the
    /// controller's period. A bad field is a [`ConfigError`] naming it.
    pub fn new(controller: C, config: DriverConfig<N>) -> Result<Self, ConfigError> {
        let mut config = config;
        let ts = controller.period();
        config.pipeline.ts = ts;
        config.validate()?;
        let tare = match config.tare_ticks {
            0 => None,
            n => Some(Tare::new(n)?),
        };
        Ok(Self {
            pipeline: WrenchPipeline::new(config.pipeline)?,
            command: VelocityCommand::new(config.command, ts)?,
            controller,
            max_state_age: config.max_state_age,
            max_wrench_age: config.max_wrench_age,
            tare,
            stop: None,
            started: false,
            stall: Stall::default(),
        })
    }

    /// Start from the velocity command the arm holds now (rad/s; at rest:
    /// zeros). A non-finite element is a [`Fault::NonFinite`].
    pub fn hold(&mut self, qd: &SVector<f64, N>) -> Result<(), Fault> {
        self.command.hold(qd)
    }

    /// One cycle (call it every [`Controller::period`]); see the
    /// [module docs](self).
    pub fn tick(&mut self, reading: &Reading<N>) -> Tick<N> {
        if self.stop.is_none() {
            self.stop = self.stale(reading);
        }
        if let Some(stop) = self.stop {
            return self.stopping(stop);
        }
        if let Some(tare) = &mut self.tare {
            return match take_tare(tare, &mut self.pipeline, &self.controller, reading) {
                Err(fault) => self.fail(Stop::Fault(fault)),
                Ok(done) => {
                    if done {
                        self.tare = None;
                        self.controller.reset();
                        self.started = false;
                        self.stall = Stall::default();
                    }
                    self.idle(Status::Taring)
                }
            };
        }
        // A stalled stream, on the reading itself: compensated at a moving
        // orientation a frozen raw reading would not repeat.
        let read = match &reading.wrench {
            WrenchReading::Sensor(w) | WrenchReading::Base { wrench: w, .. } => w,
        };
        match self.stall.next(read, self.controller.safety().frozen_ticks) {
            Ok(stall) => self.stall = stall,
            Err(fault) => return self.fail(Stop::Fault(fault)),
        }
        let input = Input {
            q: reading.q,
            qd: reading.qd,
            wrench: Vector6::zeros(),
            reference: reading.reference,
        };
        let pipeline = &mut self.pipeline;
        let wrench = &mut None;
        let out = self.controller.step_with(&input, |pose| {
            let w = match &reading.wrench {
                WrenchReading::Sensor(raw) => {
                    // Named as the driver's caller knows it.
                    check_finite(raw.as_slice(), "wrench")?;
                    pipeline.update(raw, &pose.rotation)?
                }
                WrenchReading::Base { wrench, at } => {
                    check_finite(wrench.as_slice(), "wrench")?;
                    check_finite(at.as_slice(), "wrench_point")?;
                    pipeline.filter(&from_base(wrench, at, &pose.rotation, &pose.position))
                }
            };
            *wrench = Some(w);
            Ok(w)
        });
        let output = match out {
            Ok(output) => output,
            Err(fault) => return self.fail(Stop::Fault(fault)),
        };
        self.started = true;
        match self.command.update(&output.qdd) {
            Ok(command) => Tick {
                command: *command,
                status: Status::Running,
                output: Some(output),
                wrench: *wrench,
            },
            Err(fault) => self.fail(Stop::Fault(fault)),
        }
    }

    /// Stop the arm: from the next tick the command ramps to rest.
    pub fn stop(&mut self) {
        self.stop.get_or_insert(Stop::Requested);
    }

    /// Tare over the next `ticks` readings (≥ 1), the arm held at rest; the
    /// controller then starts over. Out of contact only: before the
    /// controller's first tick, or in its [`Phase::Approach`] (re-taring in
    /// contact would step the force error and the command:
    /// [`TareError::InContact`]). Taring is for sensor readings
    /// ([`WrenchReading::Sensor`]); a base-frame wrench ends it with the bias
    /// unchanged.
    pub fn tare(&mut self, ticks: u32) -> Result<(), TareError> {
        if self.started && self.controller.phase() == Phase::Contact {
            return Err(TareError::InContact);
        }
        self.tare = Some(Tare::new(ticks.max(1)).map_err(|_| TareError::NonFinite)?);
        Ok(())
    }

    /// After a stop, once at rest: clear the stop and start the controller
    /// over ([`Controller::reset`]). Refused (with the stop) while the
    /// command is still ramping down.
    pub fn restart(&mut self) -> Result<(), Stop> {
        if let Some(stop) = self.stop
            && !self.command.at_rest()
        {
            return Err(stop);
        }
        self.stop = None;
        self.controller.reset();
        self.pipeline.reset();
        self.started = false;
        self.stall = Stall::default();
        Ok(())
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The wrench pipeline.
    pub fn pipeline(&self) -> &WrenchPipeline {
        &self.pipeline
    }

    /// The velocity command.
    pub fn command(&self) -> &VelocityCommand<N> {
        &self.command
    }

    /// Where the driver is: what the next [`tick`](Driver::tick) starts
    /// from (a stop not yet ramped down is [`Status::Stopping`]).
    pub fn status(&self) -> Status {
        match (self.stop, &self.tare) {
            (Some(stop), _) if self.command.at_rest() => Status::Stopped(stop),
            (Some(stop), _) => Status::Stopping(stop),
            (None, Some(_)) => Status::Taring,
            (None, None) => Status::Running,
        }
    }

    /// Why the arm is stopped, if it is.
    pub fn stopped(&self) -> Option<Stop> {
        self.stop
    }

    /// Whether a tare is under way.
    pub fn taring(&self) -> bool {
        self.tare.is_some()
    }

    /// [`Stop::Stale`] for the first stream whose age is outside
    /// `[0, limit]` (NaN included).
    fn stale(&self, r: &Reading<N>) -> Option<Stop> {
        [
            (Stream::State, r.state_age, self.max_state_age),
            (Stream::Wrench, r.wrench_age, self.max_wrench_age),
        ]
        .into_iter()
        .find(|&(_, age, limit)| !(0.0..=limit).contains(&age))
        .map(|(stream, age, limit)| Stop::Stale { stream, age, limit })
    }

    /// Latch `stop` and start the ramp.
    fn fail(&mut self, stop: Stop) -> Tick<N> {
        self.stop = Some(stop);
        self.stopping(stop)
    }

    /// One tick of the ramp to rest under `stop`.
    fn stopping(&mut self, stop: Stop) -> Tick<N> {
        self.idle(Status::Stopping(stop))
    }

    /// One tick of the ramp to rest (or of holding it), reported as `status`.
    fn idle(&mut self, status: Status) -> Tick<N> {
        let command = *self.command.stop();
        let status = match status {
            Status::Stopping(stop) if self.command.at_rest() => Status::Stopped(stop),
            s => s,
        };
        Tick {
            command,
            status,
            output: None,
            wrench: None,
        }
    }
}

/// One reading into the tare; whether it is done (its bias then in the
/// pipeline).
fn take_tare<C: Controller<N>, const N: usize>(
    tare: &mut Tare,
    pipeline: &mut WrenchPipeline,
    controller: &C,
    reading: &Reading<N>,
) -> Result<bool, Fault> {
    let WrenchReading::Sensor(raw) = &reading.wrench else {
        return Ok(true);
    };
    let pose = controller.chain().pose(&reading.q)?;
    match tare.add(pipeline, raw, &pose.rotation)? {
        None => Ok(false),
        Some(bias) => {
            pipeline.set_bias(&bias).map_err(|_| Fault::NonFinite {
                field: "bias",
                index: 0,
            })?;
            Ok(true)
        }
    }
}
