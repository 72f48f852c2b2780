//! The tick contract: what a robot driver needs from any controller of this
//! crate. Both [`Asmc`](crate::asmc::Asmc) and
//! [`Admittance`](crate::admittance::Admittance) implement [`Controller`],
//! so a driver loop (and the Python and C bindings) is written once:
//!
//! ```
//! # #[cfg(feature = "std")] {
//! use asmc_core::{Chain, Controller};
//! use asmc_core::admittance::{Admittance, AdmittanceConfig};
//! use asmc_core::asmc::{Asmc, Config};
//! use asmc_core::command::{CommandLimits, VelocityCommand};
//! use asmc_core::tick::Input;
//! use nalgebra::{SVector, Vector6};
//!
//! /// A few ticks of any controller against a wrench that never changes
//! /// much; the joint velocity commands it sent.
//! fn drive<C: Controller<7>>(mut ctl: C) -> Result<SVector<f64, 7>, Box<dyn std::error::Error>> {
//!     let q = SVector::from([0.003, -0.577, 0.002, 2.044, -0.067, 0.104, 3.382]);
//!     let pose = ctl.chain().kinematics(&q, &SVector::zeros())?.pose_vector();
//!     let limits = CommandLimits::from_chain(ctl.chain(), SVector::repeat(10.0), None);
//!     let mut command = VelocityCommand::new(limits, ctl.period())?;
//!     for tick in 0..5 {
//!         let wrench = Vector6::new(0.0, 0.0, -14.0 - 0.1 * tick as f64, 0.0, 0.0, 0.0);
//!         match ctl.step(&Input::new(q, SVector::zeros(), wrench, pose)) {
//!             Ok(out) => command.update(&out.qdd)?,
//!             Err(_) => command.stop(), // ramp to rest within the limits
//!         };
//!     }
//!     Ok(*command.command())
//! }
//!
//! let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/../../urdf/sawyer.urdf");
//! let chain = Chain::<7>::from_urdf_file(urdf, "right_arm_base_link", "tool_tip")?;
//! let a = drive(Asmc::new(chain.clone(), Config::sawyer())?)?;
//! let b = drive(Admittance::new(chain, AdmittanceConfig::paper())?)?;
//! assert!(a.iter().chain(b.iter()).all(|v| v.is_finite()));
//! # }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use nalgebra::Vector6;

use crate::error::ConfigError;
use crate::safety::{Fault, Safety, check_state};
use crate::tick::{ForceTargets, Input, Output, Phase};
use crate::{Chain, Pose};

/// A force controller for an arm of `N` joints: built from a chain and a
/// validated config, then one [`step`](Controller::step) every
/// [`period`](Controller::period) seconds, each returning `q̈c` or the
/// [`Fault`] for which the caller stops the arm (for a velocity-controlled
/// arm, [`VelocityCommand`](crate::command::VelocityCommand) turns both into
/// joint velocity commands).
pub trait Controller<const N: usize>: Sized {
    /// Its configuration (SI units; every field validated by
    /// [`Controller::new`]).
    type Config: Copy + core::fmt::Debug;

    /// A controller for `chain` (base link → tool frame) with `config`,
    /// validated: a bad field is a [`ConfigError`] naming it.
    fn new(chain: Chain<N>, config: Self::Config) -> Result<Self, ConfigError>;

    /// One tick: `q̈c` from the joint state, the wrench and the reference.
    /// On a [`Fault`] the controller's state is left as it was before the
    /// call, and the caller must stop the arm.
    fn step(&mut self, input: &Input<N>) -> Result<Output<N>, Fault>;

    /// One tick whose wrench depends on where the tool is: `sense` gets
    /// this tick's tool pose (of `input.q`) and gives the wrench (crate
    /// conventions; `input.wrench` is not read). A driver's
    /// [`WrenchPipeline`](crate::wrench::WrenchPipeline) needs the tool's
    /// orientation to take the tool's weight out; this hands it the pose
    /// the tick computes anyway. An error from `sense` is the tick's fault.
    ///
    /// The default computes the pose once more; this crate's controllers
    /// reuse their tick's kinematics.
    fn step_with<F>(&mut self, input: &Input<N>, sense: F) -> Result<Output<N>, Fault>
    where
        F: FnOnce(&Pose) -> Result<Vector6<f64>, Fault>,
    {
        check_state(input)?;
        let wrench = sense(&self.chain().pose(&input.q)?)?;
        self.step(&Input { wrench, ..*input })
    }

    /// Start over: every history forgotten, adapted gains back to their
    /// initial values, the phase back to the first.
    fn reset(&mut self);

    /// The phase the next tick starts in.
    fn phase(&self) -> Phase;

    /// The kinematic chain.
    fn chain(&self) -> &Chain<N>;

    /// The configuration.
    fn config(&self) -> &Self::Config;

    /// The control period `Ts`, s: call [`step`](Controller::step) this
    /// often.
    fn period(&self) -> f64;

    /// The stops it checks every input against.
    fn safety(&self) -> &Safety;

    /// The forces it holds the contact to: `Fz,ref` and the lateral bounds.
    fn force_targets(&self) -> ForceTargets;
}

/// The parts of a [`Controller`] impl that every controller of this crate
/// writes alike: its config type, and `new`, `step`, `reset`, `chain`,
/// `config`, `period`, `safety` from its inherent methods and its `chain`
/// and `config` fields (whose config has `ts` and `safety`).
macro_rules! controller_basics {
    ($controller:ident, $config:ident) => {
        type Config = $config<N>;

        fn new(chain: Chain<N>, config: $config<N>) -> Result<Self, ConfigError> {
            $controller::new(chain, config)
        }
        fn step(&mut self, input: &Input<N>) -> Result<Output<N>, Fault> {
            $controller::step(self, input)
        }
        fn step_with<F>(&mut self, input: &Input<N>, sense: F) -> Result<Output<N>, Fault>
        where
            F: FnOnce(&$crate::Pose) -> Result<nalgebra::Vector6<f64>, Fault>,
        {
            $controller::step_with(self, input, sense)
        }
        fn reset(&mut self) {
            $controller::reset(self);
        }
        fn chain(&self) -> &Chain<N> {
            &self.chain
        }
        fn config(&self) -> &$config<N> {
            &self.config
        }
        fn period(&self) -> f64 {
            self.config.ts
        }
        fn safety(&self) -> &Safety {
            &self.config.safety
        }
    };
}

pub(crate) use controller_basics;
