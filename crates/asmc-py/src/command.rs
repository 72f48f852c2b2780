//! `asmc.VelocityCommand`: the core's joint velocity command (the pure
//! integrator of §4.6.1 within the joints' limits, and the ramp to rest on
//! a stop) for chains of 6 or 7 joints.

use asmc_core::command::{CommandLimits, VelocityCommand as CoreCommand};
use nalgebra::SVector;
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::arrays::{vector_out, vector_unchecked};
use crate::chain::{AnyChain, Chain};
use crate::controller::fault;
use crate::dof::{by_dof, each};

by_dof!(
    /// A velocity command of any supported joint count.
    pub enum AnyCommand = CoreCommand
);

/// A per-joint limit from Python: one number for every joint, or an array
/// of shape (n,).
fn per_joint<const N: usize>(v: &Bound<'_, PyAny>, name: &str) -> PyResult<SVector<f64, N>> {
    match v.extract::<f64>() {
        Ok(x) => Ok(SVector::repeat(x)),
        Err(_) => vector_unchecked::<N>(v, name),
    }
}

/// The joint velocity command of a velocity-controlled arm (paper §4.6.1):
/// each tick ``update(qdd)`` integrates the controller's q̈c once,
/// q̇c ← q̇c + ts q̈c, from the command the arm holds (``hold``), never from
/// the measured velocity, with the acceleration clamped to
/// ``max_acceleration`` (rad/s², one number or one per joint), its change to
/// ``max_jerk`` (rad/s³, optional) and the command to the joints' velocity
/// limits (the chain's URDF ``<limit velocity>``, or ``max_velocity``).
/// Once the controller faults, ``stop()`` every tick instead ramps the
/// command to rest within the same limits (``at_rest``; it takes about
/// ``stopping_time`` s). Raises ValueError naming a bad limit or argument
/// and ControlFault on a NaN or infinite ``qdd`` or ``qd``.
#[pyclass(module = "asmc._core")]
pub struct VelocityCommand {
    pub(crate) inner: AnyCommand,
}

#[pymethods]
impl VelocityCommand {
    /// A command for ``chain``'s joints at period ``ts`` (s), starting at
    /// rest.
    #[new]
    #[pyo3(signature = (chain, ts, max_acceleration, max_jerk = None, max_velocity = None))]
    fn new(
        chain: &Chain,
        ts: f64,
        max_acceleration: &Bound<'_, PyAny>,
        max_jerk: Option<&Bound<'_, PyAny>>,
        max_velocity: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        each!(&chain.inner, AnyChain, c => {
            let mut limits = CommandLimits::<N>::from_chain(
                c,
                per_joint::<N>(max_acceleration, "max_acceleration")?,
                max_jerk.map(|j| per_joint::<N>(j, "max_jerk")).transpose()?,
            );
            if let Some(v) = max_velocity {
                limits.velocity = per_joint::<N>(v, "max_velocity")?;
            }
            let inner = CoreCommand::new(limits, ts)
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            Ok(Self { inner: inner.into() })
        })
    }

    /// Start from the velocity command the arm holds now, ``qd`` (n,)
    /// rad/s (clamped to the velocity limits); the acceleration starts at 0.
    fn hold(&mut self, qd: &Bound<'_, PyAny>) -> PyResult<()> {
        each!(&mut self.inner, AnyCommand, c => c.hold(&vector_unchecked::<N>(qd, "qd")?).map_err(fault))
    }

    /// The next command (n,) rad/s for the controller's ``qdd`` (n,)
    /// rad/s², within the limits.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        each!(&mut self.inner, AnyCommand, c => {
            let qdd = vector_unchecked::<N>(qdd, "qdd")?;
            c.update(&qdd).map(|v| vector_out(py, v)).map_err(fault)
        })
    }

    /// One tick of the ramp to rest (n,) rad/s: call it every tick once the
    /// controller gives no command, until ``at_rest``.
    fn stop<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&mut self.inner, AnyCommand, c => vector_out(py, c.stop()))
    }

    /// The current command, shape (n,), rad/s.
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyCommand, c => vector_out(py, c.command()))
    }

    /// The acceleration of the last tick's change of the command, shape
    /// (n,), rad/s².
    #[getter]
    fn acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        each!(&self.inner, AnyCommand, c => vector_out(py, c.acceleration()))
    }

    /// Whether every joint's command is 0.
    #[getter]
    fn at_rest(&self) -> bool {
        each!(&self.inner, AnyCommand, c => c.at_rest())
    }

    /// About how long a stop from now takes, s.
    #[getter]
    fn stopping_time(&self) -> f64 {
        each!(&self.inner, AnyCommand, c => c.stopping_time())
    }

    /// The period ts, s.
    #[getter]
    fn ts(&self) -> f64 {
        each!(&self.inner, AnyCommand, c => c.period())
    }

    /// Joint count n.
    #[getter]
    fn dof(&self) -> usize {
        self.inner.dof()
    }
}
